/* Electrode zones as polygon masks (actuator.h, -electrodes_zone_masks):
 * read from a CSV of zone,loop,x_m,y_m rows, held once per file (the
 * actuator is copied by value everywhere; every copy points at the same
 * immutable mask) and evaluated point by point (even-odd rule). */
#include "demorph/actuator.h"
#include "demorph/csv.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  int zone, n;  /* zone 1..nz, vertices */
  double *xy;   /* m */
  double bb[4]; /* xmin, xmax, ymin, ymax */
} mask_loop;

struct dm_zonemask {
  char path[DM_STR_MAX];
  int nz, nl;
  mask_loop *loops;
  double rmin[DM_MAX_CHANNELS], rmax[DM_MAX_CHANNELS];
};

/* the masks read so far: an actuator keeps a pointer to one of them */
enum { MASK_CACHE = 16 };
static dm_zonemask *cache[MASK_CACHE];

static int in_loop(const mask_loop *l, double x, double y)
{
  if (x < l->bb[0] || x > l->bb[1] || y < l->bb[2] || y > l->bb[3]) return 0;
  int in = 0;
  for (int i = 0, j = l->n - 1; i < l->n; j = i++) {
    const double xi = l->xy[2 * i], yi = l->xy[2 * i + 1], xj = l->xy[2 * j], yj = l->xy[2 * j + 1];
    if ((yi > y) != (yj > y) && x < xj + (y - yj) * (xi - xj) / (yi - yj)) in = !in;
  }
  return in;
}

int dm_zonemask_zone(const dm_zonemask *m, double x, double y)
{
  /* loops are sorted by zone: the parity of the loops of one zone holding
   * the point */
  for (int i = 0; i < m->nl;) {
    const int z = m->loops[i].zone;
    int in = 0;
    for (; i < m->nl && m->loops[i].zone == z; i++) in ^= in_loop(&m->loops[i], x, y);
    if (in) return z;
  }
  return 0;
}

int dm_zonemask_count(const dm_zonemask *m)
{
  return m ? m->nz : 0;
}

const char *dm_zonemask_path(const dm_zonemask *m)
{
  return m ? m->path : "";
}

void dm_zonemask_bounds(const dm_zonemask *m, int zone, double *rmin, double *rmax)
{
  *rmin = m->rmin[zone], *rmax = m->rmax[zone];
}

static void mask_free(dm_zonemask *m)
{
  if (!m) return;
  for (int i = 0; i < m->nl; i++) free(m->loops[i].xy);
  free(m->loops);
  free(m);
}

static int cmp_loop(const void *a, const void *b)
{
  const mask_loop *p = a, *q = b;
  return (p->zone > q->zone) - (p->zone < q->zone);
}

dm_status dm_zonemask_load(const char *path, double radius, const dm_zonemask **out)
{
  for (int k = 0; k < MASK_CACHE; k++)
    if (cache[k] && !strcmp(cache[k]->path, path)) {
      *out = cache[k];
      return DM_OK;
    }
  dm_csv t;
  dm_status st = dm_csv_read(path, 0, &t);
  if (st) return st;
  int cz, cl, cx, cy;
  if ((st = dm_csv_use(&t, "zone", &cz)) || (st = dm_csv_use(&t, "loop", &cl)) ||
      (st = dm_csv_use(&t, "x_m", &cx)) || (st = dm_csv_use(&t, "y_m", &cy))) {
    dm_csv_free(&t);
    return st;
  }
  if (cz < 0 || cl < 0 || cx < 0 || cy < 0) {
    dm_csv_free(&t);
    return dm_error_set(DM_ERR_INPUT, "%s: needs the columns zone,loop,x_m,y_m", path);
  }
  dm_zonemask *m = calloc(1, sizeof *m);
  if (!m || !(m->loops = calloc(t.nrow + 1, sizeof *m->loops))) {
    free(m);
    dm_csv_free(&t);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  snprintf(m->path, sizeof m->path, "%s", path);
  for (size_t r = 0; r < t.nrow && !st;) {
    /* one loop: the consecutive rows of the same zone and loop number */
    const double z = dm_csv_at(&t, r, cz), l = dm_csv_at(&t, r, cl);
    if (!(z >= 1 && z <= DM_MAX_CHANNELS - 2) || z != floor(z)) {
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: zone %g: allowed an integer 1..%d", path, t.lines[r],
                        z, DM_MAX_CHANNELS - 2);
      break;
    }
    size_t e = r;
    while (e < t.nrow && dm_csv_at(&t, e, cz) == z && dm_csv_at(&t, e, cl) == l) e++;
    if (e - r < 3) {
      st = dm_error_set(DM_ERR_INPUT,
                        "%s:%zu: loop %g of zone %g has %zu points (a polygon "
                        "needs at least 3)",
                        path, t.lines[r], l, z, e - r);
      break;
    }
    mask_loop *ml = &m->loops[m->nl++];
    ml->zone = (int)z, ml->n = (int)(e - r);
    ml->xy = malloc(sizeof(double) * 2 * (e - r));
    if (!ml->xy) {
      st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
      break;
    }
    ml->bb[0] = ml->bb[2] = INFINITY, ml->bb[1] = ml->bb[3] = -INFINITY;
    for (size_t i = r; i < e; i++) {
      const double x = dm_csv_at(&t, i, cx), y = dm_csv_at(&t, i, cy);
      /* loops closed along the electrode's edge lie on it to round-off */
      if (!isfinite(x) || !isfinite(y) || hypot(x, y) > radius * (1 + 1e-4)) {
        st = dm_error_set(DM_ERR_INPUT, "%s:%zu: point (%g, %g) m is not on the disk (radius %g m)",
                          path, t.lines[i], x, y, radius);
        break;
      }
      ml->xy[2 * (i - r)] = x, ml->xy[2 * (i - r) + 1] = y;
      ml->bb[0] = fmin(ml->bb[0], x), ml->bb[1] = fmax(ml->bb[1], x);
      ml->bb[2] = fmin(ml->bb[2], y), ml->bb[3] = fmax(ml->bb[3], y);
    }
    if (ml->zone > m->nz) m->nz = ml->zone;
    r = e;
  }
  dm_csv_free(&t);
  if (!st && !m->nl) st = dm_error_set(DM_ERR_INPUT, "%s: no zone loops", path);
  if (st) {
    mask_free(m);
    return st;
  }
  qsort(m->loops, (size_t)m->nl, sizeof *m->loops, cmp_loop);
  /* each zone's radial extent (the mesh grades towards the smallest outer
   * edge): the vertices' radii, 0 inside when the zone holds the centre */
  for (int z = 0; z < DM_MAX_CHANNELS; z++) m->rmin[z] = INFINITY, m->rmax[z] = 0;
  for (int i = 0; i < m->nl; i++) {
    const mask_loop *ml = &m->loops[i];
    for (int q = 0; q < ml->n; q++) {
      const double r = hypot(ml->xy[2 * q], ml->xy[2 * q + 1]);
      m->rmin[ml->zone] = fmin(m->rmin[ml->zone], r),
      m->rmax[ml->zone] = fmax(m->rmax[ml->zone], r);
    }
  }
  for (int z = 1; z <= m->nz; z++) {
    if (m->rmin[z] == INFINITY) {
      st = dm_error_set(DM_ERR_INPUT, "%s: zone %d has no loop (zones are numbered 1..%d)", path, z,
                        m->nz);
      break;
    }
    if (dm_zonemask_zone(m, 0, 0) == z) m->rmin[z] = 0;
  }
  int slot = -1;
  for (int k = 0; k < MASK_CACHE && slot < 0; k++)
    if (!cache[k]) slot = k;
  if (!st && slot < 0)
    st = dm_error_set(DM_ERR_INPUT,
                      "%s: more than %d zone mask files in one "
                      "run",
                      path, MASK_CACHE);
  if (st) {
    mask_free(m);
    return st;
  }
  cache[slot] = m;
  *out = m;
  return DM_OK;
}

void dm_zonemask_release_all(void)
{
  for (int k = 0; k < MASK_CACHE; k++) mask_free(cache[k]), cache[k] = NULL;
}
