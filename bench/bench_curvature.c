/* Height-map analysis of an N x N grid (default 1000 x 1000, 0.03 mm, a
 * 30 mm cone sheet) with a 2 mm window: curvature, cone, sphere and plane
 * fits, Gauss-Bonnet (area and boundary terms), height extrema, and the
 * read of the same nodes as x,y,z points on their lattice. Best of 3 wall
 * times per stage. */
#include "demorph/scan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv)
{
  const int n = argc > 1 ? atoi(argv[1]) : 1000;
  const double h = 30.0 / (n - 1), w = argc > 2 ? atof(argv[2]) : 2.0;
  dm_grid g;
  if (dm_grid_alloc(&g, n, n, -15, -15, h)) return 1;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const double x = -15 + i * h, y = -15 + j * h;
      g.z[(size_t)j * n + i] = 9.0 - 0.58 * hypot(x - 0.3, y + 0.2);
    }
  const size_t N = (size_t)n * n;
  double *b = malloc(sizeof(double) * 6 * N);
  double *zs = malloc(sizeof(double) * N);
  dm_curvature_out co = {b, b + N, b + 2 * N, b + 3 * N, b + 4 * N, b + 5 * N, zs};
  double tc = 1e30, tf = 1e30, ts = 1e30, tg = 1e30, tb = 1e30, te = 1e30, tl = 1e30;
  dm_gauss_bonnet_out gbo = {0};
  dm_extremum ex[8];
  int nmax = 0, nmin = 0, resampled = -1;
  double *px = malloc(sizeof(double) * 3 * N), *py = px + N, *pz = py + N;
  for (size_t k = 0; k < N; k++)
    px[k] = -15 + (double)(k % n) * h, py[k] = -15 + (double)(k / n) * h, pz[k] = g.z[k];
  dm_conefit c;
  dm_spherefit s;
  double gb = 0;
  for (int rep = 0; rep < 3; rep++) {
    double t = now();
    dm_curvature(&g, w, &co);
    tc = fmin(tc, now() - t);
    t = now();
    dm_fit_cone_surface(&g, 1.0, 0.5, 200000, &c);
    tf = fmin(tf, now() - t);
    t = now();
    dm_fit_sphere_surface(&g, 200000, &s);
    double pc[3], pr;
    dm_fit_plane_surface(&g, pc, &pr);
    ts = fmin(ts, now() - t);
    t = now();
    gb = dm_gauss_bonnet(&g, co.zx, co.zy, c.apex[0], c.apex[1], 6.0, NULL);
    tg = fmin(tg, now() - t);
    t = now();
    dm_gauss_bonnet_disk(&g, co.zx, co.zy, c.apex[0], c.apex[1], 6.0, &gbo);
    tb = fmin(tb, now() - t);
    t = now();
    dm_height_extrema(&g, zs, w, 1e-6, 8, ex, &nmax, &nmin);
    te = fmin(te, now() - t);
    t = now();
    dm_grid lat;
    if (dm_grid_from_points(N, px, py, pz, 0, &lat, &resampled) == DM_OK) dm_grid_free(&lat);
    tl = fmin(tl, now() - t);
  }
  printf("%d x %d grid, %.3f mm spacing, %.1f mm window (%d nodes):\n", n, n, h, w,
         (int)floor(0.5 * w / h + 0.5) * 2 + 1);
  printf("  curvature maps  %7.1f ms\n  cone fit        %7.1f ms (%d its, half-angle %.4f deg)\n"
         "  sphere + plane  %7.1f ms\n  Gauss-Bonnet    %7.1f ms (%.5f vs %.5f)\n  total           "
         "%7.1f ms\n",
         1e3 * tc, 1e3 * tf, c.iterations, c.half_angle * 180 / M_PI, 1e3 * ts, 1e3 * tg, gb,
         2 * M_PI * (1 - sin(c.half_angle)), 1e3 * (tc + tf + ts + tg));
  printf("  Gauss-Bonnet with its boundary term %7.1f ms (total %.5f, check %.2e)\n"
         "  height extrema  %7.1f ms (%d maxima, %d minima)\n"
         "  x,y,z points read as their grid %7.1f ms (resampled: %d)\n",
         1e3 * tb, gbo.total, gbo.check, 1e3 * te, nmax, nmin, 1e3 * tl, resampled);
  free(b), free(zs), free(px);
  dm_grid_free(&g);
  return 0;
}
