#include "compare.h"

#include "demorph/csv.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define OFF(f) offsetof(dm_compare_opts, f)
static const dm_optspec compare_specs[] = {
    {"compare_apex", DM_OPT_STRING, OFF(apex), "", "-", NULL,
     "measured apex curve (CSV voltage_V,apex_mm) drawn on apex.png, RMS in summary.txt"},
    {"compare_profile", DM_OPT_STRING, OFF(profile), "", "-", NULL,
     "measured profile (CSV r_mm,z_mm) drawn on profiles.png, RMS in summary.txt"},
    {"compare_profile_voltage", DM_OPT_REAL, OFF(profile_voltage), "-1", "V", NULL,
     "voltage of that profile, one of -voltage_report (-1: the highest)"},
};
const dm_optgroup dm_compare_options = {"Measured data on the figures", compare_specs,
                                        sizeof compare_specs / sizeof compare_specs[0]};

dm_status dm_csv_load_xy(const char *path, const char *cx, const char *cy, double sx, int *n,
                         double **x, double **y)
{
  *n = 0, *x = *y = NULL;
  dm_csv t;
  int ix, iy;
  dm_status st = dm_csv_read(path, 0, &t);
  if (st) return st;
  if (!(st = dm_csv_use(&t, cx, &ix)) && !(st = dm_csv_use(&t, cy, &iy)) && (ix < 0 || iy < 0))
    st = dm_error_set(DM_ERR_INPUT, "%s: needs columns %s and %s", path, cx, cy);
  if (!st && t.nrow < 1) st = dm_error_set(DM_ERR_INPUT, "%s: no data rows", path);
  if (!st) {
    *x = malloc(sizeof(double) * (t.nrow + 1)), *y = malloc(sizeof(double) * (t.nrow + 1));
    if (!*x || !*y) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    for (size_t i = 0; !st && i < t.nrow; i++) {
      (*x)[i] = sx * dm_csv_at(&t, i, ix), (*y)[i] = dm_csv_at(&t, i, iy);
      if (!isfinite((*x)[i]) || !isfinite((*y)[i]))
        st = dm_error_set(DM_ERR_INPUT, "%s:%zu: %s and %s must be finite numbers", path,
                          t.lines[i], cx, cy);
    }
    *n = (int)t.nrow;
  }
  dm_csv_free(&t);
  return st;
}

dm_status dm_compare_read(const dm_reallist *report, double vmax, dm_compare *c)
{
  dm_compare_opts o;
  memset(c, 0, sizeof *c);
  dm_status st = dm_options_read(&dm_compare_options, &o);
  if (st) return st;
  c->pv = o.profile_voltage;
  if (c->pv < 0) {
    for (int k = 0; k < report->n; k++)
      if (report->v[k] <= vmax) c->pv = fmax(c->pv, report->v[k]);
  } else {
    int found = 0;
    for (int k = 0; k < report->n; k++) found |= fabs(report->v[k] - c->pv) < 1e-9 * (1 + c->pv);
    if (!found)
      return dm_error_set(DM_ERR_INPUT,
                          "option -compare_profile_voltage: %g V is not one of the "
                          "-voltage_report voltages",
                          c->pv);
  }
  if (o.apex[0] &&
      (st = dm_csv_load_xy(o.apex, "voltage_V", "apex_mm", 1e-3, &c->na, &c->av, &c->az))) {
    dm_compare_free(c);
    return dm_error_prefix(st, "option -compare_apex: ");
  }
  if (o.profile[0] &&
      (st = dm_csv_load_xy(o.profile, "r_mm", "z_mm", 1.0, &c->np, &c->pr, &c->pz))) {
    dm_compare_free(c);
    return dm_error_prefix(st, "option -compare_profile: ");
  }
  if (o.profile[0] && !(c->pv >= 0)) {
    dm_compare_free(c);
    return dm_error_set(DM_ERR_INPUT, "option -compare_profile: no -voltage_report voltage to "
                                      "compare it with");
  }
  return DM_OK;
}

void dm_compare_free(dm_compare *c)
{
  free(c->av), free(c->az), free(c->pr), free(c->pz);
  memset(c, 0, sizeof *c);
}

double dm_compare_rms(int nm, const double *xm, const double *ym, int n, const double *x,
                      const double *y, int *used)
{
  double ss = 0;
  int k = 0;
  for (int i = 0; i < nm; i++) {
    if (n < 2 || xm[i] < x[0] || xm[i] > x[n - 1]) continue;
    int j = 1;
    while (j < n - 1 && x[j] < xm[i]) j++;
    const double w = x[j] > x[j - 1] ? (xm[i] - x[j - 1]) / (x[j] - x[j - 1]) : 0;
    const double d = ym[i] - (y[j - 1] + w * (y[j] - y[j - 1]));
    ss += d * d, k++;
  }
  *used = k;
  return k ? sqrt(ss / k) : NAN;
}

void dm_compare_report(FILE *f, const dm_compare *c, int na, const double *av, const double *az,
                       int np, const double *pr, const double *pz)
{
  int used;
  if (c->na) {
    const double rms = dm_compare_rms(c->na, c->av, c->az, na, av, az, &used);
    fprintf(f, "compare_apex_rms_mm: %.6g\ncompare_apex_points: %d of %d\n", rms, used, c->na);
  }
  if (c->np) {
    const double rms = dm_compare_rms(c->np, c->pr, c->pz, np, pr, pz, &used);
    fprintf(f,
            "compare_profile_voltage_V: %g\ncompare_profile_rms_mm: %.6g\n"
            "compare_profile_points: %d of %d\n",
            c->pv, rms, used, c->np);
  }
}
