/* Material characterisation by nonlinear least squares (GSL multifit_nlinear)
 * on the same constitutive kernels as the solvers. */
#ifndef DEMORPH_FIT_H
#define DEMORPH_FIT_H

#include "demorph/actuator.h"
#include "demorph/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double mu, mu_se;     /* Pa */
  double jlim, jlim_se; /* gent only (NAN otherwise) */
  double c2, c2_se;     /* mooney-rivlin only (NAN otherwise), Pa */
  double r2, rms;       /* coefficient of determination, RMS residual (Pa) */
  int npts, iterations;
  /* the parameter held at a bound of the admissible set (key: jlim_upper,
   * c2_lower, c2_upper; "" = none), its standard error then NAN */
  char bound_key[16], bound[128];
} dm_fit_result;

/* Admissible sets of the fits (the solvers accept every value inside):
 * Gent J_lim <= DM_FIT_JLIM_MAX, Mooney-Rivlin 0 <= c2 <= DM_FIT_C2_MAX mu
 * (the solvers need c2 < mu/2: c1 = mu/2 - c2 > 0). */
#define DM_FIT_JLIM_MAX 1e6
#define DM_FIT_C2_MAX 0.499

/* Fit model to an incompressible uniaxial test: nominal stress s (Pa) at
 * stretch l. Points with |l - 1| > strain_max are left out (strain_max <= 0:
 * all). relative = 0: ordinary least squares (constant noise); 1: residuals
 * relative to the data (noise proportional to the signal). Parameters stay in the
 * model's admissible set (out->bound names one held at a bound). Standard errors from the
 * Jacobian at the optimum, scaled by the residual variance. DM_ERR_INPUT for too few points or
 * fewer distinct stretches (other than 1) than parameters + 1; DM_ERR_SOLVE if the optimiser
 * does not converge or the fit is singular (no finite standard errors). */
dm_status dm_fit_uniaxial(const dm_model *m, int n, const double *l, const double *s,
                          double strain_max, int relative, dm_fit_result *out);

typedef enum { DM_FIT_PERMITTIVITY, DM_FIT_SHEAR_MODULUS } dm_fit_param;

typedef struct {
  double value, se; /* relative permittivity, or shear modulus (Pa) */
  double r2, rms;   /* RMS apex residual, m */
  int npts, iterations;
} dm_fitp_result;

/* Fit the relative permittivity (or the shear modulus) of a's elastomer so
 * that the closed-form cone apex matches measured apex (m) at voltages v (V).
 * The cone depends on eps/mu only, so one of the two is fitted. */
dm_status dm_fit_cone_apex(const dm_actuator *a, dm_fit_param what, int n, const double *v,
                           const double *apex, int relative, dm_fitp_result *out);

/* FE backend of the permittivity fit. With an ideal dielectric, the field
 * enters the equations only through phi sqrt(eps/mu): an apex curve computed
 * once at eps_ref, z = g(V), gives the apex at any eps as g(V sqrt(eps /
 * eps_ref)). Fits the voltage scale s (out->value, with its standard error)
 * so that g(s v_i) matches the measured apex (m); eps = eps_ref s^2. The
 * curve (nc points, vc increasing, from 0) must reach s v_max. */
dm_status dm_fit_voltage_scale(int nc, const double *vc, const double *zc, int n, const double *v,
                               const double *apex, int relative, dm_fitp_result *out);

#ifdef __cplusplus
}
#endif
#endif
