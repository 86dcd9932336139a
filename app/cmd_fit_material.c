/* demorph fit-material: Gent / neo-Hookean / Mooney-Rivlin fits to uniaxial
 * stress-stretch curves, one per file, with mean and sample std over files. */
#include "cli.h"
#include "demorph/csv.h"
#include "demorph/fit.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/summary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  char model[DM_STR_MAX], target[DM_STR_MAX], weighting[DM_STR_MAX];
  double strain_max, area, gauge;
} fm_opts;

#define OFF(f) offsetof(fm_opts, f)
static const dm_optspec fm_specs[] = {
    {"fit_model", DM_OPT_STRING, OFF(model), "gent", "-", "neohookean|gent|mooney-rivlin",
     "model to fit"},
    {"fit_strain_max", DM_OPT_REAL, OFF(strain_max), "0", "-", NULL,
     "fit only points with |stretch - 1| <= this (0: all; the paper's rings: 0.01)"},
    {"specimen_area", DM_OPT_REAL, OFF(area), "0", "m^2", NULL,
     "cross-section, to turn force_N into stress"},
    {"gauge_length", DM_OPT_REAL, OFF(gauge), "0", "m", NULL,
     "gauge length, to turn displacement_m into stretch"},
    {"fit_weighting", DM_OPT_STRING, OFF(weighting), "absolute", "-", "absolute|relative",
     "residuals in Pa (constant noise) or relative to the data (noise ~ signal)"},
    {"fit_target", DM_OPT_STRING, OFF(target), "elastomer", "-", "elastomer|rings",
     "which material the printed YAML snippet sets"},
};
static const dm_optgroup fm_options = {"Material fit", fm_specs,
                                       sizeof fm_specs / sizeof fm_specs[0]};
static const dm_optgroup *const fm_groups[] = {&fm_options, &dm_output_options, NULL};

typedef struct {
  int n;
  double *l, *s;
} curve;

/* The columns a uniaxial test may come in: the unit in the name says the
 * scale to SI. Stress columns without "true" are nominal (engineering)
 * stress; "strain" is the engineering strain (stretch - 1). */
typedef struct {
  const char *name;
  double scale;
} colname;
static const colname stretch_cols[] = {{"stretch", 1}, {"strain", 1}, {"displacement_m", 1}};
static const colname stress_cols[] = {{"nominal_stress_Pa", 1},    {"nominal_stress_kPa", 1e3},
                                      {"nominal_stress_MPa", 1e6}, {"stress_Pa", 1},
                                      {"stress_kPa", 1e3},         {"stress_MPa", 1e6},
                                      {"true_stress_Pa", 1},       {"true_stress_kPa", 1e3},
                                      {"true_stress_MPa", 1e6},    {"force_N", 1}};
enum { NSTRETCH = 3, NSTRESS = 10, FIRST_TRUE = 6, FORCE = 9 };

/* The first of cols[] the table has: its index in cols (-1: none), column. */
static dm_status pick(const dm_csv *t, const colname *cols, int n, int *which, int *col)
{
  *which = *col = -1;
  for (int k = 0; k < n; k++) {
    int c;
    const dm_status st = dm_csv_use(t, cols[k].name, &c);
    if (st) return st;
    if (c >= 0 && *which < 0) *which = k, *col = c;
  }
  return DM_OK;
}

/* Stretch and nominal stress from whichever columns the file has. */
static dm_status load_curve(const char *path, const fm_opts *o, curve *c)
{
  dm_csv t;
  dm_status st = dm_csv_read(path, 0, &t);
  if (st) return st;
  int wl, cl, ws, cs;
  if ((st = pick(&t, stretch_cols, NSTRETCH, &wl, &cl)) ||
      (st = pick(&t, stress_cols, NSTRESS, &ws, &cs))) {
    dm_csv_free(&t);
    return st;
  }
  if (wl < 0 || ws < 0) {
    char found[512] = "";
    size_t u = 0;
    for (int i = 0; i < t.ncol && u < sizeof found; i++)
      u += (size_t)snprintf(found + u, sizeof found - u, "%s%s", i ? ", " : "", t.names[i]);
    st = dm_error_set(DM_ERR_INPUT,
                      "%s: needs a column stretch, strain or displacement_m and one of "
                      "nominal_stress_Pa, stress_Pa, true_stress_Pa (or _kPa, _MPa) or force_N; "
                      "found: %s",
                      path, found);
    dm_csv_free(&t);
    return st;
  }
  if (wl == 2 && !(o->gauge > 0))
    st = dm_error_set(DM_ERR_INPUT, "%s: displacement_m needs -gauge_length > 0 (m)", path);
  else if (ws == FORCE && !(o->area > 0))
    st = dm_error_set(DM_ERR_INPUT, "%s: force_N needs -specimen_area > 0 (m^2)", path);
  if (st) {
    dm_csv_free(&t);
    return st;
  }
  c->n = (int)t.nrow;
  c->l = malloc(sizeof(double) * (t.nrow + 1));
  c->s = malloc(sizeof(double) * (t.nrow + 1));
  if (!c->l || !c->s) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (size_t i = 0; !st && i < t.nrow; i++) {
    const double x = dm_csv_at(&t, i, cl);
    const double l = wl == 0 ? x : wl == 1 ? 1.0 + x : 1.0 + x / o->gauge;
    if (!(l > 0)) {
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: stretch must be > 0 (got %g)", path, t.lines[i], l);
      break;
    }
    c->l[i] = l;
    const double y = dm_csv_at(&t, i, cs) * stress_cols[ws].scale;
    c->s[i] = ws == FORCE        ? y / o->area
              : ws >= FIRST_TRUE ? y / l /* incompressible: s = sigma / l */
                                 : y;
  }
  dm_csv_free(&t);
  return st;
}

static void put(FILE *f, double v)
{
  isfinite(v) ? fprintf(f, ",%.10g", v) : fprintf(f, ",");
}

enum { F_MU, F_JLIM, F_C2, F_R2, F_RMS };

static double field(const dm_fit_result *r, int which)
{
  switch (which) {
  case F_MU: return r->mu;
  case F_JLIM: return r->jlim;
  case F_C2: return r->c2;
  case F_R2: return r->r2;
  default: return r->rms;
  }
}

static double mean_of(const dm_fit_result *r, int n, int which)
{
  double m = 0;
  for (int i = 0; i < n; i++) m += field(&r[i], which);
  return m / n;
}

static double std_of(const dm_fit_result *r, int n, int which)
{
  if (n < 2) return NAN;
  const double m = mean_of(r, n, which);
  double v = 0;
  for (int i = 0; i < n; i++) v += (field(&r[i], which) - m) * (field(&r[i], which) - m);
  return sqrt(v / (n - 1));
}

static int run_fit_material(int npos, char **pos)
{
  const double t0 = dm_cli_wtime();
  fm_opts o;
  dm_outopts out;
  dm_status st;
  memset(&o, 0, sizeof o);
  if ((st = dm_options_read(&fm_options, &o)) || (st = dm_cli_read_output("fit-material", &out)) ||
      (st = dm_options_check_unused()))
    return dm_cli_fail("fit-material", st);
  if (npos < 1)
    return dm_cli_fail("fit-material",
                       dm_error_set(DM_ERR_INPUT,
                                    "needs at least one CSV file: demorph "
                                    "fit-material FILE.csv [FILE2.csv ...] [options]"));
  if (!strcmp(o.target, "rings") && strcmp(o.model, "neohookean"))
    return dm_cli_fail("fit-material",
                       dm_error_set(DM_ERR_INPUT, "option -fit_target rings: the ring material "
                                                  "is neo-Hookean; use -fit_model neohookean"));
  if (o.strain_max < 0 || o.area < 0 || o.gauge < 0)
    return dm_cli_fail("fit-material",
                       dm_error_set(DM_ERR_INPUT, "options -fit_strain_max, -specimen_area and "
                                                  "-gauge_length must be >= 0"));
  const dm_model *m = dm_model_find(o.model);
  curve *c = calloc((size_t)npos, sizeof *c);
  dm_fit_result *r = calloc((size_t)npos, sizeof *r);
  int *ok = calloc((size_t)npos, sizeof *ok);
  int code = 0, nok = 0;
  if (!c || !r || !ok) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int i = 0; !st && i < npos; i++) st = load_curve(pos[i], &o, &c[i]);
  dm_status fitst = DM_OK;
  char fitmsg[1024] = "";
  for (int i = 0; !st && i < npos; i++) {
    dm_status fs = dm_fit_uniaxial(m, c[i].n, c[i].l, c[i].s, o.strain_max,
                                   !strcmp(o.weighting, "relative"), &r[i]);
    if (fs == DM_ERR_INPUT)
      st = dm_error_prefix(fs, "%s: ", pos[i]);
    else if (fs) {
      fitst = fs;
      snprintf(fitmsg, sizeof fitmsg, "%s: %s", pos[i], dm_error_message());
    } else {
      ok[i] = 1;
      /* keep the converged fits first for the statistics */
      r[nok] = r[i];
      nok++;
    }
  }
  if (st) code = dm_cli_fail("fit-material", st);
  const int rank = dm_cli_rank();
  if (!code && !rank) {
    dm_outfile f;
    char yaml[1024];
    const double mu = mean_of(r, nok, F_MU);
    int u = snprintf(yaml, sizeof yaml, "%s:\n", o.target);
    if (!strcmp(o.target, "elastomer"))
      u += snprintf(yaml + u, sizeof yaml - u, "  model: %s\n", m->name);
    u += snprintf(yaml + u, sizeof yaml - u, "  shear_modulus: %.6g\n", mu);
    if (!strcmp(m->name, "gent"))
      snprintf(yaml + u, sizeof yaml - u, "  jlim: %.6g\n", mean_of(r, nok, F_JLIM));
    if (!strcmp(m->name, "mooney-rivlin"))
      snprintf(yaml + u, sizeof yaml - u, "  c2: %.6g\n", mean_of(r, nok, F_C2));
    if ((st = dm_output_mkdir(out.output_dir)) ||
        (st = dm_outfile_open(&f, out.output_dir, "fit.csv", 1))) {
      code = dm_cli_fail("fit-material", st);
    } else {
      fprintf(f.f, "file,model,mu_Pa,mu_stderr_Pa,jlim,jlim_stderr,c2_Pa,c2_stderr_Pa,r2,rms_Pa,"
                   "bound\n");
      for (int i = 0, j = 0; i < npos; i++) {
        dm_csv_put_field(f.f, pos[i]);
        fprintf(f.f, ",%s", m->name);
        if (!ok[i]) {
          fprintf(f.f, ",,,,,,,,,\n");
          continue;
        }
        const dm_fit_result *q = &r[j++];
        put(f.f, q->mu), put(f.f, q->mu_se), put(f.f, q->jlim), put(f.f, q->jlim_se);
        put(f.f, q->c2), put(f.f, q->c2_se), put(f.f, q->r2), put(f.f, q->rms);
        fprintf(f.f, ",%s\n", q->bound_key);
      }
      const int offs[4] = {F_MU, F_JLIM, F_C2, F_R2};
      for (int row = 0; row < 2 && nok; row++) {
        double (*fn)(const dm_fit_result *, int, int) = row ? std_of : mean_of;
        fprintf(f.f, "%s,%s", row ? "std" : "mean", m->name);
        put(f.f, fn(r, nok, offs[0])), fprintf(f.f, ",");
        put(f.f, fn(r, nok, offs[1])), fprintf(f.f, ",");
        put(f.f, fn(r, nok, offs[2])), fprintf(f.f, ",");
        put(f.f, fn(r, nok, offs[3])), put(f.f, fn(r, nok, F_RMS));
        fprintf(f.f, ",\n");
      }
      if ((st = dm_outfile_commit(&f))) code = dm_cli_fail("fit-material", st);
    }
    if (!code && nok) {
      if ((st = dm_outfile_open(&f, out.output_dir, "fit.yaml", 1)) == DM_OK) {
        fprintf(f.f, "# demorph fit-material, mean over %d file(s)\n%s", nok, yaml);
        st = dm_outfile_commit(&f);
      }
      if (st) code = dm_cli_fail("fit-material", st);
    }
    if (!code && out.plots && nok) {
      dm_series *ser = calloc((size_t)(2 * npos), sizeof *ser);
      double *buf = malloc(sizeof(double) * 400 * (size_t)npos);
      double *sk = NULL;
      int ns = 0;
      size_t tot = 0;
      for (int i = 0; i < npos; i++) tot += (size_t)c[i].n;
      sk = malloc(sizeof(double) * (tot + 1));
      char(*lab)[128] = calloc((size_t)npos, sizeof *lab);
      if (ser && buf && sk && lab) {
        size_t at = 0;
        for (int i = 0, j = 0; i < npos; i++) {
          for (int p = 0; p < c[i].n; p++) sk[at + p] = 1e-3 * c[i].s[p];
          /* the legend names the file and its fitted parameters */
          const char *base = strrchr(pos[i], '/') ? strrchr(pos[i], '/') + 1 : pos[i];
          const dm_fit_result *q = ok[i] ? &r[j++] : NULL;
          int u = snprintf(lab[i], sizeof lab[i], "%.32s", base);
          if (q) u += snprintf(lab[i] + u, sizeof lab[i] - u, ": mu = %.4g kPa", 1e-3 * q->mu);
          if (q && isfinite(q->jlim))
            u += snprintf(lab[i] + u, sizeof lab[i] - u, ", J#dlim#u = %.4g", q->jlim);
          if (q && isfinite(q->c2))
            snprintf(lab[i] + u, sizeof lab[i] - u, ", c#d2#u = %.4g kPa", 1e-3 * q->c2);
          ser[ns++] = (dm_series){c[i].n, c[i].l, sk + at, lab[i], i % 8, DM_LINE_POINTS};
          at += (size_t)c[i].n;
          if (!q) continue;
          const dm_params p = {q->mu, 1.0, isfinite(q->jlim) ? q->jlim : 1.0,
                               isfinite(q->c2) ? q->c2 : 0.0, 0.0};
          double lmin = c[i].l[0], lmax = c[i].l[0];
          for (int t = 0; t < c[i].n; t++)
            lmin = fmin(lmin, c[i].l[t]), lmax = fmax(lmax, c[i].l[t]);
          if (o.strain_max > 0)
            lmin = fmax(lmin, 1 - o.strain_max), lmax = fmin(lmax, 1 + o.strain_max);
          double *xl = buf + 400 * (size_t)i, *yl = xl + 200;
          int np = 0;
          for (int t = 0; t < 200; t++) {
            double s;
            xl[np] = lmin + (lmax - lmin) * t / 199.0;
            if (dm_homog_incompressible(m, &p, DM_HOMOG_UNIAXIAL, xl[np], 0, &s, NULL)) break;
            yl[np++] = 1e-3 * s;
          }
          ser[ns++] = (dm_series){np, xl, yl, NULL, i % 8, DM_LINE_SOLID};
        }
        char title[128];
        snprintf(title, sizeof title, "Uniaxial fit (%s): points data, lines fit", m->name);
        st = dm_plot_xy(out.output_dir, "fit.png", title, "stretch", "nominal stress (kPa)",
                        DM_LEGEND_TOP_LEFT, ns, ser);
        if (st) code = dm_cli_fail("fit-material", st);
      }
      free(ser), free(buf), free(sk), free(lab);
    }
    if (!code) {
      for (int i = 0, j = 0; i < npos; i++) {
        if (!ok[i]) {
          printf("%s: not converged\n", pos[i]);
          continue;
        }
        const dm_fit_result *q = &r[j++];
        printf("%s: mu = %.6g +- %.3g Pa", pos[i], q->mu, q->mu_se);
        /* a parameter at a bound has no standard error */
        if (isfinite(q->jlim))
          isfinite(q->jlim_se) ? printf(", J_lim = %.5g +- %.3g", q->jlim, q->jlim_se)
                               : printf(", J_lim = %.5g (at its bound)", q->jlim);
        if (isfinite(q->c2))
          isfinite(q->c2_se) ? printf(", c2 = %.5g +- %.3g Pa", q->c2, q->c2_se)
                             : printf(", c2 = %.5g Pa (at its bound)", q->c2);
        printf(", R^2 = %.6f, RMS = %.4g Pa, %d points\n", q->r2, q->rms, q->npts);
        if (q->bound[0]) printf("  bound active: %s\n", q->bound);
      }
      /* every fitted parameter's mean and sample std over the files */
      if (nok) {
        printf("mean over %d file%s: mu = %.6g Pa", nok, nok > 1 ? "s" : "", mu);
        if (nok > 1) printf(" (std %.4g)", std_of(r, nok, F_MU));
        const int which[2] = {F_JLIM, F_C2};
        const char *pname[2] = {"J_lim", "c2"}, *unit[2] = {"", " Pa"};
        for (int w = 0; w < 2; w++) {
          if (!isfinite(field(&r[0], which[w]))) continue;
          printf(", %s = %.6g%s", pname[w], mean_of(r, nok, which[w]), unit[w]);
          if (nok > 1) printf(" (std %.4g%s)", std_of(r, nok, which[w]), unit[w]);
        }
        printf("\n");
      }
      /* summary.txt, the layout every command shares */
      dm_summary sm;
      if (!(st = dm_summary_begin(&sm, out.output_dir, "fit-material",
                                  "uniaxial fits of an incompressible model"))) {
        fprintf(sm.f, "model: %s\nweighting: %s\nstrain_max: %g\ntarget: %s\n", m->name,
                o.weighting, o.strain_max, o.target);
        for (int i = 0; i < npos; i++) fprintf(sm.f, "file: %s\n", pos[i]);
        dm_summary_section(&sm, "result");
        fprintf(sm.f, "converged: %d of %d\n", nok, npos);
        const int which[3] = {F_MU, F_JLIM, F_C2};
        const char *key[3] = {"mu_Pa", "jlim", "c2_Pa"};
        for (int w = 0; w < 3 && nok; w++) {
          if (!isfinite(field(&r[0], which[w]))) continue;
          fprintf(sm.f, "mean_%s: %.8g\n", key[w], mean_of(r, nok, which[w]));
          if (nok > 1) fprintf(sm.f, "std_%s: %.6g\n", key[w], std_of(r, nok, which[w]));
        }
        for (int j = 0; j < nok; j++)
          if (r[j].bound[0]) fprintf(sm.f, "bound_active: %s\n", r[j].bound_key);
        const char *files[3] = {"fit.csv", "fit.yaml", "fit.png"};
        const int nf = nok ? (out.plots ? 3 : 2) : 1;
        st = dm_summary_end(&sm, nf, files, fitst != DM_OK, fitmsg, dm_cli_wtime() - t0);
      }
      if (st) code = dm_cli_fail("fit-material", st);
      if (nok) printf("\nYAML for the solvers (also in %s/fit.yaml):\n%s", out.output_dir, yaml);
      printf("results in %s/ (fit.csv%s%s, summary.txt)\n", out.output_dir, nok ? ", fit.yaml" : "",
             out.plots && nok ? ", fit.png" : "");
    }
  }
  if (!code && fitst) {
    dm_error_set(fitst, "%s", fitmsg);
    code = dm_cli_fail("fit-material", fitst);
  }
  for (int i = 0; c && i < npos; i++) free(c[i].l), free(c[i].s);
  free(c), free(r), free(ok);
  return code;
}

const dm_command dm_cmd_fit_material = {
    "fit-material", "fit neo-Hookean, Gent or Mooney-Rivlin to uniaxial stress-stretch data",
    "FILE.csv [FILE2.csv ...] ", fm_groups, run_fit_material};
