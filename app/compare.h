/* Measured data on the figures of cone and simulate: -compare_apex and
 * -compare_profile (CSV files with the columns demorph writes), and their
 * RMS difference from the model for summary.txt. */
#ifndef DEMORPH_APP_COMPARE_H
#define DEMORPH_APP_COMPARE_H

#include "demorph/error.h"
#include "demorph/options.h"

#include <stdio.h>

typedef struct {
  char apex[DM_STR_MAX], profile[DM_STR_MAX];
  double profile_voltage;
} dm_compare_opts;
extern const dm_optgroup dm_compare_options;

typedef struct {
  int na, np;
  double *av, *az; /* measured apex: voltage (kV), apex (mm) */
  double *pr, *pz; /* measured profile: r (mm), z (mm) */
  double pv;       /* voltage of the measured profile (V) */
} dm_compare;

/* Read the options and the files they name (DM_ERR_INPUT naming file and
 * line). The profile's voltage must be one of the report voltages (default:
 * the highest). */
dm_status dm_compare_read(const dm_reallist *report, double vmax, dm_compare *c);
void dm_compare_free(dm_compare *c);
/* Two columns of a CSV file (x scaled by sx), finite numbers, at least one
 * row; *x, *y malloc'ed (free them also on error). */
dm_status dm_csv_load_xy(const char *path, const char *cx, const char *cy, double sx, int *n,
                         double **x, double **y);
/* RMS of measured - model over the measured points inside the model's x
 * range (model x increasing, linear interpolation); *used = their count. */
double dm_compare_rms(int nm, const double *xm, const double *ym, int n, const double *x,
                      const double *y, int *used);
/* "compare_apex_file:", "compare_apex_rms_mm:" ... lines for summary.txt;
 * model apex curve (kV, mm) and the model profile at c->pv (mm). */
void dm_compare_report(FILE *f, const dm_compare *c, int na, const double *av, const double *az,
                       int np, const double *pr, const double *pz);

#endif
