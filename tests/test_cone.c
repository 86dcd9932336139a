/* Closed-form cone model: the paper's numbers, the generic (kernel-based)
 * solve against the neo-Hookean closed form, Gent, limits and forces. */
#include "demorph/cone.h"
#include "testing.h"

#include <string.h>

int main(void)
{
  dm_actuator a;
  dm_cone c;
  dm_cone_state s;
  dm_actuator_defaults(&a);
  CHECK(dm_actuator_validate(&a) == DM_OK);
  CHECK(dm_cone_init(&c, &a) == DM_OK);
  CHECK(c.n == 10 && c.m == 12);

  /* PHYSICS.md section 2: E_hat(3 kV) = 0.6608, lambda = 1.1542, apex = 8.935 mm */
  CHECK(dm_cone_solve(&c, 3000, &s) == DM_OK);
  CHECK_CLOSE(s.ehat, 0.6608, 5e-5);
  CHECK_CLOSE(s.stretch, 1.1542, 5e-5);
  CHECK_CLOSE(1e3 * s.apex, 8.935, 5e-4);
  /* generic root of s(l) = 0 equals the closed form to round-off */
  for (double v = 250; v <= 4500; v += 250) {
    CHECK(dm_cone_solve(&c, v, &s) == DM_OK);
    const double e = dm_cone_ehat(&c, v), l = pow(1 - e * e, -0.25);
    CHECK_CLOSE(s.stretch, l, 1e-12);
    CHECK_CLOSE(dm_cone_profile_z(&c, &s, 0.0), c.R * sqrt(sqrt(1 / (1 - e * e)) - 1), 1e-15);
    CHECK_CLOSE(dm_cone_profile_z(&c, &s, 0.5 * c.R), 0.5 * s.apex, 1e-15);
  }
  /* past E_hat = 1 there is no equilibrium */
  const double vlim = dm_cone_limit_voltage(&c);
  CHECK_CLOSE(dm_cone_ehat(&c, vlim), 1.0, 1e-14);
  CHECK_CLOSE(vlim, 61e-6 * sqrt(1.2 * 327e3 / (8 * DM_EPS0)), 1e-9);
  CHECK(dm_cone_solve(&c, 0.999 * vlim, &s) == DM_OK);
  CHECK(dm_cone_solve(&c, 1.001 * vlim, &s) == DM_ERR_SOLVE);
  CHECK(strstr(dm_error_message(), "instability") != NULL);

  /* force: zero at the free equilibrium, the paper's formula elsewhere */
  const double k = 327e3 * M_PI * c.R * 12 * 61e-6;
  CHECK(dm_cone_solve(&c, 2500, &s) == DM_OK);
  double F;
  CHECK(dm_cone_force(&c, 2500, s.apex, &F) == DM_OK);
  CHECK_CLOSE(F, 0.0, 1e-10);
  const double e2 = pow(dm_cone_ehat(&c, 2500), 2);
  double fmax = 0, xmax = 0;
  for (double dz = 0; dz <= 10e-3; dz += 0.1e-3) {
    const double x = dz / c.R;
    CHECK(dm_cone_force(&c, 2500, dz, &F) == DM_OK);
    CHECK_CLOSE(F, k * x * (e2 + pow(1 + x * x, -2) - 1), 1e-12);
    if (F > fmax) fmax = F, xmax = dz;
  }
  /* actuation force above 0.5 N, maximum away from zero displacement */
  CHECK(fmax > 0.5);
  CHECK_CLOSE(fmax, 0.5518, 0.0005); /* 0.55177 N at 3.74 mm on a fine grid */
  CHECK_CLOSE(1e3 * xmax, 3.7, 0.11);
  /* force map = pointwise forces */
  double v[3] = {0, 1200, 2500}, d[4] = {0, 1e-3, 4e-3, 9e-3}, map[12];
  CHECK(dm_cone_forcemap(&c, 3, v, 4, d, map) == DM_OK);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 4; j++) {
      CHECK(dm_cone_force(&c, v[i], d[j], &F) == DM_OK);
      CHECK_CLOSE(map[4 * i + j], F, 1e-12 * (1 + fabs(F)));
    }

  /* Gent (J_lim = 5.7): E_hat^2 = (1 - l^-4)/g, monotonic, no pull-in */
  strcpy(a.elastomer.model, "gent");
  CHECK(dm_cone_init(&c, &a) == DM_OK);
  double lprev = 1;
  for (double v = 500; v <= 9000; v += 500) {
    CHECK(dm_cone_solve(&c, v, &s) == DM_OK);
    const double l = s.stretch, g = 1 - (l * l + 1 / (l * l) - 2) / 5.7;
    CHECK_CLOSE(pow(dm_cone_ehat(&c, v), 2), (1 - pow(l, -4)) / g, 1e-11);
    CHECK(l > lprev);
    lprev = l;
  }
  CHECK(lprev < 2.5); /* locks before I1 - 3 = 5.7, i.e. l < 2.44 */
  CHECK(dm_cone_solve(&c, 3000, &s) == DM_OK);
  CHECK(s.stretch < 1.1542 && s.stretch > 1.14); /* stiffening lowers it slightly */
  /* a displacement beyond the lock is a domain error, not a NaN */
  CHECK(dm_cone_force(&c, 1000, 60e-3, &F) == DM_ERR_DOMAIN);

  /* many points at once (the table over the stretch) against one root find
   * per point: neo-Hookean up to 0.9999 of pull-in (l = 8.4: l(V) is nearly
   * vertical there) and against its closed form, Gent far into stiffening,
   * Mooney-Rivlin; random order, repeats, 0 V. Both are limited by l - 1 in
   * double precision at the smallest voltages (l - 1 ~ 1e-8 at 1 V). */
  {
    enum { NP = 3000 };
    static double vv[NP], za[NP];
    const char *models[3] = {"neohookean", "gent", "mooney-rivlin"};
    for (int m = 0; m < 3; m++) {
      strcpy(a.elastomer.model, models[m]);
      CHECK(dm_cone_init(&c, &a) == DM_OK);
      const double vtop = m == 1 ? 9000 : 0.9999 * dm_cone_limit_voltage(&c);
      for (int i = 0; i < NP; i++) vv[i] = i % 97 == 0 ? 0.0 : vtop * (i == 5 ? 1.0 : t_rand());
      vv[7] = vv[8], vv[9] = 1e-3 * vtop;
      CHECK(dm_cone_apex_many(&c, NP, vv, za) == DM_OK);
      double worst = 0, wclosed = 0;
      for (int i = 0; i < NP; i++) {
        CHECK(dm_cone_solve(&c, vv[i], &s) == DM_OK);
        /* (a root find to 1e-15 in l leaves sqrt(l - 1) uncertain by 1e-15 / sqrt(l - 1)) */
        const double e =
            fabs(za[i] - s.apex) / (1e-9 * s.apex + 1e-15 * c.R / sqrt(s.stretch - 1 + 1e-300));
        if (e > worst) worst = e;
        if (m == 0 && vv[i] > 0) {
          const double E = dm_cone_ehat(&c, vv[i]), x = expm1(-0.25 * log1p(-E * E));
          const double z = c.R * sqrt(x * (2 + x)), ez = fabs(za[i] - z) / z;
          if (ez > wclosed) wclosed = ez;
        }
      }
      printf("%s: apex table vs root find, worst %.3g of its tolerance\n", models[m], worst);
      CHECK(worst <= 1.0);
      if (m == 0) {
        printf("neohookean: apex table vs closed form, worst relative %.3g\n", wclosed);
        CHECK_CLOSE(wclosed, 0.0, 2e-8);
      }
    }
    /* past the pull-in: the same error as one solve */
    strcpy(a.elastomer.model, "neohookean");
    CHECK(dm_cone_init(&c, &a) == DM_OK);
    vv[3] = 1.001 * dm_cone_limit_voltage(&c);
    CHECK(dm_cone_apex_many(&c, NP, vv, za) == DM_ERR_SOLVE);
  }
  TEST_DONE();
}
