/* Local quadric least squares on a square (2m+1)^2 window. On a full window
 * the basis {1, x, y, x^2 - c, x y, y^2 - c} (c = mean of x^2) is orthogonal,
 * so every coefficient is a separable filter: 3 passes along x, 5 along y,
 * O(N m) instead of O(N m^2) (a 2D Savitzky-Golay filter). */
#include "demorph/scan.h"

#include <math.h>
#include <stddef.h>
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
                        "window %g mm is smaller than 3 grid spacings (%g mm); the "
                        "quadric needs a window of at least 3 x 3 nodes",
                        window, 3 * g->h);
  if (2 * m + 1 > g->nx || 2 * m + 1 > g->ny)
    return dm_error_set(DM_ERR_INPUT, "window %g mm is larger than the map (%g x %g mm)", window,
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
  double *sum = cnt; /* the count is in ok[]: reuse for the window's sum of z */
  pass(g, z0, w0, m, 0, X0);
  pass(g, z0, w1, m, 0, X1);
  pass(g, z0, w2, m, 0, X2);
  pass(g, X1, w0, m, 1, zx);
  pass(g, X0, w1, m, 1, zy);
  pass(g, X2, w0, m, 1, zxx);
  pass(g, X0, w2, m, 1, zyy);
  pass(g, X1, w1, m, 1, zxy);
  if (out->zs) pass(g, X0, w0, m, 1, sum);
  for (size_t k = 0; k < N; k++) {
    double p = NAN, q = NAN, r = NAN, s = NAN, t = NAN, K = NAN, H = NAN, k1 = NAN, k2 = NAN,
           zs = NAN;
    if (ok[k]) {
      p = zx[k] / (S11 * L), q = zy[k] / (S11 * L);
      r = 2 * zxx[k] / (S22 * L), t = 2 * zyy[k] / (S22 * L), s = zxy[k] / (S11 * S11);
      const double g2 = 1 + p * p + q * q;
      K = (r * t - s * s) / (g2 * g2);
      H = ((1 + p * p) * t - 2 * p * q * s + (1 + q * q) * r) / (2 * pow(g2, 1.5));
      const double d = sqrt(fmax(H * H - K, 0.0));
      k1 = H + d, k2 = H - d;
      /* at the centre x^2 - c = -c: z = mean - c (d + f), r = 2 d, t = 2 f */
      if (out->zs) zs = sum[k] / ((double)L * L) - c * 0.5 * (r + t);
    }
    if (out->zs) out->zs[k] = zs;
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

double dm_grid_interp(const dm_grid *g, const double *f, double x, double y)
{
  const double u = (x - g->x0) / g->h, v = (y - g->y0) / g->h;
  if (!(u >= 0 && v >= 0 && u <= g->nx - 1 && v <= g->ny - 1)) return NAN;
  int i = (int)floor(u), j = (int)floor(v);
  if (i > g->nx - 2) i = g->nx - 2;
  if (j > g->ny - 2) j = g->ny - 2;
  const double a = u - i, b = v - j;
  const double *r0 = f + (size_t)j * g->nx + i, *r1 = r0 + g->nx;
  return (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
}

static void unit_normal(double p, double q, double n[3])
{
  const double w = sqrt(1 + p * p + q * q);
  n[0] = -p / w, n[1] = -q / w, n[2] = 1 / w;
}

/* Unit tangent of the surface curve over the planar direction (ex, ey). */
static void surface_tangent(double p, double q, double ex, double ey, double t[3])
{
  const double tz = p * ex + q * ey, w = sqrt(ex * ex + ey * ey + tz * tz);
  t[0] = ex / w, t[1] = ey / w, t[2] = tz / w;
}

dm_status dm_gauss_bonnet_disk(const dm_grid *g, const double *zx, const double *zy, double cx,
                               double cy, double rad, dm_gauss_bonnet_out *out)
{
  memset(out, 0, sizeof *out);
  out->cx = cx, out->cy = cy, out->radius = rad;
  if (!(rad > 0) || !isfinite(rad))
    return dm_error_set(DM_ERR_INPUT, "Gauss-Bonnet disk radius %g mm: must be > 0", rad);
  out->area_term = dm_gauss_bonnet(g, zx, zy, cx, cy, rad, &out->coverage);
  /* int k_g ds as the turning of the unit tangent T within the tangent
   * planes along the edge: per chord the angle from T_k to T_k+1, both
   * projected onto the plane of the mean normal. Second order in the
   * chord, whatever the slopes. */
  const int M = (int)fmax(512.0, 8 * ceil(2 * M_PI * rad / g->h));
  double Tp[3] = {0}, Np[3] = {0}, turn = 0;
  for (int k = 0; k <= M; k++) {
    const double t = 2 * M_PI * (k % M) / M, x = cx + rad * cos(t), y = cy + rad * sin(t);
    const double p = dm_grid_interp(g, zx, x, y), q = dm_grid_interp(g, zy, x, y);
    if (isnan(p) || isnan(q)) {
      out->boundary_term = out->total = out->check = NAN;
      return DM_OK;
    }
    double T[3], N[3];
    surface_tangent(p, q, -sin(t), cos(t), T);
    unit_normal(p, q, N);
    if (k > 0) {
      double n[3] = {Np[0] + N[0], Np[1] + N[1], Np[2] + N[2]};
      const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int d = 0; d < 3; d++) n[d] /= nn;
      const double da = Tp[0] * n[0] + Tp[1] * n[1] + Tp[2] * n[2],
                   db = T[0] * n[0] + T[1] * n[1] + T[2] * n[2];
      const double a[3] = {Tp[0] - da * n[0], Tp[1] - da * n[1], Tp[2] - da * n[2]},
                   b[3] = {T[0] - db * n[0], T[1] - db * n[1], T[2] - db * n[2]};
      const double cr[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                            a[0] * b[1] - a[1] * b[0]};
      turn += atan2(cr[0] * n[0] + cr[1] * n[1] + cr[2] * n[2],
                    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
    }
    memcpy(Tp, T, sizeof T), memcpy(Np, N, sizeof N);
  }
  out->boundary_term = turn;
  out->total = 2 * M_PI - turn;
  out->check = out->area_term + turn - 2 * M_PI;
  return DM_OK;
}

static int cmp_extremum(const void *a, const void *b)
{
  const dm_extremum *p = a, *q = b;
  if (p->x != q->x) return (p->x > q->x) - (p->x < q->x);
  return (p->y > q->y) - (p->y < q->y);
}

/* Offset (in spacings) of a parabola's vertex through three samples. */
static double vertex(double l, double c, double r)
{
  const double d = l - 2 * c + r;
  const double o = d != 0 ? 0.5 * (l - r) / d : 0.0;
  return fmax(-0.5, fmin(0.5, o));
}

dm_status dm_height_extrema(const dm_grid *g, const double *zs, double radius, double prominence,
                            int cap, dm_extremum *out, int *nmax, int *nmin)
{
  *nmax = *nmin = 0;
  const double rr = radius / g->h;
  if (!(rr >= 1) || !isfinite(rr))
    return dm_error_set(DM_ERR_INPUT,
                        "extrema: neighbourhood radius %g mm is below one grid spacing (%g mm)",
                        radius, g->h);
  const int R = (int)ceil(rr), nx = g->nx, ny = g->ny;
  int stored = 0;
  for (int j = R; j < ny - R; j++)
    for (int i = R; i < nx - R; i++) {
      const size_t k = (size_t)j * nx + i;
      const double v = zs[k];
      if (isnan(v)) continue;
      /* cheap test first: an extremum of its 3 x 3 block */
      int up = 1, down = 1;
      for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++) {
          const double w = zs[k + (ptrdiff_t)dj * nx + di];
          if (di == 0 && dj == 0) continue;
          if (!(v > w)) up = 0;
          if (!(v < w)) down = 0;
        }
      if (!up && !down) continue;
      double ring = 0;
      int nring = 0, ok = 1;
      for (int dj = -R; ok && dj <= R; dj++)
        for (int di = -R; di <= R; di++) {
          const double d = hypot(di, dj);
          if (d > rr || (di == 0 && dj == 0)) continue;
          const double w = zs[k + (ptrdiff_t)dj * nx + di];
          if (isnan(w) || (up && !(v > w)) || (down && !(v < w))) {
            ok = 0;
            break;
          }
          if (d > rr - 1) ring += w, nring++;
        }
      if (!ok || !nring || fabs(v - ring / nring) <= prominence) continue;
      if (up)
        ++*nmax;
      else
        ++*nmin;
      if (stored < cap) {
        const double ox = vertex(zs[k - 1], v, zs[k + 1]),
                     oy = vertex(zs[k - (size_t)nx], v, zs[k + (size_t)nx]);
        out[stored++] =
            (dm_extremum){g->x0 + (i + ox) * g->h, g->y0 + (j + oy) * g->h, v, up ? 1 : -1};
      }
    }
  if (stored > 1) qsort(out, (size_t)stored, sizeof *out, cmp_extremum);
  return DM_OK;
}

dm_status dm_circle_extrema(const dm_grid *g, const double *f, double cx, double cy, double rad,
                            double arc, double prominence, int cap, dm_extremum *out, int *nmax,
                            int *nmin)
{
  *nmax = *nmin = 0;
  if (!(rad > 0) || !(arc > 0))
    return dm_error_set(DM_ERR_INPUT, "circle extrema: radius %g mm and arc %g mm must be > 0", rad,
                        arc);
  /* half a spacing between samples; the neighbourhood at most a quarter turn */
  const int M = (int)fmax(64.0, ceil(4 * M_PI * rad / g->h));
  const int W = (int)fmin(fmax(1.0, ceil(arc / (2 * M_PI * rad) * M)), M / 4.0);
  double *v = malloc(sizeof(double) * (size_t)M);
  if (!v) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int k = 0; k < M; k++) {
    const double t = 2 * M_PI * k / M;
    v[k] = dm_grid_interp(g, f, cx + rad * cos(t), cy + rad * sin(t));
    if (isnan(v[k])) {
      free(v);
      return DM_OK;
    }
  }
  int stored = 0;
  for (int k = 0; k < M; k++) {
    int up = 1, down = 1;
    /* strict against the earlier samples, >= against the later: a flat top
     * counts once */
    for (int d = -W; d <= W && (up || down); d++) {
      if (!d) continue;
      const double w = v[((k + d) % M + M) % M];
      if (d < 0 ? !(v[k] > w) : !(v[k] >= w)) up = 0;
      if (d < 0 ? !(v[k] < w) : !(v[k] <= w)) down = 0;
    }
    if (!up && !down) continue;
    const double ends = 0.5 * (v[((k - W) % M + M) % M] + v[(k + W) % M]);
    if (!(fabs(v[k] - ends) > prominence)) continue;
    if (up)
      ++*nmax;
    else
      ++*nmin;
    if (stored < cap) {
      const double t = 2 * M_PI * (k + vertex(v[(k - 1 + M) % M], v[k], v[(k + 1) % M])) / M;
      out[stored++] = (dm_extremum){cx + rad * cos(t), cy + rad * sin(t), v[k], up ? 1 : -1};
    }
  }
  free(v);
  return DM_OK;
}
