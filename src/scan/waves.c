/* Fourier waves of a height map on circles, and the shape of a buckled
 * sheet (waves and total curvature) from its top-face points: what tells
 * one buckled branch of a disk from another (docs/bifurcation.md). */
#include "demorph/scan.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

dm_status dm_circle_waves_compute(const dm_grid *g, const double *f, double cx, double cy,
                                  double rad, int mmax, dm_circle_waves *w)
{
  memset(w, 0, sizeof *w);
  if (!(rad > 0) || mmax < 1 || mmax > DM_WAVES_MMAX)
    return dm_error_set(DM_ERR_INPUT, "circle waves: radius %g mm must be > 0, m 1..%d (got %d)",
                        rad, DM_WAVES_MMAX, mmax);
  /* half a spacing between samples, and at least 8 per period of the
   * highest wave */
  const int M = (int)fmax(8.0 * mmax, fmax(64.0, ceil(4 * M_PI * rad / g->h)));
  double *v = calloc((size_t)M, sizeof(double));
  if (!v) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int k = 0; k < M; k++) {
    const double t = 2 * M_PI * k / M;
    v[k] = dm_grid_interp(g, f, cx + rad * cos(t), cy + rad * sin(t));
    if (isnan(v[k])) {
      free(v);
      return DM_OK; /* the circle leaves the map: not valid */
    }
  }
  w->valid = 1, w->cx = cx, w->cy = cy, w->radius = rad, w->mmax = mmax;
  double vmin = v[0], vmax = v[0], len = 0, mean = 0;
  const double ds = 2 * M_PI * rad / M;
  for (int k = 0; k < M; k++) {
    vmin = fmin(vmin, v[k]), vmax = fmax(vmax, v[k]), mean += v[k];
    len += hypot(ds, v[(k + 1) % M] - v[k]);
  }
  w->mean = mean / M;
  w->half_range = 0.5 * (vmax - vmin);
  w->hoop_excess = len / (2 * M_PI * rad) - 1;
  double amax = 0;
  for (int m = 1; m <= mmax; m++) {
    double c = 0, s = 0;
    for (int k = 0; k < M; k++) {
      const double t = 2 * M_PI * k / M;
      c += v[k] * cos(m * t), s += v[k] * sin(m * t);
    }
    w->c[m] = 2 * c / M, w->s[m] = 2 * s / M;
    w->amp[m] = hypot(w->c[m], w->s[m]);
    /* c cos(m t) + s sin(m t) = amp cos(m (t - t0)), t0 = atan2(s, c) / m */
    double t0 = atan2(w->s[m], w->c[m]) / m * 180 / M_PI;
    const double per = 360.0 / m;
    t0 = fmod(fmod(t0, per) + per, per);
    if (t0 > per - 1e-4) t0 = 0; /* a crest on +x, not one period on */
    w->phase[m] = t0;
    if (m >= 2 && w->amp[m] > amax && w->amp[m] > 1e-3) amax = w->amp[m], w->m_dominant = m;
  }
  free(v);
  return DM_OK;
}

dm_status dm_sheet_waves(size_t n, const double *x, const double *y, const double *z, double h,
                         double window, int nr, const double *radii, int mmax,
                         dm_circle_waves *waves, double total_radius, dm_sheet_shape *shape,
                         dm_grid *gout)
{
  dm_grid g = {0};
  memset(shape, 0, sizeof *shape);
  shape->total = NAN, shape->total_radius = total_radius;
  dm_status st = dm_grid_from_points(n, x, y, z, h, &g, NULL);
  if (st) return st;
  /* nodes beyond the outline of the points stay empty (the grid's box
   * corners of a disk) */
  double rmax = 0, cx0 = 0, cy0 = 0;
  for (size_t i = 0; i < n; i++) cx0 += x[i], cy0 += y[i];
  cx0 /= (double)(n ? n : 1), cy0 /= (double)(n ? n : 1);
  for (size_t i = 0; i < n; i++) rmax = fmax(rmax, hypot(x[i] - cx0, y[i] - cy0));
  const size_t N = (size_t)g.nx * g.ny;
  double sx = 0, sy = 0, zmin = INFINITY, zmax = -INFINITY;
  size_t nv = 0;
  for (int j = 0; j < g.ny; j++)
    for (int i = 0; i < g.nx; i++) {
      double *zz = &g.z[(size_t)j * g.nx + i];
      const double xx = g.x0 + i * g.h, yy = g.y0 + j * g.h;
      if (hypot(xx - cx0, yy - cy0) > rmax) *zz = NAN;
      if (isnan(*zz)) continue;
      sx += xx, sy += yy, nv++;
      zmin = fmin(zmin, *zz), zmax = fmax(zmax, *zz);
    }
  if (!nv) {
    dm_grid_free(&g);
    return dm_error_set(DM_ERR_INPUT, "sheet waves: no points on the grid");
  }
  shape->cx = sx / (double)nv, shape->cy = sy / (double)nv, shape->range = zmax - zmin;
  for (int k = 0; !st && k < nr; k++)
    st = dm_circle_waves_compute(&g, g.z, shape->cx, shape->cy, radii[k], mmax, &waves[k]);
  if (!st && total_radius > 0) {
    double *zx = malloc(sizeof(double) * N), *zy = malloc(sizeof(double) * N);
    dm_curvature_out co = {0};
    co.zx = zx, co.zy = zy;
    if (!zx || !zy)
      st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    else
      st = dm_curvature(&g, window, &co);
    dm_gauss_bonnet_out gb;
    if (!st && !dm_gauss_bonnet_disk(&g, zx, zy, shape->cx, shape->cy, total_radius, &gb))
      shape->total = gb.total;
    dm_error_clear();
    free(zx), free(zy);
  }
  if (gout && !st)
    *gout = g;
  else
    dm_grid_free(&g);
  return st;
}
