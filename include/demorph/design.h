/* Inverse design of an axisymmetric actuator: a target surface z(r) ->
 * annular electrode zones with their active layers or voltages.
 *
 * Closed form (pure C, dm_): with the rings holding the hoop stretch at 1
 * the current radius is the reference one and the meridian stretch is
 * lambda = sqrt(1 + z'^2); each annulus is in its own traction-free pure
 * shear, so the local field follows from the shared pointwise model's
 * pure-shear equilibrium (neo-Hookean: E_hat^2 = 1 - lambda^-4), and with it
 * the zone's active fraction at one voltage or its voltage at the full stack.
 *
 * FE refinement (PETSc layer, Demorph): the axisymmetric coupled solver of
 * simulate.h evaluates J = (RMS of FE top surface - target)^2 / H^2; the
 * gradient in the zone voltages comes from one adjoint solve with the
 * (symmetric) tangent at the solution, K lambda = dJ/du, and
 * dJ/dp = -lambda^T dR/dp, where dR/dp is the central difference of the
 * residual in the channel's boundary potential: exact, because the enthalpy
 * is quadratic in the field. TAO's BLMVM minimises J within the voltage bounds. */
#ifndef DEMORPH_DESIGN_H
#define DEMORPH_DESIGN_H

#include "demorph/actuator.h"
#include "demorph/field.h"
#include "demorph/mesh.h"
#include "demorph/simulate.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A target profile: heights (m) above the outer edge of the disk at radii
 * r (m), piecewise cubic (GSL Steffen: monotone where the data are, C1). */
typedef struct {
  int n;
  double *r, *z;
  void *spline, *acc; /* gsl_spline, gsl_interp_accel */
  double R;           /* disk radius: z(R) = 0 */
  double height;      /* max z - min z: the scale of the errors */
} dm_target;

/* Read FILE.csv with columns r_mm,z_mm (any order and spacing, r inside the
 * disk [0, R]); the profile is extended flat outside [r_min, r_max] and
 * shifted so that z(R) = 0. DM_ERR_INPUT naming file and line. */
dm_status dm_target_read_csv(const char *path, double R, dm_target *t);
/* cone | cap | paraboloid | gaussian of height H and width W (cone, cap,
 * paraboloid: radius of the base, flat outside; gaussian: standard
 * deviation), on the disk of radius R. */
dm_status dm_target_shape(const char *shape, double H, double W, double R, dm_target *t);
/* z(r) and dz/dr (may be NULL). */
double dm_target_eval(const dm_target *t, double r, double *dzdr);
void dm_target_free(dm_target *t);
/* First radius where the target's slope changes sign (a ridge or a dip), or
 * -1 when it is monotone. */
double dm_target_turning_point(const dm_target *t);

typedef enum { DM_DESIGN_LAYERS, DM_DESIGN_VOLTAGES } dm_design_vars;

typedef struct {
  dm_design_vars vars;
  int nz;
  double edge[DM_LIST_MAX + 1]; /* zone i spans edge[i]..edge[i+1], m; edge[0] = 0 */
  int layers[DM_LIST_MAX];      /* active layers per zone */
  double volts[DM_LIST_MAX];    /* zone voltage, V */
  double voltage;               /* applied voltage (layers) or supply (voltages), V */
  double slope[DM_LIST_MAX];    /* target's mean |dz/dr| over the zone */
  double stretch[DM_LIST_MAX];  /* closed-form stretch the zone values give */
} dm_design;

/* Zone edges: nz equal annuli of the electrode (radii == NULL or empty) or
 * the given outer radii; edges are moved out of the ring footprints (half a
 * ring width clear) so that every electrode ends between rings. Checks that
 * no zone is narrower than min_width (the mesh: two radial elements). */
dm_status dm_design_zones(const dm_actuator *a, int nz, const dm_reallist *radii, double min_width,
                          dm_design *d);
/* Field fraction f V^2 (V^2) that holds a pure-shear stretch l: the model's
 * equilibrium s(l, G) = 0 is quadratic in G. DM_ERR_SOLVE if no stable
 * state has that stretch. */
dm_status dm_design_field_for_stretch(const dm_actuator *a, double l, double *fv2);
/* Closed-form pure-shear stretch of a zone whose active layers are the
 * fraction f of the stack at voltage V (*ok = 0: no stable state). */
double dm_design_stretch_at(const dm_actuator *a, double f, double V, int *ok);
/* Closed-form zone values for target t at voltage V (d->vars, zones set).
 * Exit status DM_ERR_INPUT for a target out of reach, naming the radius and
 * the largest height the stack reaches at V. */
dm_status dm_design_closed_form(const dm_actuator *a, const dm_target *t, double V, dm_design *d);
/* The closed-form surface of the design's zone values: piecewise-linear,
 * slope sqrt(lambda^2 - 1) per zone, flat rim, z(R) = 0; n points into r, z. */
void dm_design_closed_form_profile(const dm_actuator *a, const dm_design *d, int n, double *r,
                                   double *z);
/* The actuator of a design: zone options set (layers or per-zone scale of
 * the applied voltage), electrodes rebuilt, voltage_max = applied voltage. */
dm_status dm_design_apply(const dm_design *d, dm_actuator *a);

/* Breakdown (field.h): the closed-form true field (V/m) of zone i's active
 * layers, V lambda / t0 (pure shear with the hoop held), and its area
 * stretch lambda (area may be NULL). */
double dm_design_zone_field(const dm_actuator *a, const dm_design *d, int i, double *area);
/* The largest zone voltage whose closed-form true field at stretch
 * `stretch` stays below margin x Eb(lambda_area) */
double dm_design_zone_vmax(const dm_actuator *a, double stretch, const dm_breakdown_opts *o,
                           double margin);
/* DM_ERR_INPUT naming the first zone whose closed-form true field exceeds
 * margin x Eb and the field it needs (nothing without Eb). */
dm_status dm_design_breakdown_check(const dm_actuator *a, const dm_design *d,
                                    const dm_breakdown_opts *o, double margin);

/* iterations over which the stagnation test of the optimiser averages */
#define DM_DESIGN_STALL_ITS 3

/* FE evaluation of designs on one actuator layout (same electrodes; the
 * parameters are channel potentials). Parameter j is the voltage (V) of
 * channel chan[j]. */
typedef struct {
  dm_sim sim;
  const dm_target *t;
  int np, chan[DM_LIST_MAX];
  double pscale;          /* parameters seen by TAO: p / pscale */
  double sigma;           /* +1 or -1: the FE height in the direction the sheet bends */
  double p[DM_LIST_MAX];  /* parameters of the solution held in sim.u */
  int nv, *voff;          /* owned top vertices: local offsets of (u_r, u_z) */
  int own_last;           /* index of the rim's top vertex if this rank owns it, else -1 */
  double *R, *Z, *w;      /* their reference positions (m) and trapezoid weights */
  int nsolves, nnewton;   /* FE solves (Newton runs) and Newton iterations */
  int ngrad;              /* adjoint gradients */
  double t_grad, t_solve; /* wall time in gradients and solves, s */
  double rms, maxerr;     /* of the last evaluation, m */
  /* the best evaluation of the last optimisation: J, RMS and max (m), p */
  double best_J, best_rms, best_max, best_p[DM_LIST_MAX];
  int tao_reason; /* TaoConvergedReason of the last optimisation */
  /* stagnation test of DemorphDesignFEOptimise (0: TAO's own tests only):
   * converged when sqrt(J) = RMS / H fell by less than stall_tol per
   * iteration over the last DM_DESIGN_STALL_ITS iterations; stalled says
   * whether the last optimisation stopped on it */
  double stall_tol;
  int stalled;
  int progress; /* progress lines */
  double t0;    /* wall clock start */
  int steps;    /* voltage steps of a ramp from zero */
  Vec lam, rhs, r1, r2;
} dm_design_fe;

/* Sets up the solver for actuator a (its electrodes fix the layout). */
PetscErrorCode DemorphDesignFECreate(const dm_actuator *a, const dm_meshopts *mo,
                                     const dm_target *t, int np, const int *chan, int steps,
                                     dm_design_fe *fe);
PetscErrorCode DemorphDesignFEDestroy(dm_design_fe *fe);
/* Equilibrium at parameters p (V): Newton from the state held, else a
 * homotopy from the held parameters, else a ramp from zero. *ok = false if
 * nothing converged (the held state is then unchanged). */
PetscErrorCode DemorphDesignFESolve(dm_design_fe *fe, const double *p, PetscBool *ok);
/* Objective of the state held, J = (RMS / H)^2, and, if grad != NULL, its
 * gradient in p (1/V) by the adjoint. Sets fe->rms and fe->maxerr. */
PetscErrorCode DemorphDesignFEObjective(dm_design_fe *fe, double *J, double *grad);
/* The gradient in p (1/V) of an objective of the state held, from dJdu
 * (global, nondimensional u): K lambda = dJdu (K^T with transpose) with
 * the tangent at the state, then -lambda . dR/dp_j by the exact central
 * difference of the residual in channel j's potential. Leaves lambda in
 * fe->lam. */
PetscErrorCode DemorphDesignFEAdjointGradient(dm_design_fe *fe, Vec dJdu, PetscBool transpose,
                                              double *grad);
/* TAO's parameters live on rank 0 (a vector of np entries there, none
 * elsewhere): p (V) on every rank, broadcast */
PetscErrorCode DemorphDesignFEParams(dm_design_fe *fe, Vec x, double *p);
/* Minimise J over p in [lo, hi] from p0 with TAO BLMVM (on the mesh's
 * communicator, the parameters on rank 0); p0 gets the best point
 * evaluated (also when *ok = false: TAO failed or the state there could not
 * be re-solved), the FE state is left there. */
PetscErrorCode DemorphDesignFEOptimise(dm_design_fe *fe, double *p0, const double *lo,
                                       const double *hi, int max_it, PetscBool *ok);
/* FE top surface of the state held, heights in the bending direction:
 * n points, caller frees r and z (PetscFree2). */
PetscErrorCode DemorphDesignFEProfile(dm_design_fe *fe, PetscInt *n, PetscReal **r, PetscReal **z);

#ifdef __cplusplus
}
#endif
#endif
