/* Planar stiffener patterns printed on the top face of the sheet: curves
 * (circle, arc, line, polyline) with a cross-section and a material, read
 * from a YAML pattern file (-stiffeners_file), a printer toolpath
 * (-stiffeners_gcode) or the concentric -rings_* options, then checked
 * against the disk and electrodes and cut into straight segments for the
 * solvers (embedded curve elements in 3D, resolved rings in 2D).
 *
 * Pure C (no PETSc): lengths in m, angles in degrees counter-clockwise from
 * +x, the disk centred at (0, 0). Every reader reports errors as
 * DM_ERR_INPUT with a message naming the file and line. */
#ifndef DEMORPH_STIFFENERS_H
#define DEMORPH_STIFFENERS_H

#include "demorph/actuator.h"
#include "demorph/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { DM_CURVE_CIRCLE, DM_CURVE_ARC, DM_CURVE_LINE, DM_CURVE_POLYLINE } dm_curve_type;

typedef struct {
  dm_curve_type type;
  double center[2], radius;  /* circle, arc */
  double start_deg, end_deg; /* arc, counter-clockwise from start to end */
  int npts;                  /* line (2), polyline (>= 2) */
  double *pts;               /* npts (x, y) pairs, owned */
  int closed;                /* polyline: last point joins the first */
  /* cross-section and material, defaults already applied */
  double width, height; /* m */
  dm_profile profile;
  double shear_modulus; /* Pa (neo-Hookean stiffener material) */
  int source_line;      /* line in the source file (0 = from options) */
} dm_curve;

typedef struct {
  int n;
  dm_curve *curves;        /* owned */
  char source[DM_STR_MAX]; /* file the pattern came from ("" = -rings_* options) */
} dm_pattern;

/* An empty pattern; free releases every curve. */
void dm_pattern_init(dm_pattern *p);
void dm_pattern_free(dm_pattern *p);

/* The concentric rings of a (a->stiffeners, from -rings_*) as circles. */
dm_status dm_pattern_from_rings(const dm_actuator *a, dm_pattern *p);
/* YAML file (libyaml): optional top-level width/height/profile/shear_modulus,
 * then `curves:` a list of mappings (INTERFACE: type, center, radius,
 * start_deg, end_deg, from, to, points, closed, width, height, profile,
 * shear_modulus). Unknown keys and types are errors naming file:line. */
dm_status dm_pattern_read_yaml(const char *path, const dm_actuator *a, dm_pattern *p);
/* G-code toolpath: G0/G1 X Y [E] moves, G20/G21, G90/G91, M82/M83 (E
 * absolute/relative), G92 (set position); a G1 move whose E increases is a
 * stiffener (consecutive ones form one polyline). Printer coordinates map to
 * the disk as x_disk = scale * (x - origin[0]) (same for y), scale 1e-3
 * for a toolpath in mm (G21). Cross-section from the -rings_* values. */
dm_status dm_pattern_read_gcode(const char *path, const double origin[2], double scale,
                                const dm_actuator *a, dm_pattern *p);

/* Checks against the actuator: every curve inside the disk (its whole
 * width) and inside the electrode radius, no two curves overlapping (closer
 * than half their widths' sum) except where they meet end to end, widths and
 * heights positive. Message names the source file and line of the curve. */
dm_status dm_pattern_check(const dm_pattern *p, const dm_actuator *a);

/* 1 when every curve is a full circle centred on the axis (the 2D solver
 * accepts only such patterns). */
int dm_pattern_is_axisymmetric(const dm_pattern *p, double tol);
/* 1 when the pattern is mirror-symmetric about y = 0 (planes = 1) or about
 * both x = 0 and y = 0 (planes = 2), to tolerance tol (m). */
int dm_pattern_is_symmetric(const dm_pattern *p, int planes, double tol);

/* Straight segments of every curve, none longer than h (m): the input of the
 * embedded curve elements. */
typedef struct {
  double x0[2], x1[2]; /* end points, m */
  double area;         /* cross-section area, m^2 */
  double centroid;     /* centroid height above the top face, m */
  double shear_modulus;
  int curve; /* index of the curve it belongs to */
} dm_segment;

dm_status dm_pattern_segments(const dm_pattern *p, double h, int *nseg, dm_segment **seg);

/* Cross-section area and centroid height of a profile (segment: circular
 * segment of chord width and height; rectangle). */
void dm_profile_section(dm_profile prof, double width, double height, double *area,
                        double *centroid);

#ifdef __cplusplus
}
#endif
#endif
