/* Material and permittivity fits on synthetic data made from known
 * parameters: exact recovery without noise, recovery within the reported
 * standard errors with 1 % noise. */
#include "demorph/cone.h"
#include "demorph/fit.h"
#include "testing.h"

#include <string.h>

static double gauss(void)
{
  const double u1 = t_rand() + 1e-300, u2 = t_rand();
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

static void make_uniaxial(const char *model, dm_params p, int n, double l0, double l1, double noise,
                          double *l, double *s)
{
  for (int i = 0; i < n; i++) {
    l[i] = l0 + (l1 - l0) * i / (n - 1);
    dm_homog_incompressible(dm_model_find(model), &p, DM_HOMOG_UNIAXIAL, l[i], 0, &s[i], NULL);
    s[i] *= 1 + noise * gauss();
  }
}

int main(void)
{
  enum { N = 60 };
  double l[N], s[N];
  dm_fit_result r;
  const dm_model *gent = dm_model_find("gent"), *nh = dm_model_find("neohookean"),
                 *mr = dm_model_find("mooney-rivlin");
  /* Gent, the paper's elastomer */
  make_uniaxial("gent", (dm_params){327e3, 1, 5.7, 0, 0}, N, 1.0, 2.6, 0.0, l, s);
  CHECK(dm_fit_uniaxial(gent, N, l, s, 0, 0, &r) == DM_OK);
  CHECK_REL(r.mu, 327e3, 1e-6);
  CHECK_REL(r.jlim, 5.7, 1e-6);
  CHECK_CLOSE(r.r2, 1.0, 1e-10);
  CHECK(r.npts == N);
  int inside = 0;
  for (int rep = 0; rep < 20; rep++) {
    /* 1 % noise proportional to the stress, fitted with relative residuals */
    make_uniaxial("gent", (dm_params){327e3, 1, 5.7, 0, 0}, N, 1.0, 2.6, 0.01, l, s);
    CHECK(dm_fit_uniaxial(gent, N, l, s, 0, 1, &r) == DM_OK);
    CHECK(r.mu_se > 0 && r.mu_se < 0.01 * r.mu && r.jlim_se > 0 && r.jlim_se < 0.1 * r.jlim);
    CHECK_CLOSE(r.mu, 327e3, 3 * r.mu_se);
    CHECK_CLOSE(r.jlim, 5.7, 3 * r.jlim_se);
    inside += fabs(r.mu - 327e3) < r.mu_se;
    CHECK(r.r2 > 0.99);
  }
  /* about 68 % of 1-sigma intervals hold the truth if the errors are right */
  CHECK(inside >= 8 && inside <= 19);
  /* constant noise of 1 % of the largest stress, ordinary least squares */
  inside = 0;
  for (int rep = 0; rep < 20; rep++) {
    make_uniaxial("gent", (dm_params){327e3, 1, 5.7, 0, 0}, N, 1.0, 2.6, 0.0, l, s);
    const double smax = s[N - 1];
    for (int i = 0; i < N; i++) s[i] += 0.01 * smax * gauss();
    CHECK(dm_fit_uniaxial(gent, N, l, s, 0, 0, &r) == DM_OK);
    CHECK_CLOSE(r.mu, 327e3, 3 * r.mu_se);
    CHECK_CLOSE(r.jlim, 5.7, 3 * r.jlim_se);
    inside += fabs(r.jlim - 5.7) < r.jlim_se;
  }
  CHECK(inside >= 8 && inside <= 19);
  /* ring material: neo-Hookean on the first 1 % of a curve that yields after it */
  make_uniaxial("neohookean", (dm_params){136e6, 1, 1, 0, 0}, N, 1.0, 1.05, 0.0, l, s);
  for (int i = 0; i < N; i++)
    if (l[i] > 1.012) s[i] = 0.6 * s[i];
  CHECK(dm_fit_uniaxial(nh, N, l, s, 0.01, 0, &r) == DM_OK);
  CHECK_REL(r.mu, 136e6, 1e-6);
  CHECK(r.npts == 12);
  CHECK(isnan(r.jlim) && isnan(r.c2));
  /* Mooney-Rivlin */
  make_uniaxial("mooney-rivlin", (dm_params){400e3, 1, 1, 60e3, 0}, N, 0.8, 2.5, 0.0, l, s);
  CHECK(dm_fit_uniaxial(mr, N, l, s, 0, 0, &r) == DM_OK);
  CHECK_REL(r.mu, 400e3, 1e-6);
  CHECK_REL(r.c2, 60e3, 1e-5);
  /* too few points */
  CHECK(dm_fit_uniaxial(gent, 2, l, s, 0, 0, &r) == DM_ERR_INPUT);
  CHECK(dm_fit_uniaxial(nh, N, l, s, 1e-9, 0, &r) == DM_ERR_INPUT);

  /* permittivity from apex-voltage data of the paper's actuator */
  dm_actuator a;
  dm_cone c;
  dm_fitp_result q;
  double v[31], z[31];
  dm_actuator_defaults(&a);
  dm_cone_init(&c, &a);
  for (int i = 0; i < 31; i++) {
    dm_cone_state st;
    v[i] = 100.0 * i;
    dm_cone_solve(&c, v[i], &st);
    z[i] = st.apex;
  }
  a.elastomer.permittivity = 5; /* the fit must not depend on this starting value */
  CHECK(dm_fit_cone_apex(&a, DM_FIT_PERMITTIVITY, 31, v, z, 0, &q) == DM_OK);
  CHECK_REL(q.value, 8.0, 1e-6);
  a.elastomer.permittivity = 8, a.elastomer.shear_modulus = 200e3;
  CHECK(dm_fit_cone_apex(&a, DM_FIT_SHEAR_MODULUS, 31, v, z, 0, &q) == DM_OK);
  CHECK_REL(q.value, 327e3, 1e-6);
  a.elastomer.shear_modulus = 327e3;
  int pin = 0;
  for (int rep = 0; rep < 20; rep++) {
    double zn[31];
    for (int i = 0; i < 31; i++) zn[i] = z[i] * (1 + 0.01 * gauss());
    CHECK(dm_fit_cone_apex(&a, DM_FIT_PERMITTIVITY, 31, v, zn, 1, &q) == DM_OK);
    CHECK(q.se > 0 && q.se < 0.05);
    CHECK_CLOSE(q.value, 8.0, 3 * q.se);
    pin += fabs(q.value - 8.0) < q.se;
  }
  CHECK(pin >= 8 && pin <= 19);
  /* Gent backend: recover J_lim-stiffened data */
  strcpy(a.elastomer.model, "gent");
  dm_cone_init(&c, &a);
  for (int i = 0; i < 31; i++) {
    dm_cone_state st;
    dm_cone_solve(&c, 150.0 * i, &st);
    v[i] = 150.0 * i, z[i] = st.apex;
  }
  a.elastomer.permittivity = 12;
  CHECK(dm_fit_cone_apex(&a, DM_FIT_PERMITTIVITY, 31, v, z, 0, &q) == DM_OK);
  CHECK_REL(q.value, 8.0, 1e-6);
  CHECK(dm_fit_cone_apex(&a, DM_FIT_PERMITTIVITY, 1, v + 5, z + 5, 0, &q) == DM_ERR_INPUT);
  TEST_DONE();
}
