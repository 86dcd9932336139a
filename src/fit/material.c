/* Uniaxial fits. Parameters are mapped so that every trial is admissible:
 * mu = mu0 exp(x0) > 0, Gent J_lim = jmin + exp(x1) above the data's largest
 * I1 - 3 (no lock inside the data), Mooney-Rivlin c2 = mu0 x1. */
#include "demorph/fit.h"

#include "nlls.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  const dm_model *m;
  int n, kind;             /* kind: 0 neo-Hookean-like (mu), 1 gent, 2 mooney-rivlin */
  const double *l, *s, *w; /* w: residual scale of each point */
  double mu0, jmin;
} ufit;

static dm_params uparams(const ufit *u, const gsl_vector *x)
{
  dm_params p = {u->mu0 * exp(gsl_vector_get(x, 0)), 1.0, 1.0, 0.0, 0.0};
  if (u->kind == 1) p.jlim = u->jmin + exp(gsl_vector_get(x, 1));
  if (u->kind == 2) p.c2 = u->mu0 * gsl_vector_get(x, 1);
  return p;
}

static int ufit_f(const gsl_vector *x, void *ctx, gsl_vector *f)
{
  const ufit *u = ctx;
  const dm_params p = uparams(u, x);
  for (int i = 0; i < u->n; i++) {
    double s;
    if (dm_homog_incompressible(u->m, &p, DM_HOMOG_UNIAXIAL, u->l[i], 0.0, &s, NULL))
      return GSL_EDOM;
    gsl_vector_set(f, (size_t)i, (s - u->s[i]) / u->w[i]);
  }
  return GSL_SUCCESS;
}

dm_status dm_fit_uniaxial(const dm_model *m, int n, const double *l, const double *s,
                          double strain_max, int relative, dm_fit_result *out)
{
  memset(out, 0, sizeof *out);
  out->jlim = out->jlim_se = out->c2 = out->c2_se = NAN;
  const int kind = !strcmp(m->name, "gent") ? 1 : !strcmp(m->name, "mooney-rivlin") ? 2 : 0;
  const int np = kind ? 2 : 1;
  double *ll = malloc(sizeof(double) * (size_t)(n > 0 ? n : 1));
  double *ss = malloc(sizeof(double) * (size_t)(n > 0 ? n : 1));
  double *ww = malloc(sizeof(double) * (size_t)(n > 0 ? n : 1));
  if (!ll || !ss || !ww) {
    free(ll), free(ss), free(ww);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  int k = 0;
  double num = 0, den = 0, jmin = 0, smean = 0;
  for (int i = 0; i < n; i++) {
    if (strain_max > 0 && fabs(l[i] - 1.0) > strain_max) continue;
    ll[k] = l[i], ss[k] = s[i];
    /* neo-Hookean least squares s = mu (l - l^-2) for the starting guess */
    const double g = l[i] - 1.0 / (l[i] * l[i]);
    num += g * s[i], den += g * g;
    jmin = fmax(jmin, l[i] * l[i] + 2.0 / l[i] - 3.0);
    smean += s[i];
    k++;
  }
  out->npts = k;
  if (k < np + 1) {
    free(ll), free(ss), free(ww);
    return dm_error_set(DM_ERR_INPUT,
                        "%d data point%s in the fitted range; the %s fit needs at least %d "
                        "(parameters + 1)",
                        k, k == 1 ? "" : "s", m->name, np + 1);
  }
  smean /= k;
  const double mu0 = den > 0 && num > 0 ? num / den : 1e5;
  double smax = 0;
  for (int i = 0; i < k; i++) smax = fmax(smax, fabs(ss[i]));
  /* relative: residuals divided by the data (floored at 1e-3 of the largest) */
  for (int i = 0; i < k; i++) ww[i] = relative ? fmax(fabs(ss[i]), 1e-3 * smax) : mu0;
  ufit u = {m, k, kind, ll, ss, ww, mu0, jmin};
  const double x0[2] = {0.0, kind == 1 ? log(fmax(jmin, 1.0) * 2.0) : 0.0};
  dm_nlls res = {0};
  const int st = dm_nlls_solve(ufit_f, &u, (size_t)k, (size_t)np, x0, 500, &res);
  dm_status ret = DM_OK;
  if (st != GSL_SUCCESS) {
    ret = dm_error_set(DM_ERR_SOLVE, "the %s fit did not converge (%s after %d iterations)",
                       m->name, gsl_strerror(st), res.iterations);
  } else {
    const double s2 = res.chi2 / (k - np); /* residual variance (normalised) */
    const dm_params p = uparams(&u, res.x);
    double rss = 0;
    for (int i = 0; i < k; i++) rss += pow(gsl_vector_get(res.f, (size_t)i) * ww[i], 2);
    out->mu = p.mu;
    out->mu_se = p.mu * sqrt(s2 * gsl_matrix_get(res.cov, 0, 0));
    if (kind == 1) {
      out->jlim = p.jlim;
      out->jlim_se = (p.jlim - jmin) * sqrt(s2 * gsl_matrix_get(res.cov, 1, 1));
    }
    if (kind == 2) {
      out->c2 = p.c2;
      out->c2_se = mu0 * sqrt(s2 * gsl_matrix_get(res.cov, 1, 1));
    }
    double tss = 0;
    for (int i = 0; i < k; i++) tss += (ss[i] - smean) * (ss[i] - smean);
    out->r2 = tss > 0 ? 1.0 - rss / tss : 1.0;
    out->rms = sqrt(rss / k);
    out->iterations = res.iterations;
  }
  dm_nlls_free(&res);
  free(ll), free(ss), free(ww);
  return ret;
}
