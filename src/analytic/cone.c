#include "demorph/cone.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdlib.h>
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

/* the exact path, one root find per point */
static dm_status apex_each(const dm_cone *c, int n, const double *v, double *apex)
{
  for (int i = 0; i < n; i++) {
    dm_cone_state s;
    const dm_status st = dm_cone_solve(c, v[i], &s);
    if (st) return st;
    apex[i] = s.apex;
  }
  return DM_OK;
}

/* t in [0, 1] where the cubic Hermite interpolant of X over one interval
 * (rise dx = x1 - x0, end slopes d0, d1 times the interval length) rises by
 * r = T - x0: Newton, kept inside a bisection bracket (the interpolant of an
 * increasing X need not be monotone where dX/dl -> 0 at the limit point).
 * Written in the rise, every term scales with t for small t: t comes out to
 * relative round-off (on the first interval l - 1 = t h, and the apex goes
 * as its root). */
static double hermite_invert(double dx, double d0, double d1, double r)
{
  double lo = 0, hi = 1, t = dx > 0 ? r / dx : 0.5;
  t = fmin(fmax(t, 0.0), 1.0);
  for (int it = 0; it < 60; it++) {
    const double t2 = t * t, t3 = t2 * t;
    const double H = (3 * t2 - 2 * t3) * dx + (t3 - 2 * t2 + t) * d0 + (t3 - t2) * d1 - r;
    const double dH = (6 * t - 6 * t2) * dx + (3 * t2 - 4 * t + 1) * d0 + (3 * t2 - 2 * t) * d1;
    if (H == 0) return t;
    if (H < 0)
      lo = t;
    else
      hi = t;
    double tn = dH > 0 ? t - H / dH : 0.5 * (lo + hi);
    if (!(tn >= lo && tn <= hi)) tn = 0.5 * (lo + hi);
    if (fabs(tn - t) <= 1e-15 * tn || hi - lo <= 1e-15 * tn) return tn;
    t = tn;
  }
  return t;
}

dm_status dm_cone_apex_many(const dm_cone *c, int n, const double *v, double *apex)
{
  double vmax = 0;
  for (int i = 0; i < n; i++) vmax = fmax(vmax, v[i]);
  if (n < 64 || !(vmax > 0)) return apex_each(c, n, v, apex);
  dm_cone_state top;
  dm_status st = dm_cone_solve(c, vmax, &top);
  if (st) return st;
  /* a reference field (E_hat = 1), and the check that s is quadratic in it */
  const double G1 = dm_cone_limit_voltage(c) / c->t0, lt = top.stretch;
  double s0, s1, s2;
  if (dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, lt, 0, &s0, NULL) ||
      dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, lt, G1, &s1, NULL) ||
      dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, lt, 2 * G1, &s2, NULL) ||
      fabs((s2 - s0) - 4 * (s1 - s0)) > 1e-9 * (fabs(s2 - s0) + fabs(s0)))
    return apex_each(c, n, v, apex);
  enum { NT = DM_CONE_TABLE };
  double *L = malloc(sizeof(double) * 3 * NT);
  if (!L) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  double *X = L + NT, *D = X + NT;
  /* nodes dense at both ends (cosine spacing): at l = 1, where X' changes on
   * the scale l - 1 and the apex goes as sqrt(l - 1), and at lt, next to the
   * limit point or the stiffening lock */
  for (int k = 0; k < NT && !st; k++) {
    double a0 = 0, b0 = 0, a1 = 0, b1 = 0;
    const double u = sin(0.5 * M_PI * k / (NT - 1));
    L[k] = k == NT - 1 ? lt : 1.0 + (lt - 1.0) * u * u;
    st = dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, L[k], 0, &a0, &b0);
    if (!st) st = dm_homog_incompressible(c->model, &c->p, DM_HOMOG_PURESHEAR, L[k], G1, &a1, &b1);
    const double q = (a1 - a0) / (G1 * G1), dq = (b1 - b0) / (G1 * G1);
    X[k] = k ? -a0 / q : 0.0; /* s_mech(1) = 0 */
    D[k] = -(b0 * q - a0 * dq) / (q * q);
    if (!st && !(q < 0 && isfinite(X[k]) && (k == 0 || X[k] >= X[k - 1]))) st = DM_ERR_SOLVE;
  }
  if (st) { /* not the branch the table assumes: solve each point */
    free(L);
    return apex_each(c, n, v, apex);
  }
  /* the interval of a field from a uniform index over X (no search per point) */
  enum { NI = 4 * NT };
  int *start = malloc(sizeof(int) * (NI + 1));
  if (!start) {
    free(L);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  const double xs = NI / X[NT - 1];
  for (int j = 0, k = 0; j <= NI; j++) {
    while (k + 1 < NT - 1 && X[k + 1] * xs <= j) k++;
    start[j] = k;
  }
  for (int i = 0; i < n; i++) {
    if (!(v[i] > 0)) {
      apex[i] = 0;
      continue;
    }
    const double T = (v[i] / c->t0) * (v[i] / c->t0);
    if (T >= X[NT - 1]) {
      apex[i] = c->R * sqrt(lt * lt - 1.0);
      continue;
    }
    int lo = start[(int)(T * xs)]; /* X[lo] <= T < X[lo + 1] */
    while (lo + 1 < NT - 1 && X[lo + 1] <= T) lo++;
    const int hi = lo + 1;
    const double hk = L[hi] - L[lo];
    const double t = hermite_invert(X[hi] - X[lo], hk * D[lo], hk * D[hi], T - X[lo]);
    const double l = L[lo] + t * hk;
    apex[i] = c->R * sqrt(fmax(l * l - 1.0, 0.0));
  }
  free(start);
  free(L);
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
