/* Local quadric least squares on a square (2m+1)^2 window. On a full window
 * the basis {1, x, y, x^2 - c, x y, y^2 - c} (c = mean of x^2) is orthogonal,
 * so every coefficient is a separable filter: 3 passes along x, 5 along y,
 * O(N m) instead of O(N m^2) (a 2D Savitzky-Golay filter). */
#include "demorph/scan.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* out[j][i] = sum_k w[k] in[j][i + k - m] along x (dir 0) or y (dir 1);
 * 0 where the window leaves the grid. Both loops run along rows. */
static void pass(const dm_grid *g, const double *in, const double *w, int m, int dir, double *out)
{
  const int nx = g->nx, ny = g->ny;
  for (int j = 0; j < ny; j++) {
    double *o = out + (size_t)j * nx;
    if (dir == 0) {
      const double *row = in + (size_t)j * nx;
      for (int i = 0; i < nx; i++) {
        double s = 0;
        if (i >= m && i < nx - m)
          for (int k = 0; k <= 2 * m; k++) s += w[k] * row[i + k - m];
        o[i] = s;
      }
    } else {
      memset(o, 0, sizeof(double) * (size_t)nx);
      if (j < m || j >= ny - m) continue;
      for (int k = 0; k <= 2 * m; k++) {
        const double *row = in + (size_t)(j + k - m) * nx, wk = w[k];
        for (int i = 0; i < nx; i++) o[i] += wk * row[i];
      }
    }
  }
}

dm_status dm_curvature(const dm_grid *g, double window, dm_curvature_out *out)
{
  const int m = (int)floor(0.5 * window / g->h + 0.5);
  if (m < 1)
    return dm_error_set(DM_ERR_INPUT,
                        "option -window_mm: %g mm is smaller than 3 grid spacings (%g mm); the "
                        "quadric needs a window of at least 3 x 3 nodes",
                        window, 3 * g->h);
  if (2 * m + 1 > g->nx || 2 * m + 1 > g->ny)
    return dm_error_set(DM_ERR_INPUT,
                        "option -window_mm: %g mm is larger than the map (%g x %g mm)", window,
                        (g->nx - 1) * g->h, (g->ny - 1) * g->h);
  const size_t N = (size_t)g->nx * g->ny;
  const int L = 2 * m + 1;
  double *w = malloc(sizeof(double) * 3 * (size_t)L);
  double *buf = malloc(sizeof(double) * N * 10);
  int *ok = malloc(sizeof(int) * N);
  if (!w || !buf || !ok) {
    free(w), free(buf), free(ok);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory for curvature of %zu nodes", N);
  }
  double *w0 = w, *w1 = w + L, *w2 = w + 2 * L;
  double S11 = 0, c = 0, S22 = 0;
  for (int k = 0; k < L; k++) c += pow((k - m) * g->h, 2) / L;
  for (int k = 0; k < L; k++) {
    const double u = (k - m) * g->h;
    w0[k] = 1.0, w1[k] = u, w2[k] = u * u - c;
    S11 += u * u, S22 += (u * u - c) * (u * u - c);
  }
  double *z0 = buf, *X0 = buf + N, *X1 = buf + 2 * N, *X2 = buf + 3 * N, *cnt = buf + 4 * N;
  double *zx = buf + 5 * N, *zy = buf + 6 * N, *zxx = buf + 7 * N, *zyy = buf + 8 * N,
         *zxy = buf + 9 * N;
  /* valid-node mask counted over the window: full windows only */
  for (size_t k = 0; k < N; k++) z0[k] = isnan(g->z[k]) ? 0.0 : g->z[k];
  for (size_t k = 0; k < N; k++) X2[k] = isnan(g->z[k]) ? 0.0 : 1.0;
  pass(g, X2, w0, m, 0, X1);
  pass(g, X1, w0, m, 1, cnt);
  for (size_t k = 0; k < N; k++) ok[k] = cnt[k] > (double)L * L - 0.5;
  pass(g, z0, w0, m, 0, X0);
  pass(g, z0, w1, m, 0, X1);
  pass(g, z0, w2, m, 0, X2);
  pass(g, X1, w0, m, 1, zx);
  pass(g, X0, w1, m, 1, zy);
  pass(g, X2, w0, m, 1, zxx);
  pass(g, X0, w2, m, 1, zyy);
  pass(g, X1, w1, m, 1, zxy);
  for (size_t k = 0; k < N; k++) {
    double p = NAN, q = NAN, r = NAN, s = NAN, t = NAN, K = NAN, H = NAN, k1 = NAN, k2 = NAN;
    if (ok[k]) {
      p = zx[k] / (S11 * L), q = zy[k] / (S11 * L);
      r = 2 * zxx[k] / (S22 * L), t = 2 * zyy[k] / (S22 * L), s = zxy[k] / (S11 * S11);
      const double g2 = 1 + p * p + q * q;
      K = (r * t - s * s) / (g2 * g2);
      H = ((1 + p * p) * t - 2 * p * q * s + (1 + q * q) * r) / (2 * pow(g2, 1.5));
      const double d = sqrt(fmax(H * H - K, 0.0));
      k1 = H + d, k2 = H - d;
    }
    if (out->zx) out->zx[k] = p;
    if (out->zy) out->zy[k] = q;
    if (out->K) out->K[k] = K;
    if (out->H) out->H[k] = H;
    if (out->k1) out->k1[k] = k1;
    if (out->k2) out->k2[k] = k2;
  }
  free(w), free(buf), free(ok);
  return DM_OK;
}

/* K dA = det d(p,q)/d(x,y) / (1 + p^2 + q^2)^(3/2) dx dy with p, q the
 * window's slopes and their central differences: the area of the Gauss image.
 * Summed this way the integral depends on the slopes near the disk's edge
 * only, so the (smoothed) concentration at the apex cannot bias it. */
double dm_gauss_bonnet(const dm_grid *g, const double *zx, const double *zy, double cx, double cy,
                       double rad, double *frac)
{
  double sum = 0;
  size_t in = 0, have = 0;
  const int nx = g->nx;
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < nx; i++) {
      const double x = g->x0 + i * g->h, y = g->y0 + j * g->h;
      if (hypot(x - cx, y - cy) > rad) continue;
      in++;
      if (i < 1 || j < 1 || i >= nx - 1 || j >= g->ny - 1) continue;
      const size_t k = (size_t)j * nx + i;
      const double px = (zx[k + 1] - zx[k - 1]) / (2 * g->h),
                   py = (zx[k + nx] - zx[k - nx]) / (2 * g->h);
      const double qx = (zy[k + 1] - zy[k - 1]) / (2 * g->h),
                   qy = (zy[k + nx] - zy[k - nx]) / (2 * g->h);
      const double w = 1 + zx[k] * zx[k] + zy[k] * zy[k], det = px * qy - py * qx;
      if (isnan(det) || isnan(w)) continue;
      have++;
      sum += det / (w * sqrt(w)) * g->h * g->h;
    }
  if (frac) *frac = in ? (double)have / in : 0.0;
  return sum;
}
