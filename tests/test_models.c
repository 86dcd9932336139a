/* Constitutive kernels: consistent tangents against central differences,
 * stress-free reference, frame indifference, homogeneous closed forms
 * (PHYSICS.md section 3) and the pure-shear film under voltage. */
#include "demorph/model.h"
#include "testing.h"

#include <gsl/gsl_multiroots.h>
#include <stdlib.h>
#include <string.h>

static void rand_rotation(double Q[9])
{
  double q[4], n = 0;
  for (int i = 0; i < 4; i++) q[i] = 2 * t_rand() - 1, n += q[i] * q[i];
  n = sqrt(n);
  for (int i = 0; i < 4; i++) q[i] /= n;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  memcpy(Q, R, sizeof R);
}

static void matmul(const double A[9], const double B[9], double C[9])
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      C[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
    }
}

/* Random F = Q1 diag(l) Q2 with principal stretches in [0.5, 2], J in [0.9, 1.1]. */
static void rand_F(double F[9])
{
  double Q1[9], Q2[9], T[9];
  double l1 = 0.6 + 1.4 * t_rand(), l2 = 0.6 + 1.4 * t_rand(), J = 0.9 + 0.2 * t_rand();
  double l3 = J / (l1 * l2);
  if (l3 < 0.5) l3 = 0.5;
  const double Dg[9] = {l1, 0, 0, 0, l2, 0, 0, 0, l3};
  rand_rotation(Q1);
  rand_rotation(Q2);
  matmul(Q1, Dg, T);
  matmul(T, Q2, F);
}

static double maxabs(const double *a, int n)
{
  double m = 0;
  for (int i = 0; i < n; i++) m = fmax(m, fabs(a[i]));
  return m;
}

/* Compare analytic tangents of one state with central differences. */
static void fd_check(const dm_model *m, const dm_params *p, const double F[9], const double G[3],
                     double gscale)
{
  dm_eval3 e, ep, em;
  const unsigned all = DM_EVAL_ENERGY | DM_EVAL_STRESS | DM_EVAL_TANGENT;
  if (dm_model_eval3(m, p, F, G, all, &e)) {
    CHECK(!"eval failed");
    return;
  }
  double Afd[81], Bfd[27], Cfd[9], Pfd[9], Dfd[3];
  const double hF = 1e-6, hG = 1e-6 * gscale;
  for (int c = 0; c < 9; c++) {
    double Fp[9], Fm[9];
    memcpy(Fp, F, sizeof Fp);
    memcpy(Fm, F, sizeof Fm);
    Fp[c] += hF, Fm[c] -= hF;
    dm_model_eval3(m, p, Fp, G, DM_EVAL_ENERGY | DM_EVAL_STRESS, &ep);
    dm_model_eval3(m, p, Fm, G, DM_EVAL_ENERGY | DM_EVAL_STRESS, &em);
    Pfd[c] = (ep.W - em.W) / (2 * hF);
    for (int r = 0; r < 9; r++) Afd[9 * r + c] = (ep.P[r] - em.P[r]) / (2 * hF);
  }
  for (int b = 0; b < 3; b++) {
    double Gp[3] = {G[0], G[1], G[2]}, Gm[3] = {G[0], G[1], G[2]};
    Gp[b] += hG, Gm[b] -= hG;
    dm_model_eval3(m, p, F, Gp, DM_EVAL_ENERGY | DM_EVAL_STRESS, &ep);
    dm_model_eval3(m, p, F, Gm, DM_EVAL_ENERGY | DM_EVAL_STRESS, &em);
    Dfd[b] = -(ep.W - em.W) / (2 * hG);
    for (int r = 0; r < 9; r++) Bfd[3 * r + b] = (ep.P[r] - em.P[r]) / (2 * hG);
    for (int r = 0; r < 3; r++) Cfd[3 * r + b] = (ep.D[r] - em.D[r]) / (2 * hG);
  }
  double dA[81], dB[27], dC[9], dP[9], dD[3];
  for (int i = 0; i < 81; i++) dA[i] = Afd[i] - e.A[i];
  for (int i = 0; i < 27; i++) dB[i] = Bfd[i] - e.B[i];
  for (int i = 0; i < 9; i++) dC[i] = Cfd[i] - e.C[i], dP[i] = Pfd[i] - e.P[i];
  for (int i = 0; i < 3; i++) dD[i] = Dfd[i] - e.D[i];
  /* block scales: mu for A and P, mu/gscale for B and D, mu/gscale^2 for C */
  const double sA = fmax(maxabs(e.A, 81), p->mu), sB = fmax(maxabs(e.B, 27), p->mu / gscale);
  const double sC = fmax(maxabs(e.C, 9), p->mu / (gscale * gscale));
  CHECK_CLOSE(maxabs(dA, 81) / sA, 0, 1e-6);
  CHECK_CLOSE(maxabs(dB, 27) / sB, 0, 1e-6);
  CHECK_CLOSE(maxabs(dC, 9) / sC, 0, 1e-6);
  CHECK_CLOSE(maxabs(dP, 9) / fmax(maxabs(e.P, 9), p->mu), 0, 1e-6);
  CHECK_CLOSE(maxabs(dD, 3) / fmax(maxabs(e.D, 3), p->mu / gscale), 0, 1e-6);
}

static void test_tangents(const dm_model *m, dm_params p)
{
  const double g0 = sqrt(p.mu / p.eps); /* field of the pure-shear pull-in, H = 1 */
  for (int n = 0; n < 40; n++) {
    double F[9], G[3], nrm = 0;
    rand_F(F);
    for (int i = 0; i < 3; i++) G[i] = 2 * t_rand() - 1, nrm += G[i] * G[i];
    const double phi = 0.9 * t_rand();
    for (int i = 0; i < 3; i++) G[i] *= phi * g0 / sqrt(nrm);
    fd_check(m, &p, F, G, g0);
  }
  /* the axisymmetric form is the 3D law restricted to (r, z, theta) */
  const double Fa[5] = {1.13, 0.21, -0.08, 0.87, 1.05}, Ga[2] = {0.1 * g0, 0.6 * g0};
  const double F3[9] = {Fa[0], Fa[1], 0, Fa[2], Fa[3], 0, 0, 0, Fa[4]}, G3[3] = {Ga[0], Ga[1], 0};
  dm_evalax ax;
  dm_eval3 e3;
  const unsigned all = DM_EVAL_ENERGY | DM_EVAL_STRESS | DM_EVAL_TANGENT;
  CHECK(dm_model_eval_axisym(m, &p, Fa, Ga, all, &ax) == DM_OK);
  CHECK(dm_model_eval3(m, &p, F3, G3, all, &e3) == DM_OK);
  CHECK_REL(ax.W, e3.W, 1e-14);
  CHECK_REL(ax.P[4], e3.P[8], 1e-14);
  CHECK_REL(ax.A[5 * 4 + 0], e3.A[9 * 8 + 0], 1e-14);
  CHECK_REL(ax.B[2 * 1 + 1], e3.B[3 * 1 + 1], 1e-14);
  CHECK_REL(ax.C[3], e3.C[4], 1e-14);
  /* axisymmetric tangent against its own finite differences */
  double err = 0, scale = 0;
  for (int c = 0; c < 5; c++) {
    double Fp[5], Fm[5];
    dm_evalax ap, am;
    memcpy(Fp, Fa, sizeof Fp), memcpy(Fm, Fa, sizeof Fm);
    Fp[c] += 1e-6, Fm[c] -= 1e-6;
    dm_model_eval_axisym(m, &p, Fp, Ga, DM_EVAL_STRESS, &ap);
    dm_model_eval_axisym(m, &p, Fm, Ga, DM_EVAL_STRESS, &am);
    for (int r = 0; r < 5; r++) {
      err = fmax(err, fabs((ap.P[r] - am.P[r]) / 2e-6 - ax.A[5 * r + c]));
      scale = fmax(scale, fabs(ax.A[5 * r + c]));
    }
  }
  CHECK_CLOSE(err / scale, 0, 1e-6);
}

static void test_reference_and_objectivity(const dm_model *m, dm_params p)
{
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Z[3] = {0, 0, 0};
  dm_eval3 e, eq;
  CHECK(dm_model_eval3(m, &p, I, Z, DM_EVAL_ENERGY | DM_EVAL_STRESS, &e) == DM_OK);
  CHECK_CLOSE(e.W, 0, 1e-14 * p.mu);
  CHECK_CLOSE(maxabs(e.P, 9), 0, 1e-13 * p.mu);
  const double g0 = sqrt(p.mu / p.eps);
  for (int n = 0; n < 10; n++) {
    double F[9], Q[9], QF[9], QP[9];
    const double G[3] = {0.2 * g0, -0.3 * g0, 0.5 * g0};
    rand_F(F);
    rand_rotation(Q);
    matmul(Q, F, QF);
    dm_model_eval3(m, &p, F, G, DM_EVAL_ENERGY | DM_EVAL_STRESS, &e);
    dm_model_eval3(m, &p, QF, G, DM_EVAL_ENERGY | DM_EVAL_STRESS, &eq);
    matmul(Q, e.P, QP);
    double dp = 0;
    for (int i = 0; i < 9; i++) dp = fmax(dp, fabs(QP[i] - eq.P[i]));
    CHECK_CLOSE(eq.W, e.W, 1e-12 * p.mu);
    CHECK_CLOSE(dp / fmax(maxabs(e.P, 9), p.mu), 0, 1e-12);
    CHECK_CLOSE(eq.D[2], e.D[2], 1e-12 * fmax(fabs(e.D[2]), p.mu / g0));
  }
}

/* Homogeneous incompressible Cauchy stresses against PHYSICS.md section 3. */
static void test_homogeneous(const dm_model *m, dm_params p)
{
  for (double l = 0.7; l <= 2.01; l += 0.1) {
    const double I1u = l * l + 2 / l, I1e = 2 * l * l + pow(l, -4), I1s = l * l + 1 + 1 / (l * l);
    /* neo-Hookean and Gent: mu (...)/g; Mooney-Rivlin: 2 (...)(c1 + c2 x) */
    double fu = 1, fe = 1, fs = 1;
    if (!strcmp(m->name, "gent"))
      fu = 1 / (1 - (I1u - 3) / p.jlim), fe = 1 / (1 - (I1e - 3) / p.jlim),
      fs = 1 / (1 - (I1s - 3) / p.jlim);
    if (!strcmp(m->name, "mooney-rivlin")) {
      const double c1 = p.mu / 2 - p.c2;
      fu = 2 * (c1 + p.c2 / l) / p.mu, fe = 2 * (c1 + p.c2 * l * l) / p.mu,
      fs = 2 * (c1 + p.c2) / p.mu;
    }
    double s;
    const double tol = 1e-12 * p.mu * (1 + l * l);
    CHECK(dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, l, 0, &s, NULL) == DM_OK);
    CHECK_CLOSE(l * s, p.mu * (l * l - 1 / l) * fu, tol);
    CHECK(dm_homog_incompressible(m, &p, DM_HOMOG_EQUIBIAXIAL, l, 0, &s, NULL) == DM_OK);
    CHECK_CLOSE(l * s / 2, p.mu * (l * l - pow(l, -4)) * fe, tol);
    CHECK(dm_homog_incompressible(m, &p, DM_HOMOG_PURESHEAR, l, 0, &s, NULL) == DM_OK);
    CHECK_CLOSE(l * s, p.mu * (l * l - 1 / (l * l)) * fs, tol);
  }
  /* ds is the derivative of s */
  double s1, s2, ds;
  dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, 1.5 + 1e-6, 0.3, &s1, NULL);
  dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, 1.5 - 1e-6, 0.3, &s2, NULL);
  dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, 1.5, 0.3, NULL, &ds);
  CHECK_REL(ds, (s1 - s2) / 2e-6, 1e-7);
}

/* Nearly incompressible uniaxial test: lateral stretch solved so the lateral
 * stress vanishes; the axial Cauchy stress approaches the closed form. */
static void test_uniaxial_compressible(const dm_model *m, dm_params p)
{
  const double l = 1.8, Z[3] = {0, 0, 0};
  double q = 1 / sqrt(l);
  dm_eval3 e;
  for (int it = 0; it < 50; it++) {
    const double F[9] = {l, 0, 0, 0, q, 0, 0, 0, q};
    dm_model_eval3(m, &p, F, Z, DM_EVAL_STRESS | DM_EVAL_TANGENT, &e);
    const double r = e.P[4] + e.P[8],
                 dr = e.A[9 * 4 + 4] + e.A[9 * 4 + 8] + e.A[9 * 8 + 4] + e.A[9 * 8 + 8];
    q -= r / dr;
    if (fabs(r) < 1e-13 * p.mu) break;
  }
  const double J = l * q * q;
  CHECK_CLOSE(e.P[4], 0, 1e-10 * p.mu);
  double s;
  dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, l, 0, &s, NULL);
  CHECK_REL(e.P[0] * l / J, l * s, 2e-3); /* penalty error ~ mu/kappa */
  CHECK_CLOSE(J, 1, 1e-3);
}

/* Pure-shear film: F = diag(l1, 1, l3), field through 3, both faces
 * traction-free: P11 = P33 = 0, solved with GSL and the kernel's tangent. */
typedef struct {
  const dm_model *m;
  const dm_params *p;
  double G3;
} film_ctx;

static int film_fdf(const gsl_vector *x, void *ctx, gsl_vector *f, gsl_matrix *J)
{
  const film_ctx *c = ctx;
  const double F[9] = {gsl_vector_get(x, 0), 0, 0, 0, 1, 0, 0, 0, gsl_vector_get(x, 1)};
  const double G[3] = {0, 0, c->G3};
  dm_eval3 e;
  if (dm_model_eval3(c->m, c->p, F, G, DM_EVAL_STRESS | DM_EVAL_TANGENT, &e)) return GSL_EDOM;
  if (f) gsl_vector_set(f, 0, e.P[0] / c->p->mu), gsl_vector_set(f, 1, e.P[8] / c->p->mu);
  if (J) {
    gsl_matrix_set(J, 0, 0, e.A[0] / c->p->mu), gsl_matrix_set(J, 0, 1, e.A[8] / c->p->mu);
    gsl_matrix_set(J, 1, 0, e.A[72] / c->p->mu), gsl_matrix_set(J, 1, 1, e.A[80] / c->p->mu);
  }
  return GSL_SUCCESS;
}
static int film_f(const gsl_vector *x, void *c, gsl_vector *f)
{
  return film_fdf(x, c, f, NULL);
}
static int film_df(const gsl_vector *x, void *c, gsl_matrix *J)
{
  return film_fdf(x, c, NULL, J);
}

/* Continuation in Phi from the flat state, each step started from the last. */
static double film_stretch(const dm_model *m, const dm_params *p, double Phi)
{
  film_ctx c = {m, p, 0};
  gsl_multiroot_function_fdf fn = {film_f, film_df, film_fdf, 2, &c};
  gsl_multiroot_fdfsolver *s = gsl_multiroot_fdfsolver_alloc(gsl_multiroot_fdfsolver_newton, 2);
  gsl_vector *x = gsl_vector_alloc(2);
  gsl_vector_set(x, 0, 1), gsl_vector_set(x, 1, 1);
  int st = GSL_SUCCESS;
  const int nstep = 50;
  for (int k = 1; k <= nstep && st == GSL_SUCCESS; k++) {
    c.G3 = Phi * k / nstep * sqrt(p->mu / p->eps);
    gsl_multiroot_fdfsolver_set(s, &fn, x);
    st = GSL_CONTINUE;
    for (int it = 0; it < 100 && st == GSL_CONTINUE; it++) {
      if (gsl_multiroot_fdfsolver_iterate(s)) break;
      st = gsl_multiroot_test_residual(s->f, 1e-10);
    }
    gsl_vector_memcpy(x, s->x);
  }
  const double l = st == GSL_SUCCESS ? gsl_vector_get(x, 0) : NAN;
  gsl_vector_free(x);
  gsl_multiroot_fdfsolver_free(s);
  return l;
}

static void test_film(void)
{
  const dm_params nh = {1.0, 1e4, 0, 0, 1.0}, gent = {1.0, 1e4, 20.0, 0, 1.0};
  const double Phi[3] = {0.5, 0.7, 0.9}, lam[3] = {1.07457, 1.18333, 1.51465};
  for (int i = 0; i < 3; i++) {
    CHECK_CLOSE(film_stretch(dm_model_find("neohookean"), &nh, Phi[i]), lam[i], 1e-3);
    CHECK_CLOSE(pow(1 - Phi[i] * Phi[i], -0.25), lam[i], 6e-6); /* the table itself */
  }
  CHECK_CLOSE(film_stretch(dm_model_find("gent"), &gent, 1.0278), 2.0, 2e-3);
  CHECK_CLOSE(film_stretch(dm_model_find("gent"), &gent, 1.2380), 3.0, 2e-3);
  /* exactly incompressible reduced form: s(l) = 0 at the closed-form stretch */
  double s;
  const dm_params nh_inc = {1.0, 1.0, 0, 0, 1.0};
  dm_homog_incompressible(dm_model_find("neohookean"), &nh_inc, DM_HOMOG_PURESHEAR,
                          pow(1 - 0.49, -0.25), 0.7, &s, NULL);
  CHECK_CLOSE(s, 0, 1e-13);
}

static void test_gent_lock(void)
{
  const dm_params p = {327e3, 327e5, 5.7, 0, 7e-11};
  const double F[9] = {3, 0, 0, 0, 1 / sqrt(3.0), 0, 0, 0, 1 / sqrt(3.0)}, Z[3] = {0, 0, 0};
  dm_eval3 e;
  const dm_status st = dm_model_eval3(dm_model_find("gent"), &p, F, Z, DM_EVAL_STRESS, &e);
  CHECK(st == DM_ERR_DOMAIN);
  CHECK(strstr(dm_error_message(), "J_lim") != NULL);
  const double Fbad[9] = {1, 0, 0, 0, 1, 0, 0, 0, -0.5};
  CHECK(dm_model_eval3(dm_model_find("neohookean"), &p, Fbad, Z, DM_EVAL_STRESS, &e) ==
        DM_ERR_DOMAIN);
}

static void test_registry(void)
{
  CHECK(dm_model_count() == 3);
  for (size_t i = 0; i < dm_model_count(); i++)
    CHECK(dm_model_find(dm_model_at(i)->name) == dm_model_at(i));
  CHECK(dm_model_find("hookean") == NULL);
  dm_params p = {327e3, 327e5, 5.7, 0, 7e-11};
  CHECK(dm_model_check(dm_model_find("gent"), &p) == DM_OK);
  p.jlim = 0;
  CHECK(dm_model_check(dm_model_find("gent"), &p) == DM_ERR_INPUT);
  p.jlim = 5.7, p.mu = -1;
  CHECK(dm_model_check(dm_model_find("neohookean"), &p) == DM_ERR_INPUT);
}

int main(void)
{
  const char *names[3] = {"neohookean", "gent", "mooney-rivlin"};
  const dm_params nd[3] = {
      {1.0, 100.0, 0, 0, 1.0}, {1.0, 100.0, 20.0, 0, 1.0}, {1.0, 100.0, 0, 0.15, 1.0}};
  const double eps0 = 8.8541878128e-12;
  const dm_params si[3] = {{327e3, 327e5, 0, 0, 8 * eps0},
                           {327e3, 327e5, 20.0, 0, 8 * eps0},
                           {327e3, 327e5, 0, 0.3 * 327e3, 8 * eps0}};
  for (int i = 0; i < 3; i++) {
    const dm_model *m = dm_model_find(names[i]);
    test_tangents(m, nd[i]);
    test_tangents(m, si[i]);
    test_reference_and_objectivity(m, si[i]);
    test_homogeneous(m, si[i]);
    test_uniaxial_compressible(m, (dm_params){1.0, 1e4, 20.0, 0.1, 0.0});
  }
  test_film();
  test_gent_lock();
  test_registry();
  TEST_DONE();
}
