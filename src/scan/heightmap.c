#include "demorph/scan.h"
#include "scan_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

dm_status dm_grid_check_size(double nx, double ny, double h)
{
  /* below a nanometre no instrument or solver resolves: a unit mistake */
  if (!(h >= 1e-6) || !isfinite(h))
    return dm_error_set(DM_ERR_INPUT,
                        "grid spacing %g mm: below 1 nm (are the coordinates in the unit their "
                        "column names?)",
                        h);
  if (!(nx >= 3 && ny >= 3))
    return dm_error_set(DM_ERR_INPUT,
                        "a grid of spacing %g mm over this data has %.3g x %.3g nodes: a height "
                        "map needs at least 3 each way",
                        h, nx, ny);
  const long pages = sysconf(_SC_PHYS_PAGES), psz = sysconf(_SC_PAGESIZE);
  const double have = pages > 0 && psz > 0 ? (double)pages * psz : 8e9,
               need = nx * ny * DM_GRID_BYTES_PER_NODE;
  if (!(nx * ny <= INT_MAX) || !(need <= 0.5 * have))
    return dm_error_set(DM_ERR_INPUT,
                        "a grid of spacing %g mm over this data has %.4g x %.4g nodes and needs "
                        "about %.3g GB, more than half of this machine's %.3g GB: use a spacing of "
                        "at least %.3g mm",
                        h, nx, ny, need / 1e9, have / 1e9,
                        h * sqrt(fmax(need / (0.5 * have), nx * ny / INT_MAX)) * 1.01);
  return DM_OK;
}

dm_status dm_grid_alloc(dm_grid *g, int nx, int ny, double x0, double y0, double h)
{
  memset(g, 0, sizeof *g);
  dm_status st = dm_grid_check_size(nx, ny, h);
  if (st) return st;
  g->z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  if (!g->z) return dm_error_set(DM_ERR_SYSTEM, "out of memory for a %d x %d grid", nx, ny);
  g->nx = nx, g->ny = ny, g->x0 = x0, g->y0 = y0, g->h = h;
  for (size_t k = 0; k < (size_t)nx * ny; k++) g->z[k] = NAN;
  return DM_OK;
}

void dm_grid_free(dm_grid *g)
{
  free(g->z);
  memset(g, 0, sizeof *g);
}

int dm_scan_solve_small(int n, double *A, double *b)
{
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[r * n + c]) > fabs(A[p * n + c])) p = r;
    if (!(fabs(A[p * n + c]) > 1e-10 * (1.0 + fabs(A[c * n + c])))) return 1;
    if (p != c) {
      for (int k = 0; k < n; k++) {
        const double t = A[c * n + k];
        A[c * n + k] = A[p * n + k], A[p * n + k] = t;
      }
      const double t = b[c];
      b[c] = b[p], b[p] = t;
    }
    for (int r = c + 1; r < n; r++) {
      const double f = A[r * n + c] / A[c * n + c];
      for (int k = c; k < n; k++) A[r * n + k] -= f * A[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    for (int k = c + 1; k < n; k++) b[c] -= A[c * n + k] * b[k];
    b[c] /= A[c * n + c];
  }
  return 0;
}

/* Value at the origin of a local least-squares quadric (n >= 10) or plane
 * (n >= 3) through points (u, v, z) given in units of the grid spacing. */
static int local_fit(int n, const double *u, const double *v, const double *z, double *val)
{
  for (int nb = n >= 10 ? 6 : 3; nb >= 3; nb -= 3) {
    if (n < nb) continue;
    double A[36] = {0}, b[6] = {0};
    for (int k = 0; k < n; k++) {
      const double f[6] = {1.0, u[k], v[k], u[k] * u[k], u[k] * v[k], v[k] * v[k]};
      for (int r = 0; r < nb; r++) {
        b[r] += f[r] * z[k];
        for (int c = 0; c < nb; c++) A[r * nb + c] += f[r] * f[c];
      }
    }
    if (!dm_scan_solve_small(nb, A, b)) {
      *val = b[0];
      return 0;
    }
  }
  if (n < 1) return 1;
  double m = 0;
  for (int k = 0; k < n; k++) m += z[k];
  *val = m / n;
  return 0;
}

#define NB_MAX 4096

static int cmp_d(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Spacing of the 1D lattice v0 + i h the n values lie on (0 if they do
 * not): the smallest gap between distinct sorted values, then every value
 * within 1e-3 h of a lattice point. */
static double lattice_1d(size_t n, double *v)
{
  qsort(v, n, sizeof *v, cmp_d);
  const double span = v[n - 1] - v[0];
  double h = INFINITY;
  for (size_t k = 1; k < n; k++)
    if (v[k] - v[k - 1] > 1e-6 * span) h = fmin(h, v[k] - v[k - 1]);
  if (!(h < INFINITY) || !(span > 0)) return 0;
  /* written coordinates carry round-off: the spacing from the whole span */
  const double steps = floor(span / h + 0.5);
  h = span / steps;
  for (size_t k = 0; k < n; k++) {
    const double s = (v[k] - v[0]) / h;
    if (fabs(s - floor(s + 0.5)) > 1e-3) return 0;
  }
  return h;
}

/* The points on a square lattice of spacing h (h <= 0: any), each node at
 * most once and at least half of the bounding box's nodes present? Then
 * fill g with them as they are. Returns 1 if done, 0 if not a lattice, -1
 * with a status in *st. */
static int from_lattice(size_t n, const double *x, const double *y, const double *z, double h,
                        dm_grid *g, dm_status *st)
{
  size_t nv = 0;
  double *v = malloc(sizeof(double) * (n + 1));
  if (!v) return *st = dm_error_set(DM_ERR_SYSTEM, "out of memory"), -1;
  for (size_t k = 0; k < n; k++)
    if (isfinite(x[k]) && isfinite(y[k])) v[nv++] = x[k];
  const double hx = nv >= 9 ? lattice_1d(nv, v) : 0, x0 = nv ? v[0] : 0;
  nv = 0;
  for (size_t k = 0; k < n; k++)
    if (isfinite(x[k]) && isfinite(y[k])) v[nv++] = y[k];
  const double hy = hx > 0 ? lattice_1d(nv, v) : 0, y0 = nv ? v[0] : 0;
  free(v);
  if (!(hx > 0) || !(fabs(hy - hx) <= 1e-3 * hx) || (h > 0 && !(fabs(h - hx) <= 1e-3 * hx)))
    return 0;
  double xmax = x0, ymax = y0;
  for (size_t k = 0; k < n; k++)
    if (isfinite(x[k]) && isfinite(y[k])) xmax = fmax(xmax, x[k]), ymax = fmax(ymax, y[k]);
  const double nxd = floor((xmax - x0) / hx + 0.5) + 1, nyd = floor((ymax - y0) / hx + 0.5) + 1;
  if (nv < 0.5 * nxd * nyd) return 0; /* quantised scattered points, not a grid */
  if ((*st = dm_grid_alloc(g, (int)nxd, (int)nyd, x0, y0, hx))) return -1;
  unsigned char *seen = calloc((size_t)g->nx * g->ny, 1);
  if (!seen) {
    dm_grid_free(g);
    return *st = dm_error_set(DM_ERR_SYSTEM, "out of memory"), -1;
  }
  for (size_t k = 0; k < n; k++) {
    if (!isfinite(x[k]) || !isfinite(y[k])) continue;
    const size_t c =
        (size_t)floor((y[k] - y0) / hx + 0.5) * g->nx + (size_t)floor((x[k] - x0) / hx + 0.5);
    if (seen[c]++) { /* a node twice: scattered after all */
      free(seen), dm_grid_free(g);
      return 0;
    }
    g->z[c] = isfinite(z[k]) ? z[k] : NAN;
  }
  free(seen);
  return 1;
}

dm_status dm_grid_from_points(size_t n, const double *x, const double *y, const double *z, double h,
                              dm_grid *g, int *resampled)
{
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  size_t nv = 0;
  memset(g, 0, sizeof *g);
  if (resampled) *resampled = 1;
  for (size_t k = 0; k < n; k++) {
    if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(z[k])) continue;
    xmin = fmin(xmin, x[k]), xmax = fmax(xmax, x[k]);
    ymin = fmin(ymin, y[k]), ymax = fmax(ymax, y[k]);
    nv++;
  }
  if (nv < 10 || !(xmax > xmin) || !(ymax > ymin))
    return dm_error_set(DM_ERR_INPUT,
                        "%zu valid points spanning no area: a height map needs at "
                        "least 10 points over a 2D region",
                        nv);
  dm_status st = DM_OK;
  const int lat = from_lattice(n, x, y, z, h, g, &st);
  if (lat < 0) return st;
  if (lat > 0) {
    if (resampled) *resampled = 0;
    if ((st = dm_grid_fill_holes(g))) dm_grid_free(g);
    return st;
  }
  if (!(h > 0)) h = sqrt((xmax - xmin) * (ymax - ymin) / (double)nv);
  if (!(h > 0) || !isfinite(h))
    return dm_error_set(DM_ERR_INPUT,
                        "the points span %g x %g mm: too small an area to derive a grid spacing "
                        "from (are the coordinates in the unit their column names?)",
                        xmax - xmin, ymax - ymin);
  const double nxd = floor((xmax - xmin) / h + 1e-9) + 1, nyd = floor((ymax - ymin) / h + 1e-9) + 1;
  if ((st = dm_grid_check_size(nxd, nyd, h))) return st;
  const int nx = (int)nxd, ny = (int)nyd;
  if ((st = dm_grid_alloc(g, nx, ny, xmin, ymin, h))) return st;
  /* bucket the points into cells of the grid's size (counting sort) */
  size_t *start = calloc((size_t)nx * ny + 1, sizeof(size_t)), *idx = malloc(sizeof(size_t) * nv);
  if (!start || !idx) {
    free(start), free(idx), dm_grid_free(g);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  size_t *cell = malloc(sizeof(size_t) * nv);
  if (!cell) {
    free(start), free(idx), dm_grid_free(g);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  size_t m = 0;
  for (size_t k = 0; k < n; k++) {
    if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(z[k])) continue;
    int ci = (int)floor((x[k] - xmin) / h + 0.5), cj = (int)floor((y[k] - ymin) / h + 0.5);
    ci = ci < 0 ? 0 : ci >= nx ? nx - 1 : ci;
    cj = cj < 0 ? 0 : cj >= ny ? ny - 1 : cj;
    cell[m] = (size_t)cj * nx + ci;
    start[cell[m] + 1]++;
    idx[m++] = k;
  }
  for (size_t c = 0; c < (size_t)nx * ny; c++) start[c + 1] += start[c];
  size_t *fillp = malloc(sizeof(size_t) * (size_t)nx * ny), *order = malloc(sizeof(size_t) * nv);
  if (!fillp || !order) {
    free(start), free(idx), free(cell), free(fillp), free(order), dm_grid_free(g);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  memcpy(fillp, start, sizeof(size_t) * (size_t)nx * ny);
  for (size_t q = 0; q < nv; q++) order[fillp[cell[q]]++] = idx[q];
  free(fillp), free(cell), free(idx);
  double *u = malloc(sizeof(double) * NB_MAX * 3);
  if (!u) {
    free(start), free(order), dm_grid_free(g);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  double *v = u + NB_MAX, *w = u + 2 * NB_MAX;
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      const double gx = xmin + i * h, gy = ymin + j * h;
      int cnt = 0;
      for (int cj = j - 2; cj <= j + 2; cj++)
        for (int ci = i - 2; ci <= i + 2; ci++) {
          if (ci < 0 || cj < 0 || ci >= nx || cj >= ny) continue;
          const size_t c = (size_t)cj * nx + ci;
          for (size_t q = start[c]; q < start[c + 1] && cnt < NB_MAX; q++) {
            const size_t k = order[q];
            const double du = (x[k] - gx) / h, dv = (y[k] - gy) / h;
            if (du * du + dv * dv > 4.0) continue;
            u[cnt] = du, v[cnt] = dv, w[cnt++] = z[k];
          }
        }
      double val;
      if (cnt >= 3 && !local_fit(cnt, u, v, w, &val)) g->z[(size_t)j * nx + i] = val;
    }
  free(u), free(start), free(order);
  return DM_OK;
}

dm_status dm_grid_fill_holes(dm_grid *g)
{
  double u[25], v[25], w[25];
  double *out = malloc(sizeof(double) * (size_t)g->nx * g->ny);
  if (!out) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  memcpy(out, g->z, sizeof(double) * (size_t)g->nx * g->ny);
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) {
      if (!isnan(g->z[(size_t)j * g->nx + i])) continue;
      int cnt = 0, sides = 0;
      for (int dj = -2; dj <= 2; dj++)
        for (int di = -2; di <= 2; di++) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= g->nx || b >= g->ny || di * di + dj * dj > 4) continue;
          const double zz = g->z[(size_t)b * g->nx + a];
          if (isnan(zz)) continue;
          u[cnt] = di, v[cnt] = dj, w[cnt++] = zz;
        }
      /* a hole, not the outside: valid neighbours on both sides in x and y */
      int l = 0, r = 0, d = 0, t = 0;
      for (int k = 0; k < cnt; k++) l |= u[k]<0, r |= u[k]> 0, d |= v[k]<0, t |= v[k]> 0;
      sides = l && r && d && t;
      double val;
      if (sides && cnt >= 6 && !local_fit(cnt, u, v, w, &val)) out[(size_t)j * g->nx + i] = val;
    }
  free(g->z);
  g->z = out;
  return DM_OK;
}

dm_status dm_grid_level_rim(dm_grid *g, double c[3])
{
  double cx = 0, cy = 0, rmax = 0;
  size_t n = 0;
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++)
      if (!isnan(g->z[(size_t)j * g->nx + i])) cx += g->x0 + i * g->h, cy += g->y0 + j * g->h, n++;
  if (n < 3) return dm_error_set(DM_ERR_INPUT, "too few valid points to level the height map");
  cx /= n, cy /= n;
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++)
      if (!isnan(g->z[(size_t)j * g->nx + i]))
        rmax = fmax(rmax, hypot(g->x0 + i * g->h - cx, g->y0 + j * g->h - cy));
  double A[16] = {0}, b[4] = {0};
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) {
      const double zz = g->z[(size_t)j * g->nx + i], x = g->x0 + i * g->h, y = g->y0 + j * g->h;
      const double rho = hypot(x - cx, y - cy);
      if (isnan(zz) || rho < 0.9 * rmax) continue;
      const double f[4] = {1.0, x - cx, y - cy, rho - rmax};
      for (int r = 0; r < 4; r++) {
        b[r] += f[r] * zz;
        for (int q = 0; q < 4; q++) A[4 * r + q] += f[r] * f[q];
      }
    }
  if (dm_scan_solve_small(4, A, b))
    return dm_error_set(DM_ERR_INPUT, "the rim is too small to level on");
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) {
      double *zz = &g->z[(size_t)j * g->nx + i];
      if (!isnan(*zz))
        *zz -= b[0] + b[1] * (g->x0 + i * g->h - cx) + b[2] * (g->y0 + j * g->h - cy);
    }
  if (c) c[0] = b[0] - b[1] * cx - b[2] * cy, c[1] = b[1], c[2] = b[2];
  return DM_OK;
}
