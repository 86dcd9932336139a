/* Target profiles of the inverse design: read from r_mm,z_mm files or built
 * from a named shape, held as a monotone-preserving C1 spline (Steffen) so
 * that the objective and its gradient are smooth in the FE radii. */
#include "demorph/csv.h"
#include "demorph/design.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MIN_POINTS = 4 };
/* a profile of the deformed sheet (as `simulate` writes it) may end a little
 * beyond the reference radius: the rim moves out with the hoop strain */
#define RIM_SLACK 0.05

static int cmp_pair(const void *a, const void *b)
{
  const double x = ((const double *)a)[0], y = ((const double *)b)[0];
  return (x > y) - (x < y);
}

/* rz: n (r, z) pairs, sorted and checked by the caller. */
static dm_status target_init(dm_target *t, int n, const double *rz, double R)
{
  memset(t, 0, sizeof *t);
  t->R = R;
  t->n = n;
  t->r = malloc(sizeof(double) * (size_t)n), t->z = malloc(sizeof(double) * (size_t)n);
  if (!t->r || !t->z) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int i = 0; i < n; i++) t->r[i] = rz[2 * i], t->z[i] = rz[2 * i + 1];
  gsl_spline *s = gsl_spline_alloc(gsl_interp_steffen, (size_t)n);
  gsl_spline_init(s, t->r, t->z, (size_t)n);
  t->spline = s, t->acc = gsl_interp_accel_alloc();
  /* heights above the outer edge: the value at R, or at the last point of a
   * profile that passes R (the deformed rim) */
  const double zR = dm_target_eval(t, fmax(R, t->r[n - 1]), NULL);
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < n; i++) {
    t->z[i] -= zR;
    lo = fmin(lo, t->z[i]), hi = fmax(hi, t->z[i]);
  }
  /* heights count in the direction the sheet bends: a profile that lies
   * mostly below its rim (as `simulate` writes a sheet bending down) flips */
  if (-lo > hi) {
    for (int i = 0; i < n; i++) t->z[i] = -t->z[i];
    const double l0 = lo;
    lo = -hi, hi = -l0;
  }
  gsl_spline_init(s, t->r, t->z, (size_t)n);
  t->height = hi - lo;
  if (!(t->height > 0))
    return dm_error_set(DM_ERR_INPUT, "target profile: flat (no height to design for)");
  return DM_OK;
}

double dm_target_eval(const dm_target *t, double r, double *dzdr)
{
  /* flat outside the data */
  if (r <= t->r[0] || r >= t->r[t->n - 1]) {
    if (dzdr) *dzdr = 0.0;
    return r <= t->r[0] ? t->z[0] : t->z[t->n - 1];
  }
  if (dzdr) *dzdr = gsl_spline_eval_deriv(t->spline, r, t->acc);
  return gsl_spline_eval(t->spline, r, t->acc);
}

void dm_target_free(dm_target *t)
{
  if (t->spline) gsl_spline_free(t->spline);
  if (t->acc) gsl_interp_accel_free(t->acc);
  free(t->r), free(t->z);
  memset(t, 0, sizeof *t);
}

double dm_target_turning_point(const dm_target *t)
{
  /* sign changes of the data's differences, ignoring flat stretches */
  int sign = 0;
  for (int i = 1; i < t->n; i++) {
    const double d = t->z[i] - t->z[i - 1];
    if (fabs(d) <= 1e-9 * t->height) continue;
    const int s = d > 0 ? 1 : -1;
    if (sign && s != sign) return t->r[i - 1];
    sign = s;
  }
  return -1.0;
}

dm_status dm_target_read_csv(const char *path, double R, dm_target *t)
{
  dm_csv c;
  int cr, cz;
  memset(t, 0, sizeof *t);
  dm_status st = dm_csv_read(path, 0, &c);
  if (st) return dm_error_prefix(st, "option -target_profile: ");
  if (!(st = dm_csv_use(&c, "r_mm", &cr)) && !(st = dm_csv_use(&c, "z_mm", &cz)) &&
      (cr < 0 || cz < 0))
    st = dm_error_set(DM_ERR_INPUT, "%s:1: the header needs columns r_mm and z_mm", path);
  if (!st && c.nrow < MIN_POINTS)
    st = dm_error_set(DM_ERR_INPUT, "%s: %zu points; a target profile needs at least %d", path,
                      c.nrow, MIN_POINTS);
  double *rz = NULL;
  if (!st) rz = malloc(sizeof(double) * 2 * c.nrow);
  for (size_t i = 0; !st && i < c.nrow; i++) {
    const double r = 1e-3 * dm_csv_at(&c, i, cr), z = 1e-3 * dm_csv_at(&c, i, cz);
    if (!isfinite(r) || !isfinite(z))
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: r_mm and z_mm must be numbers", path, c.lines[i]);
    else if (r < 0 || r > R * (1 + RIM_SLACK))
      st = dm_error_set(DM_ERR_INPUT,
                        "%s:%zu: r = %g mm is outside the disk 0..%g mm (deformed radii may "
                        "pass the rim by %g %%)",
                        path, c.lines[i], 1e3 * r, 1e3 * R, 100 * RIM_SLACK);
    rz[2 * i] = r, rz[2 * i + 1] = z;
  }
  if (!st) {
    qsort(rz, c.nrow, 2 * sizeof(double), cmp_pair);
    for (size_t i = 1; !st && i < c.nrow; i++)
      if (!(rz[2 * i] > rz[2 * i - 2]))
        st = dm_error_set(DM_ERR_INPUT, "%s: r = %g mm appears twice", path, 1e3 * rz[2 * i]);
  }
  if (!st) st = target_init(t, (int)c.nrow, rz, R);
  if (st == DM_ERR_INPUT && strncmp(dm_error_message(), path, strlen(path)))
    st = dm_error_prefix(st, "%s: ", path);
  free(rz);
  dm_csv_free(&c);
  if (st) dm_target_free(t);
  return st;
}

dm_status dm_target_shape(const char *shape, double H, double W, double R, dm_target *t)
{
  memset(t, 0, sizeof *t);
  if (!(H > 0) || !isfinite(H))
    return dm_error_set(DM_ERR_INPUT, "option -target_height: must be > 0 m (got %g)", H);
  if (!(W > 0) || !(W <= R))
    return dm_error_set(DM_ERR_INPUT, "option -target_width: must be in (0, %g] m (got %g)", R, W);
  enum { N = 801 };
  double *rz = malloc(sizeof(double) * 2 * N);
  if (!rz) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  const double rc = (W * W + H * H) / (2 * H); /* cap: the sphere through (W, 0) */
  int ok = 1;
  for (int i = 0; i < N; i++) {
    const double r = R * i / (N - 1);
    double z;
    if (!strcmp(shape, "cone"))
      z = r < W ? H * (1 - r / W) : 0;
    else if (!strcmp(shape, "cap"))
      z = r < W ? sqrt(rc * rc - r * r) - (rc - H) : 0;
    else if (!strcmp(shape, "paraboloid"))
      z = r < W ? H * (1 - (r / W) * (r / W)) : 0;
    else if (!strcmp(shape, "gaussian"))
      z = H * exp(-0.5 * (r / W) * (r / W));
    else
      ok = 0, z = 0;
    rz[2 * i] = r, rz[2 * i + 1] = z;
  }
  dm_status st = ok ? target_init(t, N, rz, R)
                    : dm_error_set(DM_ERR_INPUT,
                                   "option -target_shape: '%s' is not one of "
                                   "cone|cap|paraboloid|gaussian",
                                   shape);
  free(rz);
  if (st) dm_target_free(t);
  return st;
}
