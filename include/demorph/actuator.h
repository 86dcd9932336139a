/* The actuator description: disk, layer stack, electrodes with their voltage
 * channels, materials per region and stiffeners, plus the voltage program.
 * Filled from the options database (canonical names of INTERFACE.md) and
 * validated in one place, dm_actuator_validate(). */
#ifndef DEMORPH_ACTUATOR_H
#define DEMORPH_ACTUATOR_H

#include "demorph/error.h"
#include "demorph/model.h"
#include "demorph/options.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DM_EPS0 8.8541878128e-12 /* vacuum permittivity, F/m */
#define DM_MAX_LAYERS 256
#define DM_MAX_STIFFENERS 1024
#define DM_MAX_CHANNELS 66 /* ground + one per electrode zone (DM_LIST_MAX) + 1 */
#define DM_MAX_ELECTRODES 4096

typedef struct {
  char model[DM_STR_MAX]; /* registry name, see dm_model_names() */
  double shear_modulus;   /* Pa */
  double bulk_ratio;      /* kappa / mu */
  double jlim;            /* Gent J_lim */
  double c2;              /* Mooney-Rivlin c2, Pa */
  double permittivity;    /* relative */
} dm_material;

/* Kernel parameters (SI) of a material. */
dm_params dm_material_params(const dm_material *m);

/* An electrode on a layer interface: an annulus, or (mask_zone > 0) the
 * region of zone mask_zone of the actuator's polygon masks within r_outer
 * (at most the electrode radius; the radii bound the zone). interface 0 is the bottom face,
 * `layers` the top face. */
typedef struct {
  int interface;
  double r_inner, r_outer; /* m, reference state */
  int channel;             /* index into dm_actuator.channel_scale */
  int mask_zone;           /* 0: the annulus; z >= 1: zone z of dm_actuator.masks */
} dm_electrode;

/* Electrode zones as polygons (-electrodes_zone_masks FILE.csv, rows
 * zone,loop,x_m,y_m: the vertices of each closed loop in order, zones
 * numbered from 1; a zone is the even-odd interior of its loops, so a hole
 * is a loop inside another). Read once per file and shared, immutable, by
 * every copy of the actuator. */
typedef struct dm_zonemask dm_zonemask;
/* Read (or find already read) the masks of path; points beyond radius (m,
 * the disk's: the actuator clips the electrodes to its electrode radius)
 * by more than 1e-4 of it are an input error naming the line. */
dm_status dm_zonemask_load(const char *path, double radius, const dm_zonemask **m);
/* The zone (1..) holding the reference point (x, y) (m), 0 for none. */
int dm_zonemask_zone(const dm_zonemask *m, double x, double y);
int dm_zonemask_count(const dm_zonemask *m);
const char *dm_zonemask_path(const dm_zonemask *m);
/* The radii (m) between which zone z lies (0 inside when it holds the centre). */
void dm_zonemask_bounds(const dm_zonemask *m, int zone, double *rmin, double *rmax);
/* Free every mask read (at the end of a program; actuators pointing at
 * them must not be used afterwards). */
void dm_zonemask_release_all(void);

typedef enum { DM_PROFILE_SEGMENT, DM_PROFILE_RECTANGLE } dm_profile;
typedef enum { DM_STIFF_RING } dm_stiffener_kind; /* planar curves come with the 3D solver */

typedef struct {
  dm_stiffener_kind kind;
  double cx, cy, radius; /* ring centre and centreline radius, m */
  double width, height;  /* cross-section, m */
  dm_profile profile;
  int material; /* 1 = stiffener material (0 = elastomer) */
} dm_stiffener;

typedef struct {
  /* options (INTERFACE.md) */
  double radius, electrode_radius, layer_thickness;
  int layers, active_layers, passive_bottom;
  dm_material elastomer;
  int rings_count;
  dm_reallist rings_radii; /* explicit centreline radii; overrides rings_count */
  double rings_width, rings_height, rings_shear_modulus, rings_bulk_ratio, rings_permittivity;
  char rings_profile[DM_STR_MAX];
  double voltage_max;
  int voltage_steps;
  dm_reallist voltage_report;
  /* electrode zones (inverse design): outer radii of annular zones, the
   * active layers of each (centred in the active stack) and each zone's
   * voltage as a fraction of the applied voltage (one channel per zone) */
  dm_reallist zone_radii, zone_layers, zone_scale;
  char zone_masks[DM_STR_MAX]; /* polygon zones instead of zone_radii (3D prescribed field) */

  /* derived by dm_actuator_build() */
  const dm_zonemask *masks; /* zone_masks read (NULL: annular zones) */
  dm_material stiffener_material;
  int n_electrodes;
  dm_electrode electrodes[DM_MAX_ELECTRODES];
  int n_channels;
  double channel_scale[DM_MAX_CHANNELS]; /* channel voltage = scale * applied voltage */
  int n_stiffeners;
  dm_stiffener stiffeners[DM_MAX_STIFFENERS];
} dm_actuator;

/* Option tables: the actuator and the voltage program. */
extern const dm_optgroup dm_actuator_options;
extern const dm_optgroup dm_voltage_options;

/* Read both tables, build the derived parts and validate. */
dm_status dm_actuator_from_options(dm_actuator *a);
/* Derive electrodes, channels and stiffeners from the option fields. */
dm_status dm_actuator_build(dm_actuator *a);
/* Every consistency rule, with a message naming the option. */
dm_status dm_actuator_validate(const dm_actuator *a);
/* Paper defaults without the options database (tests, library users). */
void dm_actuator_defaults(dm_actuator *a);
/* Number of active layers between electrodes on different channels. */
int dm_actuator_active_count(const dm_actuator *a);
/* Human-readable dump (summary.txt). */
void dm_actuator_print(FILE *out, const dm_actuator *a);

#ifdef __cplusplus
}
#endif
#endif
