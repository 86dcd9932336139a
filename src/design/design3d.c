/* Closed-form metric design of a non-axisymmetric target (design3d.h). */
#include "demorph/design3d.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NODE_X(g, i) ((g)->x0 + (i) * (g)->h)
#define NODE_Y(g, j) ((g)->y0 + (j) * (g)->h)

/* ---------- targets ---------- */

static double shape_z(const dm_shape3d *s, double x, double y) /* m */
{
  const double dx = x - s->center[0], dy = y - s->center[1];
  if (!strcmp(s->shape, "elliptic_cone")) {
    const double b = s->width_y > 0 ? s->width_y : s->width;
    const double rho = hypot(dx / s->width, dy / b);
    return s->height * fmax(0, 1 - rho);
  }
  if (!strcmp(s->shape, "cap")) {
    const double W = s->width, H = s->height, Rs = (W * W + H * H) / (2 * H),
                 d2 = dx * dx + dy * dy;
    return d2 < W * W ? sqrt(Rs * Rs - d2) - (Rs - H) : 0;
  }
  if (!strcmp(s->shape, "saddle")) return s->saddle * (dx * dx - dy * dy);
  double z = 0; /* bumps */
  for (int k = 0; k < s->bump_heights.n; k++) {
    const double ex = x - s->bump_centers.v[2 * k], ey = y - s->bump_centers.v[2 * k + 1];
    z += s->bump_heights.v[k] * exp(-(ex * ex + ey * ey) / (2 * s->width * s->width));
  }
  return z;
}

dm_status dm_target3d_shape(const dm_shape3d *s, double R, double Re, double h, dm_grid *g)
{
  const double c = hypot(s->center[0], s->center[1]);
  if (!strcmp(s->shape, "elliptic_cone") || !strcmp(s->shape, "cap")) {
    if (!(s->height > 0) || !(s->width > 0))
      return dm_error_set(DM_ERR_INPUT,
                          "-target_shape %s: -target_height and -target_width must "
                          "be > 0 m",
                          s->shape);
    const double ext = fmax(s->width, s->width_y) + c;
    if (ext > Re * (1 + 1e-9))
      return dm_error_set(DM_ERR_INPUT,
                          "-target_shape %s: the base reaches %.4g mm from the centre, beyond the "
                          "electrode (%.4g mm): the sheet outside it is passive; the largest base "
                          "there is %.4g mm (-target_width)",
                          s->shape, 1e3 * ext, 1e3 * Re,
                          1e3 * (Re - c - fmax(0, s->width_y - s->width)));
    if (!strcmp(s->shape, "cap") && s->height > s->width)
      return dm_error_set(DM_ERR_INPUT,
                          "-target_shape cap: -target_height %g m is more than the "
                          "base radius %g m (not a graph over the disk)",
                          s->height, s->width);
  } else if (!strcmp(s->shape, "saddle")) {
    if (!(fabs(s->saddle) > 0))
      return dm_error_set(DM_ERR_INPUT,
                          "-target_shape saddle: -target_saddle (1/m) must be non-zero");
  } else if (!strcmp(s->shape, "bumps")) {
    if (!(s->width > 0) || s->bump_heights.n < 1 || s->bump_centers.n != 2 * s->bump_heights.n)
      return dm_error_set(DM_ERR_INPUT,
                          "-target_shape bumps: needs -target_width > 0 (m, the standard "
                          "deviation), -target_bump_heights h1,h2,... (m) and "
                          "-target_bump_centers x1,y1,x2,y2,... (m), two per height");
    for (int k = 0; k < s->bump_heights.n; k++)
      if (hypot(s->bump_centers.v[2 * k], s->bump_centers.v[2 * k + 1]) > Re)
        return dm_error_set(DM_ERR_INPUT,
                            "-target_bump_centers: bump %d at (%g, %g) mm is outside the "
                            "electrode (radius %g mm)",
                            k + 1, 1e3 * s->bump_centers.v[2 * k],
                            1e3 * s->bump_centers.v[2 * k + 1], 1e3 * Re);
  } else
    return dm_error_set(DM_ERR_INPUT,
                        "option -target_shape: '%s' is not a 3D target "
                        "(elliptic_cone|cap|saddle|bumps)",
                        s->shape);
  const int n = 2 * (int)ceil(1e3 * R / h) + 1;
  dm_status st = dm_grid_alloc(g, n, n, -(n / 2) * h, -(n / 2) * h, h);
  if (st) return st;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++)
      g->z[(size_t)j * n + i] = 1e3 * shape_z(s, 1e-3 * NODE_X(g, i), 1e-3 * NODE_Y(g, j));
  return DM_OK;
}

dm_status dm_target3d_check(const dm_grid *g, const dm_actuator *a, double ring_spacing)
{
  const double Re = 1e3 * a->electrode_radius;
  if (!(g->h <= 0.5e3 * ring_spacing * (1 + 1e-9)))
    return dm_error_set(DM_ERR_INPUT,
                        "the target's grid spacing %.4g mm is coarser than half the ring spacing "
                        "(%.4g mm): the contour lines would not be resolved (give a finer target "
                        "or a larger -design_ring_spacing)",
                        g->h, 0.5e3 * ring_spacing);
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) {
      const double x = NODE_X(g, i), y = NODE_Y(g, j), z = g->z[(size_t)j * g->nx + i];
      if (hypot(x, y) > Re) continue;
      if (isnan(z))
        return dm_error_set(DM_ERR_INPUT,
                            "the target has no height at (%.3f, %.3f) mm, inside the electrode "
                            "(radius %.4g mm): it must cover the electrode disk centred at 0",
                            x, y, Re);
      if (!isfinite(z))
        return dm_error_set(DM_ERR_INPUT, "the target's height at (%.3f, %.3f) mm is not finite", x,
                            y);
    }
  return DM_OK;
}

/* ---------- closed form ---------- */

void dm_design3d_free(dm_design3d *d)
{
  dm_grid_free(&d->g);
  free(d->zx), free(d->zy), free(d->lap), free(d->lam), free(d->fv2), free(d->q), free(d->zone);
  for (int k = 0; k <= DM_LIST_MAX; k++) dm_polylines_free(&d->zone_loops[k]);
  dm_pattern_free(&d->pattern);
  memset(d, 0, sizeof *d);
}

int dm_design3d_interface_min_layers(int n, int k)
{
  /* zone of ni layers: interfaces off..off+ni, off = (n - ni) / 2 */
  for (int ni = 1; ni <= n; ni++) {
    const int off = (n - ni) / 2;
    if (k >= off && k <= off + ni) return ni;
  }
  return n + 1;
}

static double zval(const dm_grid *g, int i, int j)
{
  i = i < 0 ? 0 : i >= g->nx ? g->nx - 1 : i;
  j = j < 0 ? 0 : j >= g->ny ? g->ny - 1 : j;
  return g->z[(size_t)j * g->nx + i];
}

/* Slopes and Laplacian by central differences (one-sided next to a hole). */
static void derivatives(dm_design3d *d)
{
  const dm_grid *g = &d->g;
  const double h = g->h;
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) {
      const size_t k = (size_t)j * g->nx + i;
      const double c = g->z[k], e = zval(g, i + 1, j), w = zval(g, i - 1, j), n = zval(g, i, j + 1),
                   s = zval(g, i, j - 1);
      const double dx = (isnan(e) ? c : e) - (isnan(w) ? c : w),
                   wx = (isnan(e) || i + 1 >= g->nx ? 0 : 1) + (isnan(w) || i == 0 ? 0 : 1);
      const double dy = (isnan(n) ? c : n) - (isnan(s) ? c : s),
                   wy = (isnan(n) || j + 1 >= g->ny ? 0 : 1) + (isnan(s) || j == 0 ? 0 : 1);
      /* no neighbour along a row (the disk's extreme nodes in a map that
       * ends at the electrode): that slope from the nearest node inwards */
      d->zx[k] = wx > 0 ? dx / (wx * h) : 0, d->zy[k] = wy > 0 ? dy / (wy * h) : 0;
      if (isnan(c)) d->zx[k] = d->zy[k] = NAN;
      d->lap[k] =
          (isnan(e) || isnan(w) || isnan(n) || isnan(s)) ? NAN : (e + w + n + s - 4 * c) / (h * h);
    }
}

/* Critical points of f inside the electrode: nodes where |grad f| is a
 * local minimum (5 x 5 nodes), below 5 % of its largest value, and f is
 * curved there (not a plateau); kind from the Hessian's determinant. */
static void critical_points(dm_design3d *d, double Re, double gmax)
{
  const dm_grid *g = &d->g;
  d->ncrit = 0;
  for (int j = 2; j + 2 < g->ny; j++)
    for (int i = 2; i + 2 < g->nx; i++) {
      const size_t k = (size_t)j * g->nx + i;
      const double x = NODE_X(g, i), y = NODE_Y(g, j);
      if (hypot(x, y) > Re || isnan(d->zx[k])) continue;
      const double s = hypot(d->zx[k], d->zy[k]);
      if (!(s < 0.05 * gmax)) continue;
      int ismin = 1;
      for (int b = -2; b <= 2 && ismin; b++)
        for (int a = -2; a <= 2 && ismin; a++) {
          const size_t q = (size_t)(j + b) * g->nx + i + a;
          if ((a || b) && !(hypot(d->zx[q], d->zy[q]) > s)) ismin = 0;
        }
      if (!ismin) continue;
      const double h = g->h, c = g->z[k];
      const double fxx = (zval(g, i + 1, j) - 2 * c + zval(g, i - 1, j)) / (h * h),
                   fyy = (zval(g, i, j + 1) - 2 * c + zval(g, i, j - 1)) / (h * h),
                   fxy = (zval(g, i + 1, j + 1) - zval(g, i + 1, j - 1) - zval(g, i - 1, j + 1) +
                          zval(g, i - 1, j - 1)) /
                         (4 * h * h);
      const double det = fxx * fyy - fxy * fxy, scale = gmax / Re;
      if (!(fabs(fxx) + fabs(fyy) + fabs(fxy) > 1e-3 * scale)) continue; /* a plateau */
      if (d->ncrit < DM_CRIT_MAX)
        d->crit[d->ncrit++] = (dm_critical){x, y, det < 0 ? 0 : (fxx + fyy < 0 ? +1 : -1)};
    }
}

/* Contour levels at mean in-plane distance `sp` (mm) from each other: the
 * gap between the levels z and z + dz averaged over the level line is
 * dz / mean |grad f| there (co-area), so the levels are equally spaced in
 * s(z) = int dz / <|grad f|>_z. */
static int contour_levels(const dm_design3d *d, double Re, double sp, double *lev, int cap)
{
  const dm_grid *g = &d->g;
  enum { NB = 4000 };
  double zmin = INFINITY, zmax = -INFINITY;
  for (size_t k = 0; k < (size_t)g->nx * g->ny; k++)
    if (d->zone[k] >= 0) zmin = fmin(zmin, g->z[k]), zmax = fmax(zmax, g->z[k]);
  if (!(zmax > zmin)) return 0;
  static double cnt[NB], gs[NB];
  memset(cnt, 0, sizeof cnt), memset(gs, 0, sizeof gs);
  const double dz = (zmax - zmin) / NB;
  for (size_t k = 0; k < (size_t)g->nx * g->ny; k++) {
    if (d->zone[k] < 0) continue;
    int b = (int)((g->z[k] - zmin) / dz);
    b = b < 0 ? 0 : b >= NB ? NB - 1 : b;
    cnt[b] += 1, gs[b] += hypot(d->zx[k], d->zy[k]);
  }
  int n = 0;
  double s = 0, next = 0.5 * sp;
  double gmean = 0; /* an empty bin (finer than the grid resolves) takes the last mean slope */
  for (int b = 0; b < NB && n < cap; b++) {
    if (!cnt[b] && !(gmean > 0)) continue;
    if (cnt[b]) gmean = gs[b] / cnt[b];
    const double ds = gmean > 0 ? fmin(dz / gmean, 2 * Re) : 2 * Re;
    if (ds > sp) {
      /* a plateau (or a step) within one bin: one level at its upper end,
       * the next a ring spacing beyond */
      const double z = zmin + dz * (b + 1);
      if (s + ds >= next && z < zmax - 1e-6 * (zmax - zmin) && n < cap) lev[n++] = z;
      s += ds, next = s + sp;
      continue;
    }
    while (s + ds >= next && n < cap) {
      const double z = zmin + dz * (b + (next - s) / ds);
      if (z > zmin + 1e-6 * (zmax - zmin) && z < zmax - 1e-6 * (zmax - zmin)) lev[n++] = z;
      next += sp;
    }
    s += ds;
  }
  (void)Re;
  return n;
}

/* Mean of a node field along a polyline (nearest nodes). */
static double along(const dm_grid *g, const double *f, const dm_polyline *p)
{
  double s = 0;
  int m = 0;
  for (int k = 0; k < p->n; k++) {
    const int i = (int)lround((p->xy[2 * k] - g->x0) / g->h),
              j = (int)lround((p->xy[2 * k + 1] - g->y0) / g->h);
    if (i < 0 || j < 0 || i >= g->nx || j >= g->ny) continue;
    const double v = f[(size_t)j * g->nx + i];
    if (!isnan(v)) s += v, m++;
  }
  return m ? s / m : 0;
}

/* Nodes within dist (mm) of an accepted stiffener: a level line where
 * |grad f| is far above its mean along the level comes closer to its
 * neighbour than the mean spacing; such parts are left out. */
static int occupied(const dm_grid *g, const char *occ, const double *xy)
{
  const int i = (int)lround((xy[0] - g->x0) / g->h), j = (int)lround((xy[1] - g->y0) / g->h);
  return i >= 0 && j >= 0 && i < g->nx && j < g->ny && occ[(size_t)j * g->nx + i];
}

static void occupy(const dm_grid *g, char *occ, const dm_polyline *p, double dist)
{
  const int r = (int)ceil(dist / g->h);
  for (int q = 0; q < p->n; q++) {
    const int i0 = (int)lround((p->xy[2 * q] - g->x0) / g->h),
              j0 = (int)lround((p->xy[2 * q + 1] - g->y0) / g->h);
    for (int j = j0 - r; j <= j0 + r; j++)
      for (int i = i0 - r; i <= i0 + r; i++)
        if (i >= 0 && j >= 0 && i < g->nx && j < g->ny &&
            hypot(g->x0 + i * g->h - p->xy[2 * q], g->y0 + j * g->h - p->xy[2 * q + 1]) < dist)
          occ[(size_t)j * g->nx + i] = 1;
  }
}

/* Stiffeners: the level lines, loops shorter than pi sp dropped (inside the
 * smallest ring around an extremum nothing needs holding), lines cut a
 * ring spacing short of a saddle point (where two branches cross), pieces
 * shorter than 2 sp dropped; each on the face that bends it the target's
 * way: the top face where the target is a dome along it (mean Laplacian < 0),
 * the bottom one where it is a dip. */
static dm_status stiffeners(dm_design3d *d, const dm_actuator *a, double sp_mm)
{
  const dm_grid *g = &d->g;
  const size_t N = (size_t)g->nx * g->ny;
  const double Re = 1e3 * a->electrode_radius, margin = 0.5e3 * a->rings_width + 0.5 * g->h;
  double *v = malloc(sizeof(double) * N);
  char *occ = calloc(N, 1);
  double lev[2048];
  if (!v || !occ) {
    free(v), free(occ);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  for (size_t k = 0; k < N; k++)
    v[k] = hypot(NODE_X(g, (int)(k % g->nx)), NODE_Y(g, (int)(k / g->nx))) <= Re - margin ? g->z[k]
                                                                                          : NAN;
  d->nlevels = contour_levels(d, Re, sp_mm, lev, 2048);
  dm_pattern_init(&d->pattern);
  dm_status st = DM_OK;
  /* the curvature scale of the target: a Laplacian below 1 % of it (a
   * saddle's, round-off) leaves the default, the top face */
  const double lapscale = 10 * d->height / (Re * Re);
  /* the rim's level: the target's mean height along the electrode edge */
  double zrim = 0, zspan = d->height > 0 ? d->height : 1;
  {
    int nr = 0;
    for (int j = 0; j < g->ny; j++)
      for (int i = 0; i < g->nx; i++) {
        const double r = hypot(NODE_X(g, i), NODE_Y(g, j)), z = g->z[(size_t)j * g->nx + i];
        if (fabs(r - Re) < g->h && isfinite(z)) zrim += z, nr++;
      }
    zrim = nr ? zrim / nr : 0;
  }
  for (int l = 0; l < d->nlevels && !st; l++) {
    dm_polylines pl = {0};
    if ((st = dm_grid_contours(g, v, lev[l], &pl))) break;
    for (int c = 0; c < pl.n && !st; c++) {
      dm_polyline *p = &pl.lines[c];
      if (p->closed && dm_polyline_length(p) < M_PI * sp_mm) {
        d->dropped_small++;
        continue;
      }
      /* split at points within sp of a saddle, and where the line comes
       * within half a spacing of one already laid */
      char *keep = malloc((size_t)p->n);
      if (!keep) {
        st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
        break;
      }
      int cut = 0, scut = 0;
      for (int q = 0; q < p->n; q++) {
        keep[q] = !occupied(g, occ, p->xy + 2 * q);
        cut |= !keep[q];
        for (int s = 0; s < d->ncrit; s++)
          if (d->crit[s].kind == 0 &&
              hypot(p->xy[2 * q] - d->crit[s].x, p->xy[2 * q + 1] - d->crit[s].y) < sp_mm)
            keep[q] = 0, cut = scut = 1;
      }
      d->cut_saddle += scut;
      /* a closed line cut somewhere: start the walk at a cut point */
      int start = 0;
      if (cut && p->closed)
        while (keep[start]) start++;
      const int closed = p->closed && !cut;
      double *buf = malloc(sizeof(double) * 2 * (size_t)(p->n + 1));
      if (!buf) {
        free(keep);
        st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
        break;
      }
      int m = 0;
      for (int t = 0; t <= p->n && !st; t++) {
        const int q = (start + t) % p->n;
        const int in = t < p->n && keep[q];
        if (in) buf[2 * m] = p->xy[2 * q], buf[2 * m + 1] = p->xy[2 * q + 1], m++;
        if ((!in || t == p->n) && m > 0) {
          dm_polyline piece = {m, buf, closed};
          const double Lraw = dm_polyline_length(&piece);
          if (piece.n >= 2 && (closed || Lraw >= 2 * sp_mm)) occupy(g, occ, &piece, 0.5 * sp_mm);
          /* only (nearly) collinear points go: a symmetric target keeps a
           * pattern symmetric to the -symmetry check's 1e-6 R */
          dm_polyline_simplify(&piece, 1e-6);
          const double L = dm_polyline_length(&piece);
          if (piece.n >= 2 && (closed || L >= 2 * sp_mm)) {
            /* the face: a line on a raised region (above the rim's level)
             * curls the sheet up, on a sunk one down (a saddle's arms too);
             * the Laplacian's sign decides only where the line lies at the
             * rim's level (the flank of a Gaussian bump is concave up, but
             * its lines on the bottom face turned the whole bump over in
             * the FE: 21 % RMS, 5 % with the height's sign) */
            const double lap = along(g, d->lap, &piece), zl = along(g, g->z, &piece) - zrim;
            const dm_face face = fabs(zl) > 0.01 * zspan ? (zl < 0 ? DM_FACE_BOTTOM : DM_FACE_TOP)
                                 : lap > 1e-3 * lapscale ? DM_FACE_BOTTOM
                                                         : DM_FACE_TOP;
            double *xy = malloc(sizeof(double) * 2 * (size_t)piece.n);
            if (!xy) {
              st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
              break;
            }
            for (int r = 0; r < 2 * piece.n; r++) xy[r] = 1e-3 * piece.xy[r];
            st = dm_pattern_add_polyline(&d->pattern, a, piece.n, xy, closed, face);
            free(xy);
          } else if (!closed)
            d->dropped_small++;
          m = 0;
          if (closed) break;
        }
      }
      free(buf), free(keep);
    }
    dm_polylines_free(&pl);
  }
  free(v), free(occ);
  return st;
}

dm_status dm_design3d_closed_form(const dm_actuator *a, const dm_grid *tg,
                                  const dm_design3d_opts *o, dm_design3d *d)
{
  memset(d, 0, sizeof *d);
  dm_status st = dm_grid_alloc(&d->g, tg->nx, tg->ny, tg->x0, tg->y0, tg->h);
  if (st) return st;
  const dm_grid *g = &d->g;
  const size_t N = (size_t)g->nx * g->ny;
  memcpy(d->g.z, tg->z, sizeof(double) * N);
  d->zx = malloc(sizeof(double) * N), d->zy = malloc(sizeof(double) * N);
  d->lap = malloc(sizeof(double) * N), d->lam = malloc(sizeof(double) * N);
  d->fv2 = malloc(sizeof(double) * N), d->q = malloc(sizeof(double) * N);
  d->zone = malloc(sizeof(int) * N);
  if (!d->zx || !d->zy || !d->lap || !d->lam || !d->fv2 || !d->q || !d->zone) {
    dm_design3d_free(d);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  d->vars = o->vars, d->voltage = o->voltage;
  derivatives(d);
  const double Re = 1e3 * a->electrode_radius, V = o->voltage;
  const int nmax = a->active_layers, m = a->layers;
  const double ffull = (double)nmax / m;
  int ok;
  d->lam_max_reach = dm_design_stretch_at(a, ffull, V, &ok);
  if (!ok) d->lam_max_reach = 1;
  /* the stretch the target needs, and where it needs the most */
  double lmax = 1, gmax = 0, zlo = INFINITY, zhi = -INFINITY;
  size_t kmax = 0;
  for (size_t k = 0; k < N; k++) {
    const double x = NODE_X(g, (int)(k % g->nx)), y = NODE_Y(g, (int)(k / g->nx));
    d->zone[k] = hypot(x, y) <= Re ? 0 : -1;
    d->lam[k] = d->fv2[k] = d->q[k] = NAN;
    if (d->zone[k] < 0) continue;
    const double s2 = d->zx[k] * d->zx[k] + d->zy[k] * d->zy[k];
    d->lam[k] = sqrt(1 + s2);
    zlo = fmin(zlo, g->z[k]), zhi = fmax(zhi, g->z[k]);
    if (d->lam[k] > lmax) lmax = d->lam[k], kmax = k;
    gmax = fmax(gmax, sqrt(s2));
  }
  d->lam_max_target = lmax, d->height = zhi - zlo;
  if (lmax > d->lam_max_reach * (1 + 1e-9)) {
    int nout = 0, nin = 0;
    for (size_t k = 0; k < N; k++)
      if (d->zone[k] >= 0) nin++, nout += d->lam[k] > d->lam_max_reach;
    const double smax = sqrt(fmax(d->lam_max_reach * d->lam_max_reach - 1, 0));
    st = dm_error_set(DM_ERR_INPUT,
                      "target out of reach at (%.3f, %.3f) mm: it needs a stretch of %.4f (slope "
                      "%.4f) there and beyond %.4f on %.1f %% of the electrode; the stack reaches "
                      "at most %.4f at %g V (%d active layers of %d): the largest reachable "
                      "height of this shape is %.4g mm (%.4g mm asked). Lower the target or "
                      "raise -design_voltage",
                      NODE_X(g, (int)(kmax % g->nx)), NODE_Y(g, (int)(kmax / g->nx)), lmax, gmax,
                      d->lam_max_reach, 100.0 * nout / nin, d->lam_max_reach, V, nmax, m,
                      gmax > 0 ? d->height * smax / gmax : 0, d->height);
    dm_design3d_free(d);
    return st;
  }
  /* the field each node needs: the shared pure-shear equilibrium */
  double fmaxv = 0;
  for (size_t k = 0; k < N && !st; k++) {
    if (d->zone[k] < 0) continue;
    st = dm_design_field_for_stretch(a, d->lam[k], &d->fv2[k]);
    if (!st) fmaxv = fmax(fmaxv, d->fv2[k]);
  }
  if (st) {
    dm_design3d_free(d);
    return st;
  }
  /* quantise: zones are level sets of q (so of lambda) */
  if (o->vars == DM_DESIGN_LAYERS) {
    d->nz = nmax;
    for (size_t k = 0; k < N; k++)
      if (d->zone[k] >= 0) d->q[k] = m * d->fv2[k] / (V * V);
  } else {
    d->nz = o->channels;
    for (size_t k = 0; k < N; k++)
      if (d->zone[k] >= 0) d->q[k] = fmaxv > 0 ? d->nz * d->fv2[k] / fmaxv : 0;
  }
  double sum[DM_LIST_MAX + 1] = {0};
  int cnt[DM_LIST_MAX + 1] = {0};
  for (int z = 0; z <= d->nz; z++) d->lam_lo[z] = INFINITY, d->lam_hi[z] = -INFINITY;
  for (size_t k = 0; k < N; k++) {
    if (d->zone[k] < 0) continue;
    long z = lround(d->q[k]);
    z = z < 0 ? 0 : z > d->nz ? d->nz : z;
    d->zone[k] = (int)z, sum[z] += d->fv2[k], cnt[z]++;
    d->lam_lo[z] = fmin(d->lam_lo[z], d->lam[k]), d->lam_hi[z] = fmax(d->lam_hi[z], d->lam[k]);
  }
  for (int z = 0; z <= d->nz; z++) {
    d->area[z] = cnt[z] * g->h * g->h;
    if (o->vars == DM_DESIGN_LAYERS) {
      d->layers[z] = z, d->volts[z] = z ? V : 0;
      d->lam_zone[z] = z ? dm_design_stretch_at(a, (double)z / m, V, &ok) : 1;
    } else {
      /* the zone's mean field: least squares in f V^2 */
      const double f = cnt[z] ? sum[z] / cnt[z] : 0;
      d->layers[z] = z ? nmax : 0, d->volts[z] = z ? sqrt(f / ffull) : 0;
      d->lam_zone[z] = z ? dm_design_stretch_at(a, ffull, d->volts[z], &ok) : 1;
    }
  }
  double se = 0, me = 0;
  int ne = 0;
  for (size_t k = 0; k < N; k++)
    if (d->zone[k] >= 0) {
      const double e = d->lam_zone[d->zone[k]] - d->lam[k];
      se += e * e, me = fmax(me, fabs(e)), ne++;
    }
  d->lam_rms_err = ne ? sqrt(se / ne) : 0, d->lam_max_err = me;
  /* zone boundaries: level lines of q, closed along the electrode's edge
   * (q continued outside it by a steep fall) */
  double *w = malloc(sizeof(double) * N);
  if (!w) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (size_t k = 0; !st && k < N; k++) {
    const double r = hypot(NODE_X(g, (int)(k % g->nx)), NODE_Y(g, (int)(k / g->nx)));
    const double fall = (d->nz + 2) * (Re - r) / g->h;
    w[k] = isnan(d->q[k]) ? fall : fmin(d->q[k], fall + d->nz + 1);
    if (k % g->nx == 0 || k % g->nx == (size_t)g->nx - 1 || k / g->nx == 0 ||
        k / g->nx == (size_t)g->ny - 1)
      w[k] = -1; /* every loop closes inside the grid */
  }
  for (int z = 1; z <= d->nz && !st; z++) {
    if (!cnt[z]) continue;
    st = dm_grid_contours(g, w, z - 0.5, &d->zone_loops[z]);
    if (!st && z < d->nz) st = dm_grid_contours(g, w, z + 0.5, &d->zone_loops[z]);
  }
  free(w);
  if (!st) {
    critical_points(d, Re, gmax);
    st = stiffeners(d, a, 1e3 * o->ring_spacing);
  }
  if (!st && d->pattern.n == 0)
    st = dm_error_set(DM_ERR_INPUT, "the target has no contour line longer than the ring "
                                    "spacing inside the electrode (a flat target?)");
  if (!st && (st = dm_pattern_check(&d->pattern, a)))
    dm_error_prefix(st,
                    "the contour-line stiffeners at -design_ring_spacing %g m: ", o->ring_spacing);
  if (st) dm_design3d_free(d);
  return st;
}

/* ---------- fabrication files ---------- */

static const char *const zone_colour[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                          "#9467bd", "#8c564b", "#e377c2", "#17becf"};

void dm_design3d_write_svg(FILE *f, const dm_design3d *d, const dm_actuator *a, int k)
{
  const double R = 1e3 * a->radius, Re = 1e3 * a->electrode_radius, W = 2 * R + 2;
  const int need =
      d->vars == DM_DESIGN_LAYERS ? dm_design3d_interface_min_layers(a->active_layers, k) : 1;
  fprintf(f,
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.4fmm\" height=\"%.4fmm\" "
          "viewBox=\"%.4f %.4f %.4f %.4f\">\n"
          "<title>demorph electrode mask, interface %d of the active stack (%s), true scale, mm; "
          "y up</title>\n",
          W, W, -R - 1, -R - 1, W, W, k, k % 2 ? "high voltage" : "ground");
  /* y up as in the design: the viewBox is y down, so mirror */
  fprintf(f, "<g id=\"electrodes\" transform=\"scale(1,-1)\" stroke=\"none\">\n");
  for (int z = 1; z <= d->nz; z++) {
    if (d->layers[z] < need || !d->zone_loops[z].n) continue;
    fprintf(f,
            "<path id=\"zone_%d\" data-channel=\"%d\" data-voltage-V=\"%.6g\" "
            "data-active-layers=\"%d\" fill=\"%s\" fill-rule=\"evenodd\" d=\"",
            z, k % 2 ? (d->vars == DM_DESIGN_VOLTAGES ? z : 1) : 0, k % 2 ? d->volts[z] : 0.0,
            d->layers[z], zone_colour[(z - 1) % 8]);
    const dm_polylines *L = &d->zone_loops[z];
    for (int l = 0; l < L->n; l++) {
      const dm_polyline *p = &L->lines[l];
      for (int q = 0; q < p->n; q++)
        fprintf(f, "%s%.4f %.4f", q ? " L" : "M", p->xy[2 * q], p->xy[2 * q + 1]);
      fprintf(f, " Z");
    }
    fprintf(f, "\"/>\n");
  }
  fprintf(f,
          "</g>\n<g id=\"reference\" fill=\"none\" stroke=\"#000000\" stroke-width=\"0.05\">\n"
          "<circle cx=\"0\" cy=\"0\" r=\"%.4f\"/>\n<circle cx=\"0\" cy=\"0\" r=\"%.4f\" "
          "stroke-dasharray=\"0.5 0.5\"/>\n</g>\n</svg>\n",
          R, Re);
}

void dm_design3d_annular(const dm_design3d *d, const dm_actuator *a, int nann, dm_actuator *out)
{
  const dm_grid *g = &d->g;
  const double Re = 1e3 * a->electrode_radius, ffull = (double)a->active_layers / a->layers;
  double s[DM_LIST_MAX] = {0};
  int c[DM_LIST_MAX] = {0};
  if (nann > DM_LIST_MAX) nann = DM_LIST_MAX;
  for (size_t k = 0; k < (size_t)g->nx * g->ny; k++) {
    if (d->zone[k] < 0) continue;
    const double r = hypot(NODE_X(g, (int)(k % g->nx)), NODE_Y(g, (int)(k / g->nx)));
    int b = (int)(r / Re * nann);
    b = b >= nann ? nann - 1 : b;
    s[b] += d->fv2[k], c[b]++;
  }
  out->zone_radii.n = nann;
  out->zone_layers.n = out->zone_scale.n = 0;
  for (int b = 0; b < nann; b++) {
    const double f = c[b] ? s[b] / c[b] : 0;
    out->zone_radii.v[b] = a->electrode_radius * (b + 1) / nann;
    if (d->vars == DM_DESIGN_LAYERS) {
      long n = lround(a->layers * f / (d->voltage * d->voltage));
      out->zone_layers.v[b] = (double)(n < 0 ? 0 : n > a->active_layers ? a->active_layers : n);
      out->zone_layers.n = nann;
    } else {
      out->zone_scale.v[b] = sqrt(f / ffull) / d->voltage;
      out->zone_scale.n = nann;
    }
  }
}

void dm_design3d_write_masks(FILE *f, const dm_design3d *d, int map[DM_LIST_MAX + 1], int *nmask)
{
  fprintf(f, "zone,loop,x_m,y_m\n");
  *nmask = 0;
  for (int z = 0; z <= d->nz; z++) map[z] = 0;
  for (int z = 1; z <= d->nz; z++) {
    const dm_polylines *L = &d->zone_loops[z];
    int any = 0;
    for (int l = 0; l < L->n; l++) any |= L->lines[l].n >= 3;
    if (!any || !(d->area[z] > 0)) continue;
    map[z] = ++*nmask;
    for (int l = 0, k = 0; l < L->n; l++) {
      const dm_polyline *p = &L->lines[l];
      if (p->n < 3) continue;
      k++;
      for (int q = 0; q < p->n; q++)
        fprintf(f, "%d,%d,%.9e,%.9e\n", map[z], k, 1e-3 * p->xy[2 * q], 1e-3 * p->xy[2 * q + 1]);
    }
  }
}

/* the closed form's voltage of zone z and its largest stretch */
static double zone_volts(const dm_design3d *d, int z)
{
  return d->vars == DM_DESIGN_LAYERS ? (d->layers[z] > 0 ? d->voltage : 0.0) : d->volts[z];
}

double dm_design3d_zone_vmax(const dm_actuator *a, const dm_design3d *d, int z,
                             const dm_breakdown_opts *o, double margin)
{
  return dm_design_zone_vmax(a, d->lam_hi[z], o, margin);
}

dm_status dm_design3d_breakdown_check(const dm_actuator *a, const dm_design3d *d,
                                      const dm_breakdown_opts *o, double margin)
{
  if (!(o->Eb > 0)) return DM_OK;
  for (int z = 1; z <= d->nz; z++) {
    if (!(d->area[z] > 0)) continue;
    const double l = isfinite(d->lam_hi[z]) && d->lam_hi[z] > 0 ? d->lam_hi[z] : 1.0;
    const double V = zone_volts(d, z), E = V * l / a->layer_thickness,
                 lim = margin * dm_breakdown_field(o, l);
    if (E > lim * (1 + 1e-12))
      return dm_error_set(DM_ERR_INPUT,
                          "option -elastomer_breakdown_field: zone %d (stretch %.4f..%.4f, "
                          "%.1f V) needs a true field of %.4g V/m across a layer thinned to "
                          "lambda_3 = %.4f for the target, above -design_breakdown_margin x Eb = "
                          "%g x %.4g V/m = %.4g V/m; lower the target's height, use more "
                          "channels or a thinner layer",
                          z, d->lam_lo[z], l, V, E, 1 / l, margin, dm_breakdown_field(o, l), lim);
  }
  return DM_OK;
}
