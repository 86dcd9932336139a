/* Height-map analysis on synthetic surfaces (issues 5, 16): sphere, saddle,
 * tilted offset cone, scanner-like point clouds with missing points; the
 * Gauss-Bonnet balance with its boundary term on a wavy anticone and a
 * saddle, height extrema of four bumps, unbiased levelling, regular x,y,z
 * grids, grid size checks. */
#include "demorph/scan.h"
#include "testing.h"

#include <stdlib.h>
#include <string.h>

static double gauss(void)
{
  const double u1 = t_rand() + 1e-300, u2 = t_rand();
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* Cone: apex A, unit axis a (into the opening), half-angle al. Height of the
 * surface above (x, y): Newton on f(z) = rho cos(al) - h sin(al). */
static const double CA[3] = {1.3, -0.7, 6.0};
static double Caxis[3], Cal;
static double cone_z(double x, double y)
{
  double z = CA[2] - hypot(x - CA[0], y - CA[1]) / tan(Cal);
  for (int it = 0; it < 50; it++) {
    double f[2];
    for (int s = 0; s < 2; s++) {
      const double zz = z + (s ? 1e-7 : 0);
      const double v[3] = {x - CA[0], y - CA[1], zz - CA[2]};
      const double h = v[0] * Caxis[0] + v[1] * Caxis[1] + v[2] * Caxis[2];
      const double r[3] = {v[0] - h * Caxis[0], v[1] - h * Caxis[1], v[2] - h * Caxis[2]};
      f[s] = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) * cos(Cal) - h * sin(Cal);
    }
    const double dz = f[0] / ((f[1] - f[0]) / 1e-7);
    z -= dz;
    if (fabs(dz) < 1e-13) break;
  }
  return z;
}

static void check_cone(const dm_grid *g, double tol_deg, double tol_apex, const char *what)
{
  dm_conefit c;
  CHECK(dm_fit_cone_surface(g, 1.0, 0.5, 200000, &c) == DM_OK);
  const double d =
      sqrt(pow(c.apex[0] - CA[0], 2) + pow(c.apex[1] - CA[1], 2) + pow(c.apex[2] - CA[2], 2));
  printf("%s: half-angle %.4f deg, tilt %.4f deg, apex error %.4f mm, rms %.2e mm\n", what,
         c.half_angle * 180 / M_PI, c.tilt * 180 / M_PI, d, c.rms);
  CHECK_CLOSE(c.half_angle * 180 / M_PI, 68.5, tol_deg);
  CHECK_CLOSE(c.tilt * 180 / M_PI, 2.0, tol_deg);
  CHECK_CLOSE(d, 0.0, tol_apex);
}

/* Total curvature of the generalised cone z = r f(theta), f = a cos(2 theta),
 * over any disk around its apex: 2 pi minus the length of the unit
 * direction curve u = (cos t, sin t, f)/|.|, whose speed is
 * sqrt(1 + f^2 + f'^2) / (1 + f^2). Midpoint rule on a periodic integrand:
 * exponentially accurate. */
static double anticone_total(double a)
{
  const int n = 20000;
  double L = 0;
  for (int k = 0; k < n; k++) {
    const double t = 2 * M_PI * (k + 0.5) / n, f = a * cos(2 * t), fp = -2 * a * sin(2 * t);
    L += sqrt(1 + f * f + fp * fp) / (1 + f * f) * 2 * M_PI / n;
  }
  return 2 * M_PI - L;
}

/* Maps of g with the 2 mm window: slopes and smoothed height (caller frees). */
static void maps(const dm_grid *g, double w, double **zx, double **zy, double **zs, double **K)
{
  const size_t N = (size_t)g->nx * g->ny;
  *zx = malloc(sizeof(double) * N), *zy = malloc(sizeof(double) * N);
  *zs = malloc(sizeof(double) * N), *K = malloc(sizeof(double) * N);
  dm_curvature_out co = {*zx, *zy, *K, NULL, NULL, NULL, *zs};
  CHECK(dm_curvature(g, w, &co) == DM_OK);
}

static void test_nonconical(void)
{
  /* wavy anticone z = 0.25 r cos(2 theta), 31 mm disk, 0.25 mm grid */
  dm_grid g;
  const double h = 0.25;
  const int n = 125;
  CHECK(dm_grid_alloc(&g, n, n, -15.5, -15.5, h) == DM_OK);
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const double x = -15.5 + i * h, y = -15.5 + j * h, r = hypot(x, y);
      if (r <= 15.5) g.z[j * n + i] = 0.25 * r * cos(2 * atan2(y, x));
    }
  double *zx, *zy, *zs, *K;
  maps(&g, 2.0, &zx, &zy, &zs, &K);
  const double want = anticone_total(0.25);
  dm_gauss_bonnet_out gb, gb8;
  CHECK(dm_gauss_bonnet_disk(&g, zx, zy, 0, 0, 12.0, &gb) == DM_OK);
  CHECK(dm_gauss_bonnet_disk(&g, zx, zy, 0, 0, 8.0, &gb8) == DM_OK);
  printf("anticone: total curvature r < 12 mm %.5f (r < 8 mm %.5f), closed form %.5f (%.2f %%); "
         "int K dA %.5f + int k_g ds %.5f - 2 pi = %.2e\n",
         gb.total, gb8.total, want, 100 * (gb.total / want - 1), gb.area_term, gb.boundary_term,
         gb.check);
  CHECK(want < -0.27 && want > -0.28); /* ~ -1.5 pi a^2 */
  CHECK_REL(gb.total, want, 0.02);     /* issue 16: 2 %; measured 0.5 % */
  CHECK_REL(gb8.total, want, 0.02);    /* any disk around the apex */
  CHECK_CLOSE(gb.check, 0.0, 0.01);    /* the balance with the independent area term */
  CHECK_CLOSE(gb.coverage, 1.0, 1e-12);
  int nmax, nmin;
  dm_extremum ex[8];
  CHECK(dm_height_extrema(&g, zs, 2.0, 1e-3, 8, ex, &nmax, &nmin) == DM_OK);
  CHECK(nmax == 0 && nmin == 0); /* the apex is a saddle; the lobes are at the rim */
  CHECK(dm_circle_extrema(&g, zs, 0, 0, 12.0, 2.0, 1e-3, 8, ex, &nmax, &nmin) == DM_OK);
  CHECK(nmax == 2 && nmin == 2);
  for (int e = 0; e < 4; e++) {
    /* lobes at 0 and 180 deg, troughs at 90 and 270, in order of angle */
    const double ang = fmod(360 + atan2(ex[e].y, ex[e].x) * 180 / M_PI, 360);
    CHECK_CLOSE(fmod(ang + 45, 360), 90.0 * e + 45, 0.5);
    CHECK(ex[e].kind == (e % 2 ? -1 : 1));
    CHECK_CLOSE(ex[e].z, (e % 2 ? -1 : 1) * 0.25 * 12, 0.05);
  }
  /* the cone fit either fails, reporting its best residual, or leaves a
   * residual far beyond a cone's */
  dm_conefit cf;
  const dm_status cst = dm_fit_cone_surface(&g, 1.0, 0.5, 200000, &cf);
  printf("anticone: cone fit status %d, rms %.3f mm over %d nodes\n", (int)cst, cf.rms, cf.npts);
  CHECK(cf.npts > 0 && cf.rms > 0.5 && isfinite(cf.rms));
  CHECK(cst == DM_ERR_SOLVE || cst == DM_OK);
  free(zx), free(zy), free(zs), free(K);
  dm_grid_free(&g);

  /* saddle z = (x^2 - y^2) / (2 R): int K dA over rho < a in closed form,
   * -2 pi (1 - 1/sqrt(1 + a^2/R^2)) (K dA = -R^-2 (1 + rho^2/R^2)^-3/2 dx dy) */
  const double R = 20, a = 10;
  CHECK(dm_grid_alloc(&g, 97, 97, -12, -12, h) == DM_OK);
  for (int j = 0; j < 97; j++)
    for (int i = 0; i < 97; i++) {
      const double x = -12 + i * h, y = -12 + j * h;
      g.z[j * 97 + i] = (x * x - y * y) / (2 * R);
    }
  maps(&g, 2.0, &zx, &zy, &zs, &K);
  CHECK_REL(K[48 * 97 + 48], -1 / (R * R), 1e-6);
  CHECK(dm_gauss_bonnet_disk(&g, zx, zy, 0, 0, a, &gb) == DM_OK);
  const double ws = -2 * M_PI * (1 - 1 / sqrt(1 + a * a / (R * R)));
  printf("saddle: total %.6f, area term %.6f, closed form %.6f, check %.2e\n", gb.total,
         gb.area_term, ws, gb.check);
  CHECK_REL(gb.total, ws, 0.005);
  CHECK_REL(gb.area_term, ws, 0.005);
  CHECK_CLOSE(gb.check, 0.0, 2e-3);
  CHECK(dm_height_extrema(&g, zs, 2.0, 1e-3, 8, ex, &nmax, &nmin) == DM_OK);
  CHECK(nmax == 0 && nmin == 0);
  free(zx), free(zy), free(zs), free(K);
  dm_grid_free(&g);

  /* four Gaussian bumps (1 mm high, 1.5 mm wide) with 1 um noise */
  const double bx[4] = {5.3, -4.1, -6.2, 3.35}, by[4] = {3.1, 6.05, -5.4, -6.3};
  CHECK(dm_grid_alloc(&g, 97, 97, -12, -12, h) == DM_OK);
  for (int j = 0; j < 97; j++)
    for (int i = 0; i < 97; i++) {
      const double x = -12 + i * h, y = -12 + j * h;
      double z = 0.001 * gauss();
      for (int b = 0; b < 4; b++)
        z += exp(-(pow(x - bx[b], 2) + pow(y - by[b], 2)) / (2 * 1.5 * 1.5));
      g.z[j * 97 + i] = z;
    }
  maps(&g, 2.0, &zx, &zy, &zs, &K);
  CHECK(dm_height_extrema(&g, zs, 2.0, 0.01, 8, ex, &nmax, &nmin) == DM_OK);
  printf("bumps: %d maxima, %d minima\n", nmax, nmin);
  CHECK(nmax == 4);
  for (int b = 0; b < 4; b++) {
    double best = INFINITY;
    for (int e = 0; e < nmax + nmin && e < 8; e++)
      if (ex[e].kind > 0) best = fmin(best, hypot(ex[e].x - bx[b], ex[e].y - by[b]));
    printf("  bump %d at (%.2f, %.2f): nearest maximum %.3f mm away\n", b, bx[b], by[b], best);
    CHECK(best < h); /* issue 16: within one grid spacing */
  }
  free(zx), free(zy), free(zs), free(K);
  dm_grid_free(&g);
}

/* Levelling an 8 mm cone on a tilted base keeps its height: apex 8 mm above
 * the edge, the edge at 0 (the old plane-of-the-rim fit gave 7.7 and -0.5). */
static void test_level_cone(void)
{
  dm_grid g;
  const double h = 0.25;
  CHECK(dm_grid_alloc(&g, 125, 125, -15.5, -15.5, h) == DM_OK);
  for (int j = 0; j < 125; j++)
    for (int i = 0; i < 125; i++) {
      const double x = -15.5 + i * h, y = -15.5 + j * h, r = hypot(x, y);
      if (r <= 15.5) g.z[j * 125 + i] = 8 * (1 - r / 15.5) + 0.3 + 0.02 * x - 0.01 * y;
    }
  double c[3];
  CHECK(dm_grid_level_rim(&g, c) == DM_OK);
  CHECK_CLOSE(g.z[62 * 125 + 62], 8.0, 1e-9);
  CHECK_CLOSE(c[0], 0.3, 1e-9);
  CHECK_CLOSE(c[1], 0.02, 1e-12);
  double edge = 0;
  for (int i = 0; i < 125; i++)
    edge = fmax(edge, fabs(g.z[62 * 125 + i] - 8 * (1 - fabs(-15.5 + i * h) / 15.5)));
  CHECK_CLOSE(edge, 0.0, 1e-9);
  dm_grid_free(&g);
}

/* A regular x,y,z grid (in any order, a few nodes missing) is read as the
 * grid it is, not resampled; quantised scattered points are not a grid. */
static void test_lattice(void)
{
  const int n = 41;
  double *x = malloc(sizeof(double) * n * n * 3), *y = x + n * n, *z = y + n * n;
  size_t m = 0;
  for (int j = n - 1; j >= 0; j--)
    for (int i = 0; i < n; i++) {
      if ((i * 7 + j * 3) % 53 == 0 && i > 2 && j > 2 && i < n - 3 && j < n - 3) continue;
      x[m] = -5 + 0.25 * i, y[m] = 2 + 0.25 * j, z[m++] = sin(0.3 * i) + cos(0.2 * j);
    }
  dm_grid g;
  int resampled = -1;
  CHECK(dm_grid_from_points(m, x, y, z, 0, &g, &resampled) == DM_OK);
  CHECK(resampled == 0);
  CHECK(g.nx == n && g.ny == n);
  CHECK_CLOSE(g.h, 0.25, 1e-12);
  CHECK_CLOSE(g.z[10 * n + 7], sin(0.3 * 7) + cos(0.2 * 10), 1e-12);
  int holes = 0;
  for (int k = 0; k < n * n; k++) holes += isnan(g.z[k]);
  CHECK(holes == 0); /* the missing nodes are isolated holes: filled */
  dm_grid_free(&g);
  /* the same points with another spacing asked for: resampled */
  CHECK(dm_grid_from_points(m, x, y, z, 0.3, &g, &resampled) == DM_OK);
  CHECK(resampled == 1);
  dm_grid_free(&g);
  /* scattered points on a fine quantum (1 um): not a grid */
  for (size_t k = 0; k < m; k++)
    x[k] = 1e-3 * floor(1e4 * t_rand()), y[k] = 1e-3 * floor(1e4 * t_rand());
  CHECK(dm_grid_from_points(m, x, y, z, 0, &g, &resampled) == DM_OK);
  CHECK(resampled == 1);
  dm_grid_free(&g);
  free(x);
  /* sizes: refused before allocating, with the spacing to use */
  CHECK(dm_grid_check_size(1e5, 1e5, 3e-3) == DM_ERR_INPUT);
  CHECK(strstr(dm_error_message(), "use a spacing of at least") != NULL);
  CHECK(dm_grid_check_size(INFINITY, 5, 1e-3) == DM_ERR_INPUT);
  CHECK(dm_grid_check_size(100, 100, 1e-300) == DM_ERR_INPUT);
  CHECK(dm_grid_check_size(2, 100, 0.1) == DM_ERR_INPUT);
  CHECK(dm_grid_check_size(1000, 1000, 0.03) == DM_OK);
}

/* dm_circle_waves_compute and dm_sheet_waves on known waves: a two-fold
 * saddle z = 0.3 r cos 2 theta plus 0.05 r sin(4 theta) on a 15 mm disk
 * (points scattered as a mesh's top face would be), and the saddle's total
 * curvature against the closed form of a cone z = s A cos(2 theta):
 * 2 pi - (length of the unit direction curve) */
static void test_waves(void)
{
  const int nr = 61, nt = 240;
  const size_t n = (size_t)nr * nt + 1;
  double *x = malloc(sizeof(double) * 3 * n), *y = x + n, *z = y + n;
  size_t k = 0;
  x[k] = y[k] = z[k] = 0, k++;
  for (int i = 1; i <= nr; i++)
    for (int j = 0; j < nt; j++) {
      const double r = 15.0 * i / nr, t = 2 * M_PI * (j + 0.5 * (i % 2)) / nt;
      x[k] = r * cos(t), y[k] = r * sin(t);
      z[k++] = r * (0.3 * cos(2 * t) + 0.05 * sin(4 * t)) + 0.2;
    }
  const double radii[3] = {8.0, 12.0, 16.0};
  dm_circle_waves w[3];
  dm_sheet_shape sh;
  CHECK(dm_sheet_waves(k, x, y, z, 0.25, 2.0, 3, radii, 8, w, 10.0, &sh, NULL) == DM_OK);
  CHECK_CLOSE(sh.cx, 0, 0.02);
  CHECK_CLOSE(sh.cy, 0, 0.02);
  CHECK(w[0].valid && w[1].valid && !w[2].valid); /* 16 mm leaves the disk */
  for (int c = 0; c < 2; c++) {
    const double r = radii[c];
    CHECK(w[c].m_dominant == 2);
    CHECK_CLOSE(w[c].amp[2], 0.3 * r, 2e-3 * r);
    CHECK_CLOSE(w[c].c[2], 0.3 * r, 2e-3 * r);
    CHECK_CLOSE(w[c].s[4], 0.05 * r, 2e-3 * r);
    CHECK_CLOSE(w[c].amp[1], 0, 2e-3 * r);
    CHECK_CLOSE(w[c].amp[3], 0, 2e-3 * r);
    CHECK_CLOSE(w[c].mean, 0.2, 2e-3);
    CHECK_CLOSE(w[c].phase[2], 0, 0.5);        /* crest on +x */
    CHECK_CLOSE(w[c].phase[4], 90.0 / 4, 0.5); /* sin 4t: crest at 22.5 deg */
  }
  /* the saddle's total curvature: 2 pi - length of the curve of unit
   * directions (cos t, sin t, a(t)) / |.|, a(t) = 0.3 cos 2t + 0.05 sin 4t */
  double L = 0;
  const int M = 20000;
  for (int j = 0; j < M; j++) {
    double p[2][3];
    for (int e = 0; e < 2; e++) {
      const double t = 2 * M_PI * (j + e) / M, a = 0.3 * cos(2 * t) + 0.05 * sin(4 * t),
                   nn = sqrt(1 + a * a);
      p[e][0] = cos(t) / nn, p[e][1] = sin(t) / nn, p[e][2] = a / nn;
    }
    L += sqrt(pow(p[1][0] - p[0][0], 2) + pow(p[1][1] - p[0][1], 2) + pow(p[1][2] - p[0][2], 2));
  }
  printf("waves: amp2(8 mm) %.4f, total curvature r < 10 mm %.4f (closed form %.4f)\n", w[0].amp[2],
         sh.total, 2 * M_PI - L);
  CHECK_CLOSE(sh.total, 2 * M_PI - L, 0.02 * fabs(2 * M_PI - L));
  /* a flat sheet: no dominant wave */
  for (size_t i = 0; i < k; i++) z[i] = 0.1;
  CHECK(dm_sheet_waves(k, x, y, z, 0.25, 2.0, 1, radii, 8, w, 0, &sh, NULL) == DM_OK);
  CHECK(w[0].valid && w[0].m_dominant == 0 && w[0].half_range < 1e-9);
  CHECK(dm_circle_waves_compute(NULL, NULL, 0, 0, 1.0, 0, &w[0]) == DM_ERR_INPUT);
  free(x);
}

int main(void)
{
  test_waves();
  test_nonconical();
  test_level_cone();
  test_lattice();
  dm_grid g;
  const double h = 0.1;
  const int n = 161; /* [-8, 8] mm */
  /* sphere R = 20 mm, 5 um noise, 4 mm window: K = 1/R^2 within 2 % */
  CHECK(dm_grid_alloc(&g, n, n, -8, -8, h) == DM_OK);
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const double x = -8 + i * h, y = -8 + j * h;
      g.z[j * n + i] = sqrt(400 - x * x - y * y) + 0.005 * gauss();
    }
  double *K = malloc(sizeof(double) * n * n), *Hm = malloc(sizeof(double) * n * n);
  double *zx = malloc(sizeof(double) * n * n), *zy = malloc(sizeof(double) * n * n);
  dm_curvature_out co = {zx, zy, K, Hm, NULL, NULL, NULL};
  CHECK(dm_curvature(&g, 4.0, &co) == DM_OK);
  int nv = 0, within = 0;
  double worst = 0, mean = 0;
  for (int k = 0; k < n * n; k++) {
    if (isnan(K[k])) continue;
    nv++;
    const double e = fabs(K[k] * 400 - 1);
    within += e < 0.02;
    worst = fmax(worst, e);
    mean += K[k] * 400;
  }
  mean /= nv;
  printf("sphere: %d nodes, mean K R^2 = %.5f, %d within 2 %% of 1/R^2, worst %.3f %%\n", nv, mean,
         within, 100 * worst);
  CHECK(nv == (n - 40) * (n - 40)); /* nodes whose 4 mm window fits */
  /* the quadric window biases K by O(w^2/R^2): 0.9 % for w = 4 mm, R = 20 mm */
  CHECK_CLOSE(mean, 1.0089, 0.004);
  CHECK(within >= 0.98 * nv);
  CHECK_CLOSE(Hm[80 * n + 80], -1.0 / 20, 0.001); /* PHYSICS.md sign: a dome has H < 0 */
  dm_spherefit sf;
  CHECK(dm_fit_sphere_surface(&g, 0, &sf) == DM_OK);
  CHECK_CLOSE(sf.radius, 20.0, 0.01);
  CHECK_CLOSE(sf.rms, 0.005, 0.0005);

  /* saddle z = x y / c: K = -c^-2 (1 + r^2/c^2)^-2 within 3 % */
  const double c = 10;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) g.z[j * n + i] = (-8 + i * h) * (-8 + j * h) / c;
  CHECK(dm_curvature(&g, 4.0, &co) == DM_OK);
  worst = 0;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const double x = -8 + i * h, y = -8 + j * h, kk = K[j * n + i];
      if (isnan(kk)) continue;
      const double want = -1 / (c * c) / pow(1 + (x * x + y * y) / (c * c), 2);
      worst = fmax(worst, fabs(kk / want - 1));
    }
  printf("saddle: worst relative K error %.2e\n", worst);
  CHECK(worst < 0.03);
  dm_grid_free(&g);
  free(K), free(Hm), free(zx), free(zy);

  /* tilted cone: half-angle 68.5 deg, apex (1.3, -0.7), axis 2 deg from -z */
  Cal = 68.5 * M_PI / 180;
  const double tl = 2 * M_PI / 180, az = 30 * M_PI / 180;
  Caxis[0] = sin(tl) * cos(az), Caxis[1] = sin(tl) * sin(az), Caxis[2] = -cos(tl);
  const int m = 301; /* [-15, 15] mm, sheet radius 15 */
  CHECK(dm_grid_alloc(&g, m, m, -15, -15, h) == DM_OK);
  for (int j = 0; j < m; j++)
    for (int i = 0; i < m; i++) {
      const double x = -15 + i * h, y = -15 + j * h;
      if (hypot(x, y) <= 15) g.z[j * m + i] = cone_z(x, y);
    }
  check_cone(&g, 0.1, 0.05, "cone grid");
  K = malloc(sizeof(double) * m * m), zx = malloc(sizeof(double) * m * m),
  zy = malloc(sizeof(double) * m * m);
  dm_curvature_out cc = {zx, zy, K, NULL, NULL, NULL, NULL};
  CHECK(dm_curvature(&g, 1.0, &cc) == DM_OK);
  double frac;
  const double gb = dm_gauss_bonnet(&g, zx, zy, CA[0], CA[1], 5.0, &frac),
               gbx = 2 * M_PI * (1 - sin(Cal));
  printf("cone: Gauss-Bonnet %.5f, expected %.5f (%.2f %%), disk coverage %.3f\n", gb, gbx,
         100 * (gb / gbx - 1), frac);
  CHECK_CLOSE(gb, gbx, 0.01 * gbx); /* issue: 2 %; measured -0.4 % */
  CHECK_CLOSE(frac, 1.0, 1e-12);
  /* with the boundary term: the total curvature from the edge alone */
  dm_gauss_bonnet_out gbo;
  CHECK(dm_gauss_bonnet_disk(&g, zx, zy, CA[0], CA[1], 5.0, &gbo) == DM_OK);
  printf("cone: total curvature from the edge %.5f (%.3f %%), check %.2e\n", gbo.total,
         100 * (gbo.total / gbx - 1), gbo.check);
  CHECK_REL(gbo.total, gbx, 0.003);
  CHECK_CLOSE(gbo.check, 0.0, 0.02 * gbx);
  /* away from the apex K vanishes (developable) */
  const int far = (150 + 80) * m + 150 - 60; /* (-6, 8) mm */
  CHECK_CLOSE(K[far], 0.0, 1e-6);
  free(K), free(zx), free(zy);
  dm_grid_free(&g);

  /* scanner-like cloud: lines in y every 0.1 mm, x jittered, 5 % of points
   * lost (NaN), 2 um noise; resampled to a grid then fitted */
  size_t np = 0, cap = 400000;
  double *px = malloc(sizeof(double) * cap), *py = malloc(sizeof(double) * cap),
         *pz = malloc(sizeof(double) * cap);
  for (double y = -15; y <= 15; y += 0.1)
    for (double x = -15; x <= 15; x += 0.08 + 0.04 * t_rand()) {
      if (hypot(x, y) > 15 || np == cap) continue;
      px[np] = x, py[np] = y + 0.01 * (t_rand() - 0.5);
      pz[np] = t_rand() < 0.05 ? NAN : cone_z(px[np], py[np]) + 0.002 * gauss();
      np++;
    }
  CHECK(dm_grid_from_points(np, px, py, pz, 0.1, &g, NULL) == DM_OK);
  int holes = 0, inside = 0;
  for (int j = 0; j < g.ny; j++)
    for (int i = 0; i < g.nx; i++)
      if (hypot(g.x0 + i * g.h, g.y0 + j * g.h) < 14.8) inside++, holes += isnan(g.z[j * g.nx + i]);
  printf("scanner: %zu points -> %d x %d grid, %d holes inside the sheet\n", np, g.nx, g.ny, holes);
  CHECK(holes == 0);
  check_cone(&g, 0.1, 0.05, "cone scan");
  /* levelling removes the plane of the rim: a plane added afterwards is found
   * exactly on top of the (tilted) rim's own */
  double pl0[3], pl[3];
  CHECK(dm_grid_level_rim(&g, pl0) == DM_OK);
  for (size_t k = 0; k < (size_t)g.nx * g.ny; k++)
    g.z[k] +=
        0.3 + 0.02 * (g.x0 + (double)(k % g.nx) * g.h) - 0.01 * (g.y0 + (double)(k / g.nx) * g.h);
  CHECK(dm_grid_level_rim(&g, pl) == DM_OK);
  CHECK_CLOSE(pl[0], 0.3, 1e-9);
  CHECK_CLOSE(pl[1], 0.02, 1e-12);
  CHECK_CLOSE(pl[2], -0.01, 1e-12);
  dm_grid_free(&g);
  free(px), free(py), free(pz);

  /* errors: too few points, window below the grid */
  double x3[3] = {0, 1, 2};
  CHECK(dm_grid_from_points(3, x3, x3, x3, 0, &g, NULL) == DM_ERR_INPUT);
  CHECK(dm_grid_alloc(&g, 50, 50, 0, 0, 0.1) == DM_OK);
  for (int k = 0; k < 2500; k++) g.z[k] = 0;
  dm_curvature_out none = {0};
  CHECK(dm_curvature(&g, 0.05, &none) == DM_ERR_INPUT);
  CHECK(strstr(dm_error_message(), "window") != NULL);
  dm_grid_free(&g);
  TEST_DONE();
}
