/* Inverse design of a non-axisymmetric target z = f(x, y) (metric design).
 *
 * The vertical projection (x, y) -> (x, y, f) has principal stretches 1
 * along the contour lines of f and lambda = sqrt(1 + |grad f|^2) across
 * them. A sheet with inextensible lines along the contours and a local
 * pure-shear actuation across them realises that metric, so the closed form
 * is: stiffeners along contour lines of f, the local field from lambda by
 * the shared pure-shear equilibrium (dm_design_field_for_stretch, the same
 * as the axisymmetric design), quantised to voltage channels or active-layer
 * counts: the zones are level sets of lambda, their masks polygons.
 *
 * Pure C (dm_). Grids and polylines in mm (the height-map convention),
 * options and the pattern in SI. Heights are positive towards the top face
 * (the side the top-face stiffeners bend the sheet to). */
#ifndef DEMORPH_DESIGN3D_H
#define DEMORPH_DESIGN3D_H

#include "demorph/contour.h"
#include "demorph/design.h"
#include "demorph/field.h"
#include "demorph/stiffeners.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Analytic targets (SI). elliptic_cone: height H, semi-axes width and
 * width_y (0: width) about centre; cap: spherical cap of height H and base
 * radius width about centre; saddle: z = saddle (x^2 - y^2) (1/m) about
 * centre; bumps: Gaussians of standard deviation width at bump_centers
 * (x1, y1, x2, y2, ...) with heights bump_heights (signed: a negative one is
 * a dip). */
typedef struct {
  char shape[DM_STR_MAX];
  double height, width, width_y, saddle;
  double center[2];
  dm_reallist bump_centers, bump_heights;
} dm_shape3d;

/* Sample a named target on a grid of spacing h (mm) covering the disk of
 * radius R (m). DM_ERR_INPUT naming the option for a bad parameter or a
 * base that leaves the electrode (radius Re, m). */
dm_status dm_target3d_shape(const dm_shape3d *s, double R, double Re, double h, dm_grid *g);
/* Checks of a target grid (mm) against the actuator: heights at every node
 * within the electrode (else the first node without one is named), finite,
 * and a spacing at most half the ring spacing (m). */
dm_status dm_target3d_check(const dm_grid *g, const dm_actuator *a, double ring_spacing);

typedef struct {
  dm_design_vars vars;
  int channels;        /* voltage channels (voltages) */
  double voltage;      /* V: applied (layers) or the largest channel voltage */
  double ring_spacing; /* m, mean in-plane distance of neighbouring stiffeners */
} dm_design3d_opts;

enum { DM_CRIT_MAX = 64 };
typedef struct {
  double x, y; /* mm */
  int kind;    /* +1 maximum, -1 minimum, 0 saddle */
} dm_critical;

typedef struct {
  dm_grid g;                   /* the target (mm); the fields below on its nodes */
  double *zx, *zy, *lap;       /* slopes, Laplacian (1/mm) */
  double *lam, *fv2;           /* stretch, field fraction f V^2 (V^2) the stretch needs */
  double *q;                   /* continuous channel coordinate: zone k = {|q - k| < 1/2} */
  int *zone;                   /* 0: no electrode, 1..nz; -1 outside the electrode */
  int nz;                      /* zones (channels or layer counts) */
  int layers[DM_LIST_MAX + 1]; /* active layers of zone k (index k) */
  double volts[DM_LIST_MAX + 1], area[DM_LIST_MAX + 1]; /* V, mm^2 */
  double lam_lo[DM_LIST_MAX + 1], lam_hi[DM_LIST_MAX + 1], lam_zone[DM_LIST_MAX + 1];
  double lam_max_target, lam_max_reach;     /* largest stretch needed, and reachable at V */
  double height;                            /* target's height range over the electrode, mm */
  double lam_rms_err, lam_max_err;          /* stretch of the zones against the target's */
  dm_polylines zone_loops[DM_LIST_MAX + 1]; /* boundary loops of zone k (even-odd fill) */
  dm_pattern pattern;                       /* the stiffeners (m) */
  int ncrit;
  dm_critical crit[DM_CRIT_MAX];
  int nlevels, dropped_small, cut_saddle; /* contour levels; loops dropped; lines cut */
  double voltage;
  dm_design_vars vars;
} dm_design3d;

/* The closed-form design of target g (copied) on actuator a. DM_ERR_INPUT
 * for a target out of reach, naming the place of the largest stretch, the
 * stretch the stack reaches and the largest reachable height (the target
 * scaled down). */
dm_status dm_design3d_closed_form(const dm_actuator *a, const dm_grid *g, const dm_design3d_opts *o,
                                  dm_design3d *d);
void dm_design3d_free(dm_design3d *d);
/* Active layers interface k (0 = the bottom of the active stack) needs for
 * an electrode: the zones with at least this many active layers (centred in
 * the stack) have an electrode on it; its polarity is k % 2 (0 ground). */
int dm_design3d_interface_min_layers(int active_layers, int k);
/* The electrode masks of interface k as an SVG document at true scale (mm):
 * one even-odd filled path per zone it carries (id zone_<z>, channel in
 * data-channel), the disk and electrode outlines as a reference layer. */
void dm_design3d_write_svg(FILE *f, const dm_design3d *d, const dm_actuator *a, int k);
/* The annular zones closest to the design (the azimuthal mean of the field
 * over nann equal rings of the electrode), as the axisymmetric zone options
 * of the actuator: the only electrode layout the 3D solver takes. */
void dm_design3d_annular(const dm_design3d *d, const dm_actuator *a, int nann, dm_actuator *out);

/* The zones as polygon masks for -electrodes_zone_masks: rows
 * zone,loop,x_m,y_m of the zones that have loops, renumbered 1..*nmask in
 * order; map[z] = mask number of design zone z (0: none). */
void dm_design3d_write_masks(FILE *f, const dm_design3d *d, int map[DM_LIST_MAX + 1], int *nmask);
/* The largest voltage of zone z whose closed-form true field (pure shear,
 * V lambda / t0 at the zone's largest stretch) stays below margin x
 * Eb(lambda); DM_ERR_INPUT from dm_design3d_breakdown_check naming the first
 * zone that needs more, with the field it needs (nothing without Eb). */
double dm_design3d_zone_vmax(const dm_actuator *a, const dm_design3d *d, int z,
                             const dm_breakdown_opts *o, double margin);
dm_status dm_design3d_breakdown_check(const dm_actuator *a, const dm_design3d *d,
                                      const dm_breakdown_opts *o, double margin);

/* The design's heights in the solver's frame: h = DM_DESIGN3D_UP z. The
 * sheet bends away from the face its stiffeners lie on (top-face lines
 * restrain the top, which ends up concave: the centre sinks below the rim,
 * -z), so the direction top-face lines bend the sheet to, in which the
 * design's heights are positive, is -z of the solver. */
#define DM_DESIGN3D_UP (-1.0)

/* FE of a 3D design (PETSc layer, src/design/fe3d.c): the 3D solver on the
 * design's actuator (polygon zones, one channel per zone, the contour-line
 * stiffeners as segments), the rim free (-support centre). The objective
 * is J = (RMS / H)^2 of the top-face vertices' heights against the target
 * at their deformed (x, y), after the least-squares fit of a height offset
 * and the tilts the model's mirrors leave free (the rigid alignment to
 * first order: offset only on a quarter, offset and x-tilt on a half,
 * offset and both tilts on the whole disk), every vertex weighted alike.
 * The gradient in the zone voltages is adjoint: one solve with the
 * transposed tangent, and dR/dV_k the exact central difference of two
 * residual assemblies (the residual is quadratic in the zone potentials). */
typedef struct {
  dm_design_fe fe;            /* the solver, parameters (zone voltages, V) and counters */
  const dm_grid *tg;          /* the target (mm) */
  int nv, *voff;              /* owned top vertices: local offsets of u */
  double *XY;                 /* their reference x, y (nondimensional) */
  int nfit;                   /* alignment terms 1..3 */
  double H;                   /* target height range, m */
  double rms, maxerr, fit[3]; /* of the last evaluation (m), the alignment */
  double J_accept;            /* TAO stops when J falls to it (the acceptance RMS) */
  int npts;                   /* vertices of the last evaluation (all ranks) */
} dm_design3d_fe;

PetscErrorCode DemorphDesign3DFECreate(const dm_actuator *b, const dm_meshopts *mo, int nseg,
                                       const dm_segment *seg, const dm_grid *tg, double H, int np,
                                       int steps, dm_design3d_fe *f);
PetscErrorCode DemorphDesign3DFEDestroy(dm_design3d_fe *f);
/* J of the state held and, if grad != NULL, dJ/dp (1/V) by the adjoint. */
PetscErrorCode DemorphDesign3DFEObjective(dm_design3d_fe *f, double *J, double *grad);
/* TAO BLMVM over p in [lo, hi] (V) from p; p gets the best point evaluated,
 * the state is left there. *ok: TAO converged (or stopped at J_accept). */
PetscErrorCode DemorphDesign3DFEOptimise(dm_design3d_fe *f, double *p, const double *lo,
                                         const double *hi, int max_it, PetscBool *ok);

#ifdef __cplusplus
}
#endif
#endif
