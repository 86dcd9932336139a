#include "demorph/cone.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <string.h>

dm_status dm_cone_init(dm_cone *c, const dm_actuator *a)
{
  c->model = dm_model_find(a->elastomer.model);
  if (!c->model)
    return dm_error_set(DM_ERR_INPUT, "option -elastomer_model: '%s' is not one of %s",
                        a->elastomer.model, dm_model_names());
  c->m = a->layers;
  c->n = dm_actuator_active_count(a);
  c->R = a->radius;
  c->t0 = a->layer_thickness;
  c->p = dm_material_params(&a->elastomer);
  c->p.eps *= (double)c->n / c->m;
  return DM_OK;
}

double dm_cone_ehat(const dm_cone *c, double voltage)
{
  return sqrt(c->p.eps / c->p.mu) * voltage / c->t0;
}

double dm_cone_limit_voltage(const dm_cone *c)
{
  return c->t0 * sqrt(c->p.mu / c->p.eps);
}

typedef struct {
  const dm_cone *c;
  double G3;
  dm_status st;
} sfun_ctx;

static double sfun(double l, void *ctx)
{
  sfun_ctx *x = ctx;
  double s = 0.0;
  dm_status st =
      dm_homog_incompressible(x->c->model, &x->c->p, DM_HOMOG_PURESHEAR, l, x->G3, &s, NULL);
  if (st) x->st = st;
  return s / x->c->p.mu;
}

dm_status dm_cone_solve(const dm_cone *c, double voltage, dm_cone_state *out)
{
  out->voltage = voltage;
  out->ehat = dm_cone_ehat(c, voltage);
  out->iterations = 0;
  if (voltage == 0.0) {
    out->stretch = 1.0, out->apex = 0.0;
    return DM_OK;
  }
  sfun_ctx x = {c, voltage / c->t0, DM_OK};
  /* s(1) < 0 under any field; march up until s > 0 (bracket) or the model
   * leaves its domain, halving the step towards a domain boundary. */
  double lo = 1.0, hi = 1.0, step = 0.05, shi = sfun(1.0, &x);
  while (shi < 0.0) {
    const double trial = hi + step;
    if (trial > 100.0 || step < 1e-12)
      return dm_error_set(DM_ERR_SOLVE,
                          "no equilibrium at %g V (E_hat = %.4f): the %s film has no stable "
                          "pure-shear state (electromechanical instability%s)",
                          voltage, out->ehat, c->model->name,
                          strcmp(c->model->name, "neohookean") ? "" : ", E_hat >= 1");
    x.st = DM_OK;
    const double st = sfun(trial, &x);
    if (x.st) {
      step *= 0.5;
      continue;
    }
    lo = hi, hi = trial, shi = st;
    step *= 1.5;
  }
  gsl_function fn = {sfun, &x};
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &fn, lo, hi);
  int status = GSL_CONTINUE, it = 0;
  while (status == GSL_CONTINUE && it < 200) {
    it++;
    gsl_root_fsolver_iterate(s);
    status =
        gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0, 1e-15);
  }
  const double l = gsl_root_fsolver_root(s);
  gsl_root_fsolver_free(s);
  if (status != GSL_SUCCESS)
    return dm_error_set(DM_ERR_SOLVE, "cone stretch did not converge at %g V", voltage);
  double ds = 0.0;
  dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, l, x.G3, NULL, &ds);
  if (!(ds > 0.0))
    return dm_error_set(DM_ERR_SOLVE, "equilibrium at %g V (stretch %.5f) is unstable", voltage, l);
  out->stretch = l;
  out->apex = c->R * sqrt(l * l - 1.0);
  out->iterations = it;
  return DM_OK;
}

double dm_cone_profile_z(const dm_cone *c, const dm_cone_state *s, double r)
{
  return r >= c->R ? 0.0 : (c->R - r) * sqrt(s->stretch * s->stretch - 1.0);
}

/* F = -pi R m t0 s(l) sqrt(l^2 - 1)/l at l = sqrt(1 + (dz/R)^2). */
static double force_factor(const dm_cone *c, double dz, double *l)
{
  const double x = dz / c->R;
  *l = sqrt(1.0 + x * x);
  return -M_PI * c->R * c->m * c->t0 * x / *l;
}

dm_status dm_cone_force(const dm_cone *c, double voltage, double dz, double *force)
{
  double l, s;
  const double k = force_factor(c, dz, &l);
  dm_status st =
      dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, l, voltage / c->t0, &s, NULL);
  if (st) return dm_error_prefix(st, "force at apex displacement %g m: ", dz);
  *force = k * s;
  return DM_OK;
}

dm_status dm_cone_forcemap(const dm_cone *c, int nv, const double *v, int nd, const double *d,
                           double *F)
{
  const double vref = dm_cone_limit_voltage(c); /* any nonzero voltage; O(1) field */
  for (int j = 0; j < nd; j++) {
    double l, s0, s1;
    const double k = force_factor(c, d[j], &l);
    dm_status st = dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, l, 0.0, &s0, NULL);
    if (!st)
      st = dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, l, vref / c->t0, &s1, NULL);
    if (st) return dm_error_prefix(st, "force at apex displacement %g m: ", d[j]);
    const double a = k * s0, b = k * (s1 - s0) / (vref * vref);
    for (int i = 0; i < nv; i++) F[(size_t)i * nd + j] = a + b * v[i] * v[i];
  }
  return DM_OK;
}
