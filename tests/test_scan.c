/* Height-map analysis on synthetic surfaces (issue 5): sphere, saddle,
 * tilted offset cone, scanner-like point clouds with missing points. */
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

int main(void)
{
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
  CHECK(strstr(dm_error_message(), "-window_mm") != NULL);
  dm_grid_free(&g);
  TEST_DONE();
}
