/* demorph paper: every figure of the paper (Hajiesmaili et al., the
 * actuator of examples/paper.yaml) that a model reproduces, regenerated in
 * one run, with report.md, report.html (figures inline) and paper.csv (one
 * row per quantitative statement of the paper: the paper's value, demorph's,
 * the deviation and its explanation).
 *
 * This file only orchestrates: each figure is one run of an existing
 * subcommand (simulate, sweep, forcemap, cone, curvature, fit-permittivity)
 * with its options written as a YAML file beside its output folder, then
 * the numbers are read back from the runs' CSV/summary files.
 *
 * Why child processes (fork + exec of this same binary) and not in-process
 * calls of the commands' run functions (as `sweep` does for one command):
 * - a figure's inputs are exactly what the user reruns: `demorph CMD
 *   -options_file figX.yaml -output_dir figX` in the report's folder is
 *   the very command line the child got, nothing inherited from the parent;
 * - every run gets a fresh PETSc options database (the options of one
 *   figure, e.g. -dimension 3 or -stiffeners_file, cannot leak into the
 *   next; PetscOptionsClear would also drop the user's PETSc options) and
 *   its own output staging (dm_run_* is one run per process);
 * - a run that fails, aborts or leaks (ASan/LSan report at the child's
 *   exit) costs its figure, not the report, and shows in its log.txt;
 * - MPI: the child is a fresh singleton. The parent's environment is
 *   passed on without the variables an MPI launcher or the parent's own
 *   singleton start set (OMPI_*, PMIX_*, ...), so the child does not try to
 *   join the parent's job; the paper command itself refuses more than one
 *   rank (its runs are serial one after another; the machine's cores are
 *   better spent by running it per figure).
 */
#include "cli.h"
#include "demorph/actuator.h"
#include "demorph/csv.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/stiffeners.h"
#include "demorph/summary.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <petscsys.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

#ifndef DEMORPH_EXAMPLES_DIR
#define DEMORPH_EXAMPLES_DIR "examples"
#endif

typedef struct {
  char quality[DM_STR_MAX], figures[DM_STR_MAX], patterns[DM_STR_MAX];
} pp_opts;

#define OFF(f) offsetof(pp_opts, f)
static const dm_optspec pp_specs[] = {
    {"paper_quality", DM_OPT_STRING, OFF(quality), "full", "-", "quick|full",
     "quick: coarse meshes (minutes on one core); full: the meshes docs/validation.md calls "
     "converged"},
    {"paper_figures", DM_OPT_STRING, OFF(figures), "all", "-", NULL,
     "which figures, comma separated: 2,3,4,5,6,fit (fit: the permittivity round trip on the "
     "Fig. 4 run) or all"},
    /* the default is resolved at run time, so that the options reference
     * does not depend on where the source tree was built */
    {"paper_patterns_dir", DM_OPT_STRING, OFF(patterns), "", "-", NULL,
     "folder holding the Fig. 6 stiffener patterns oblique.yaml, anticone.yaml, segments.yaml "
     "(default: the examples/ folder of the source tree demorph was built from)"},
};
static const dm_optgroup pp_options = {"Paper reproduction", pp_specs,
                                       sizeof pp_specs / sizeof pp_specs[0]};
static const dm_optgroup *const pp_groups[] = {&pp_options, &dm_output_options, NULL};

/* The paper's actuator (its section 2 and Methods; the same as
 * examples/paper.yaml): every figure's YAML starts with it. */
static const char paper_actuator[] = "actuator:\n"
                                     "  radius: 15.5e-3\n"
                                     "  electrode_radius: 15.0e-3\n"
                                     "  layers: 12\n"
                                     "  active_layers: 10\n"
                                     "  layer_thickness: 61e-6\n"
                                     "elastomer:\n"
                                     "  model: neohookean\n"
                                     "  shear_modulus: 327e3\n"
                                     "  bulk_ratio: 100\n"
                                     "  jlim: 5.7\n"
                                     "  permittivity: %g\n"
                                     "rings:\n"
                                     "  width: 200e-6\n"
                                     "  height: 50e-6\n"
                                     "  profile: segment\n"
                                     "  shear_modulus: 136e6\n";

enum { G_2 = 1, G_3 = 2, G_4 = 4, G_5 = 8, G_6 = 16, G_FIT = 32, G_ALL = 63 };

enum { NJOB_MAX = 24 };
typedef struct {
  char id[64];        /* output folder and YAML base name */
  const char *cmd;    /* subcommand */
  char input[128];    /* positional input (relative to the report folder), or "" */
  char yaml[2048];    /* options, after the actuator block */
  const char *figure; /* for the progress lines */
  int code;           /* exit code (-1: not run) */
  double seconds;
  double cpu; /* the child's user + system time, s */
} pp_job;

typedef struct {
  pp_job job[NJOB_MAX];
  int njob;
  int quick;
  char root[PATH_MAX]; /* the staging folder of the report (children's cwd) */
} pp_run;

static pp_job *add_job(pp_run *r, const char *id, const char *cmd, const char *figure)
{
  pp_job *j = &r->job[r->njob++];
  memset(j, 0, sizeof *j);
  snprintf(j->id, sizeof j->id, "%s", id);
  j->cmd = cmd, j->figure = figure, j->code = -1;
  return j;
}

static void yaml_add(pp_job *j, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void yaml_add(pp_job *j, const char *fmt, ...)
{
  const size_t n = strlen(j->yaml);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(j->yaml + n, sizeof j->yaml - n, fmt, ap);
  va_end(ap);
}

/* Mesh and step options per quality. quick: 1 mm radial cells in 2D (the
 * tests' coarse actuator), 4 mm / 2 mm in-plane with one stack element in
 * 3D (tests fig6_designs); full: the default 2D mesh (0.38 % from the 2x
 * refined one at 3 kV) and 3 mm / 1 mm with 2 stack elements in 3D
 * (docs/validation.md). */
static void mesh2d(pp_job *j, int quick)
{
  if (quick) yaml_add(j, "mesh_radial_size: 1e-3\n");
}
static void mesh3d(pp_job *j, int quick)
{
  yaml_add(j, "dimension: 3\n");
  if (quick)
    yaml_add(j, "mesh_inplane_size: 4e-3\nmesh_edge_size: 2e-3\nmesh_stack_elements: 1\n");
  else
    yaml_add(j, "mesh_inplane_size: 3e-3\nmesh_edge_size: 1e-3\nmesh_stack_elements: 2\n");
}

static const char *const fig6_designs[4] = {"oblique", "anticone", "segments", "anticone_both"};
static const char *const fig6_symmetry[3] = {"half", "quarter", "quarter"};
static const int spacings_mm[4] = {2, 3, 4, 5}; /* Fig. 4a; 1 mm is the fig4 run */

static void plan(pp_run *r, int groups)
{
  const int q = r->quick;
  pp_job *j = add_job(r, "cone", "cone", "closed form");
  yaml_add(j, "voltage_max: 3000\nvoltage_steps: 30\nvoltage_report: 1000,2000,3000\n");
  if (groups & (G_4 | G_FIT)) {
    j = add_job(r, "fig4_15rings", "simulate", "Fig. 4b-d");
    yaml_add(j, "voltage_max: 3000\nvoltage_steps: 30\nvoltage_report: 1000,2000,3000\n");
    mesh2d(j, q);
  }
  if (groups & G_4)
    for (int k = 0; k < 4; k++) {
      char id[64], radii[256] = "";
      const int s = spacings_mm[k];
      snprintf(id, sizeof id, "fig4a_spacing_%dmm", s);
      j = add_job(r, id, "simulate", "Fig. 4a");
      for (int m = s; m <= 15; m += s) {
        const size_t n = strlen(radii);
        snprintf(radii + n, sizeof radii - n, "%s%de-3", n ? "," : "", m);
      }
      yaml_add(j, "rings_radii: %s\nvoltage_max: 3000\nvoltage_steps: 30\nvoltage_report: 3000\n",
               radii);
      mesh2d(j, q);
    }
  if (groups & G_3) {
    j = add_job(r, "fig3_rings", "sweep", "Fig. 3b-c");
    yaml_add(j, "sweep_option: rings_count\nsweep_values: 3,5,10,15\n"
                "voltage_max: 3000\nvoltage_steps: 30\nvoltage_report: 500,3000\n");
    mesh2d(j, q);
  }
  if (groups & G_2) {
    j = add_job(r, "fig2_3d", "simulate", "Fig. 2c-d");
    yaml_add(j, "symmetry: quarter\nvoltage_max: 3000\nvoltage_steps: %d\nvoltage_report: 3000\n",
             q ? 6 : 12);
    mesh3d(j, q);
    j = add_job(r, "fig2_curvature", "curvature", "Fig. 2d");
    snprintf(j->input, sizeof j->input, "fig2_3d/heightmap_3000V.csv");
  }
  if (groups & G_5) {
    j = add_job(r, "fig5_forcemap", "forcemap", "Fig. 5b-c");
    if (q) yaml_add(j, "forcemap_voltage_steps: 5\nforcemap_displacement_steps: 12\n");
    mesh2d(j, q);
  }
  if (groups & G_6)
    for (int k = 0; k < 3; k++) {
      char id[64];
      snprintf(id, sizeof id, "fig6_%s", fig6_designs[k]);
      j = add_job(r, id, "simulate", "Fig. 6");
      yaml_add(j,
               "stiffeners_file: fig6_%s_pattern.yaml\nsymmetry: %s\nvoltage_max: 2500\n"
               "voltage_steps: 5\nvoltage_report: 2500\n",
               fig6_designs[k], fig6_symmetry[k]);
      mesh3d(j, q);
      snprintf(id, sizeof id, "fig6_%s_curvature", fig6_designs[k]);
      j = add_job(r, id, "curvature", "Fig. 6");
      snprintf(j->input, sizeof j->input, "fig6_%s/heightmap_2500V.csv", fig6_designs[k]);
    }
  if (groups & G_6) {
    /* the anticone the paper shows needs radial growth blocked through the
     * thickness (the same ribs on both faces) and the rim free: the flat
     * sheet bifurcates into the two-fold saddle (m = 2, about 830 V), and
     * the switched branch (no imperfection) is the lowest stable state at
     * 3 kV (docs/validation.md, the free-rim anticone study); the 3 mm / 1
     * mm mesh in both qualities (the waves need it) */
    j = add_job(r, "fig6_anticone_both", "simulate", "Fig. 6");
    yaml_add(j, "stiffeners_file: fig6_anticone_both_pattern.yaml\nsymmetry: quarter\n"
                "voltage_max: 3000\nvoltage_steps: 12\nvoltage_report: 3000\n"
                "support: centre\ncontinuation: arclength\ncontinuation_switch: 1\n"
                "arclength_target_iterations: 6\ndimension: 3\n"
                "mesh_inplane_size: 3e-3\nmesh_edge_size: 1e-3\nmesh_stack_elements: 2\n");
    j = add_job(r, "fig6_anticone_both_curvature", "curvature", "Fig. 6");
    snprintf(j->input, sizeof j->input, "fig6_anticone_both/branch1_heightmap_3000V.csv");
    yaml_add(j, "gauss_bonnet_radius: 10e-3\n");
  }
  if (groups & G_FIT) {
    /* the round trip: the FE apex curve of fig4 (eps_r = 8) fitted from 6
     * with the FE behind the fit, on the same mesh */
    j = add_job(r, "fit_permittivity", "fit-permittivity", "permittivity fit");
    snprintf(j->input, sizeof j->input, "fig4_15rings/apex.csv");
    /* the fitted voltage scale is sqrt(8/6) = 1.155: the FE curve to 1.25 x 3 kV */
    yaml_add(j, "fit_backend: fe\nfit_fe_scale_max: 1.25\nfit_fe_steps: %d\n", q ? 15 : 30);
    mesh2d(j, q);
  }
}

/* ---------- running a child ---------- */

/* Variables of an MPI launch or of the parent's singleton start: a child
 * that saw them would try to join the parent's MPI job. */
static int mpi_variable(const char *e)
{
  static const char *const pre[] = {"OMPI_",  "PMIX_",           "PMI_",
                                    "OPAL_",  "PRTE_",           "ORTE_",
                                    "HYDRA_", "MPI_LOCALRANKID", "MPI_LOCALNRANKS"};
  if (!strncmp(e, "OMPI_ALLOW_RUN_AS_ROOT", 22) || !strncmp(e, "OMPI_MCA_", 9)) return 0;
  for (size_t k = 0; k < sizeof pre / sizeof pre[0]; k++)
    if (!strncmp(e, pre[k], strlen(pre[k]))) return 1;
  return 0;
}

/* Write <root>/<id>.yaml: the rerun command, the actuator, the job's options. */
static dm_status write_yaml(const pp_run *r, const pp_job *j)
{
  char name[96];
  snprintf(name, sizeof name, "%s.yaml", j->id);
  dm_outfile f;
  dm_status st = dm_outfile_open(&f, r->root, name, 1);
  if (st) return st;
  fprintf(f.f,
          "# demorph paper, %s (%s): rerun in this folder with\n"
          "#   demorph %s %s%s-options_file %s.yaml -output_dir %s\n",
          j->figure, r->quick ? "quick" : "full", j->cmd, j->input, j->input[0] ? " " : "", j->id,
          j->id);
  /* the fit starts from 6 (the paper's value, 8, made the data) */
  fprintf(f.f, paper_actuator, strcmp(j->cmd, "fit-permittivity") ? 8.0 : 6.0);
  fputs(j->yaml, f.f);
  return dm_outfile_commit(&f);
}

/* Run `demorph CMD [input] -options_file ID.yaml -output_dir ID` in the
 * report's staging folder, its output in ID.log; the exit code. */
static int spawn(const pp_run *r, pp_job *j)
{
  char yaml[96], log[96];
  snprintf(yaml, sizeof yaml, "%s.yaml", j->id);
  snprintf(log, sizeof log, "%s.log", j->id);
  char *argv[8];
  int n = 0;
  argv[n++] = (char *)"demorph";
  argv[n++] = (char *)j->cmd;
  if (j->input[0]) argv[n++] = (char *)j->input;
  argv[n++] = (char *)"-options_file";
  argv[n++] = yaml;
  argv[n++] = (char *)"-output_dir";
  argv[n++] = (char *)j->id;
  argv[n] = NULL;
  size_t ne = 0;
  while (environ[ne]) ne++;
  char **env = malloc(sizeof(char *) * (ne + 1));
  if (!env) return 1;
  size_t m = 0;
  for (size_t k = 0; k < ne; k++)
    if (!mpi_variable(environ[k])) env[m++] = environ[k];
  env[m] = NULL;
  fflush(stdout), fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    free(env);
    return 1;
  }
  if (pid == 0) {
    /* child: only async-signal-safe calls until exec */
    if (chdir(r->root)) _exit(127);
    const int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(127);
    dup2(fd, 1), dup2(fd, 2), close(fd);
    execve("/proc/self/exe", argv, env);
    _exit(127);
  }
  free(env);
  int status = 0;
  struct rusage ru;
  memset(&ru, 0, sizeof ru);
  while (wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  /* CPU time: on a shared machine the wall time says little */
  j->cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/* ---------- reading the runs' files ---------- */

static const pp_job *find_job(const pp_run *r, const char *id)
{
  for (int k = 0; k < r->njob; k++)
    if (!strcmp(r->job[k].id, id)) return r->job[k].code == 0 ? &r->job[k] : NULL;
  return NULL;
}

/* root/a[/b] into buf; 1 if it does not fit (the file then counts as missing) */
static int join(char *buf, size_t n, const char *root, const char *a, const char *b)
{
  const int k = b ? snprintf(buf, n, "%s/%s/%s", root, a, b) : snprintf(buf, n, "%s/%s", root, a);
  return k < 0 || (size_t)k >= n;
}

/* "key: number" from a run's text file; NaN if absent */
static double read_key(const pp_run *r, const char *id, const char *file, const char *key)
{
  char path[PATH_MAX], line[1024];
  double v = NAN;
  FILE *f = join(path, sizeof path, r->root, id, file) ? NULL : fopen(path, "r");
  if (!f) return v;
  const size_t kl = strlen(key);
  while (fgets(line, sizeof line, f))
    if (!strncmp(line, key, kl) && line[kl] == ':') {
      char *end;
      const double x = strtod(line + kl + 1, &end);
      if (end != line + kl + 1) v = x;
      break;
    }
  fclose(f);
  return v;
}

/* the numbers of the line of a summary table that starts with "first " */
static int read_row(const pp_run *r, const char *id, const char *file, const char *first, double *v,
                    int max)
{
  char path[PATH_MAX], line[1024];
  FILE *f = join(path, sizeof path, r->root, id, file) ? NULL : fopen(path, "r");
  int n = 0;
  if (!f) return 0;
  const size_t fl = strlen(first);
  while (fgets(line, sizeof line, f))
    if (!strncmp(line, first, fl) && line[fl] == ' ') {
      char *p = line, *end;
      while (n < max) {
        const double x = strtod(p, &end);
        if (end == p) break;
        v[n++] = x, p = end;
      }
      break;
    }
  fclose(f);
  return n;
}

/* columns of a run's CSV (NULL name: skipped); the row count, 0 on failure */
static size_t read_cols(const pp_run *r, const char *id, const char *file, int nc,
                        const char *const names[], double **cols)
{
  char path[PATH_MAX];
  dm_csv t;
  for (int c = 0; c < nc; c++) cols[c] = NULL;
  if (join(path, sizeof path, r->root, id, file) || dm_csv_read(path, DM_CSV_ALLOW_NAN, &t))
    return 0;
  size_t n = t.nrow;
  for (int c = 0; c < nc && n; c++) {
    int col = -1;
    if (dm_csv_use(&t, names[c], &col) || col < 0 || !(cols[c] = malloc(sizeof(double) * n))) {
      n = 0;
      break;
    }
    for (size_t i = 0; i < n; i++) cols[c][i] = dm_csv_at(&t, i, col);
  }
  dm_csv_free(&t);
  if (!n)
    for (int c = 0; c < nc; c++) free(cols[c]), cols[c] = NULL;
  return n;
}

static double apex_at(const pp_run *r, const char *id, double volts)
{
  const char *names[2] = {"voltage_V", "apex_mm"};
  double *c[2];
  const size_t n = read_cols(r, id, "apex.csv", 2, names, c);
  double a = NAN;
  for (size_t i = 0; i < n; i++)
    if (fabs(c[0][i] - volts) < 1e-6) a = c[1][i];
  free(c[0]), free(c[1]);
  return a;
}

/* linear interpolation of (x, y) sorted in x at xq; NaN outside */
static double interp(size_t n, const double *x, const double *y, double xq)
{
  for (size_t i = 0; i + 1 < n; i++)
    if ((x[i] <= xq && xq <= x[i + 1]) || (x[i] >= xq && xq >= x[i + 1])) {
      const double d = x[i + 1] - x[i];
      return d == 0 ? y[i] : y[i] + (y[i + 1] - y[i]) * (xq - x[i]) / d;
    }
  return NAN;
}

/* ---------- paper.csv rows ---------- */

enum { NROW_MAX = 48 };
typedef struct {
  const char *figure, *quantity, *paper, *unit;
  double value;   /* NaN: not computed */
  char dev[96];   /* deviation, or whether a qualitative statement holds */
  char note[512]; /* explanation or link */
} pp_row;

typedef struct {
  pp_row row[NROW_MAX];
  int n;
} pp_rows;

static pp_row *add_row(pp_rows *t, const char *figure, const char *quantity, const char *paper,
                       const char *unit, double value)
{
  pp_row *w = &t->row[t->n++];
  memset(w, 0, sizeof *w);
  w->figure = figure, w->quantity = quantity, w->paper = paper, w->unit = unit, w->value = value;
  return w;
}

static void note(pp_row *w, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void note(pp_row *w, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(w->note, sizeof w->note, fmt, ap);
  va_end(ap);
}

/* relative deviation from a paper number */
static void dev_rel(pp_row *w, double paper)
{
  if (isfinite(w->value)) snprintf(w->dev, sizeof w->dev, "%+.1f %%", 100 * (w->value / paper - 1));
}
/* difference from a paper number (when the paper's value is 0) */
static void dev_abs(pp_row *w, double paper)
{
  if (isfinite(w->value))
    snprintf(w->dev, sizeof w->dev, "%+.3g%s%s", w->value - paper, strcmp(w->unit, "-") ? " " : "",
             strcmp(w->unit, "-") ? w->unit : "");
}
/* a qualitative statement: does demorph's number meet the criterion */
static void dev_check(pp_row *w, int holds, const char *criterion)
{
  if (isfinite(w->value))
    snprintf(w->dev, sizeof w->dev, "%s (criterion: %s)", holds ? "agrees" : "differs", criterion);
}

#define VAL "docs/validation.md"

static void rows_fig2(const pp_run *r, pp_rows *t)
{
  const int ok = find_job(r, "fig2_3d") != NULL, okk = find_job(r, "fig2_curvature") != NULL;
  pp_row *w = add_row(t, "2c", "apex at 3 kV, 3D model, 15 rings",
                      "about 8 (Sec. 4: 'as high as 8 mm' at 3 kV)", "mm",
                      ok ? apex_at(r, "fig2_3d", 3000) : NAN);
  dev_rel(w, 8.0);
  note(w,
       "3D model: embedded rings; within 1 %% of the 2D resolved rings (" VAL
       "#the-3d-model-simulate--dimension-3)%s",
       r->quick ? "; quick mesh" : "");
  const double rms = okk ? read_key(r, "fig2_curvature", "fit.txt", "cone_rms_mm") : NAN;
  const double hr = okk ? read_key(r, "fig2_curvature", "fit.txt", "height_range_mm") : NAN;
  w = add_row(t, "2c", "RMS distance of the height map from the fitted cone, % of the height",
              "a cone (equally spaced circular contour lines)", "%", 100 * rms / hr);
  dev_check(w, 100 * rms / hr < 5, "< 5 %");
  note(w, "`demorph curvature` cone fit; the rounded tip and the flat rim are the rest");
  /* Gaussian curvature: share within 3 mm of the apex (the highest node) of
   * the total over r < 13 mm (the rim's fold excluded) */
  double share = NAN;
  if (okk) {
    const char *names[4] = {"x_mm", "y_mm", "z_mm", "K_per_mm2"};
    double *c[4];
    const size_t n = read_cols(r, "fig2_curvature", "curvature.csv", 4, names, c);
    double cx = 0, cy = 0, ax = 0, ay = 0, zt = -INFINITY, in = 0, all = 0;
    for (size_t i = 0; i < n; i++) {
      cx += c[0][i] / (double)n, cy += c[1][i] / (double)n;
      if (c[2][i] > zt) zt = c[2][i], ax = c[0][i], ay = c[1][i];
    }
    for (size_t i = 0; i < n; i++) {
      if (!isfinite(c[3][i]) || hypot(c[0][i] - cx, c[1][i] - cy) > 13) continue;
      all += c[3][i];
      if (hypot(c[0][i] - ax, c[1][i] - ay) < 3) in += c[3][i];
    }
    if (n && all != 0) share = 100 * in / all;
    for (int k = 0; k < 4; k++) free(c[k]);
  }
  w = add_row(t, "2d", "share of the Gaussian curvature (r < 13 mm) within 3 mm of the apex",
              "large positive at the centre, negligible elsewhere (Fig. 2d)", "%", share);
  dev_check(w, share > 80, "> 80 %");
  note(w, "from curvature.csv of `demorph curvature` (2 mm window); the rest lies near the rim "
          "(r > 12 mm), where the sheet bends down to its support");
  const double gb = okk ? read_key(r, "fig2_curvature", "fit.txt", "gauss_bonnet_integral") : NAN;
  const double ge = okk ? read_key(r, "fig2_curvature", "fit.txt", "gauss_bonnet_expected") : NAN;
  w = add_row(t, "2d", "total Gaussian curvature of the disk (Gauss-Bonnet)",
              "a cone: 2 pi (1 - sin alpha) of its half-angle alpha", "-", gb);
  if (isfinite(gb) && isfinite(ge))
    snprintf(w->dev, sizeof w->dev, "%+.1f %% from the fitted cone's %.4f", 100 * (gb / ge - 1),
             ge);
  note(w, "gauss_bonnet_integral against gauss_bonnet_expected of fit.txt: the disk (r < 13.8 "
          "mm) takes in the bend towards the rim, which adds to the apex's share");
}

static void rows_fig3(const pp_run *r, pp_rows *t)
{
  const int ok = find_job(r, "fig3_rings") != NULL;
  const char *names[3] = {"value", "voltage_V", "apex_mm"};
  double *c[3];
  const size_t n = ok ? read_cols(r, "fig3_rings", "sweep.csv", 3, names, c) : 0;
  double a3[16] = {0}, a05[16] = {0};
  for (int k = 0; k < 16; k++) a3[k] = a05[k] = NAN;
  for (size_t i = 0; i < n; i++) {
    const int rc = (int)c[0][i];
    if (rc < 0 || rc > 15) continue;
    if (fabs(c[1][i] - 3000) < 1e-6) a3[rc] = c[2][i];
    if (fabs(c[1][i] - 500) < 1e-6) a05[rc] = c[2][i];
  }
  for (int k = 0; k < 3 && n; k++) free(c[k]);
  static const int rings[3] = {10, 5, 3};
  static const char *const q[3] = {"apex at 3 kV, 10 rings (1.5 mm apart), against 15 rings",
                                   "apex at 3 kV, 5 rings (3 mm apart), against 15 rings",
                                   "apex at 3 kV, 3 rings (5 mm apart), against 15 rings"};
  for (int k = 0; k < 3; k++) {
    pp_row *w = add_row(t, "3b-c", q[k], "0 (Sec. 4: 'no significant differences')", "%",
                        100 * (a3[rings[k]] / a3[15] - 1));
    dev_abs(w, 0);
    note(w,
         "wide gaps let the sheet grow in hoop between the rings (elastomer strip 3 mu t s against "
         "the ring's 3 mu A): " VAL "#ring-count-where-the-fe-and-the-paper-differ");
  }
  pp_row *w = add_row(t, "3c", "apex at 0.5 kV over apex at 3 kV, 15 rings",
                      "flat at low voltage, then rising (Fig. 3c caption)", "-", a05[15] / a3[15]);
  dev_check(w, a05[15] / a3[15] < 0.1, "< 0.1");
  note(w, "the flat start the closed-form cone does not have (its 0.5 kV apex is 0.35 x FE's 3 "
          "kV shape: " VAL "#the-papers-actuator-15-rings-0-3-kv)");
}

static void rows_fig4(const pp_run *r, pp_rows *t)
{
  const int ok = find_job(r, "fig4_15rings") != NULL, okc = find_job(r, "cone") != NULL;
  const double fe3 = ok ? apex_at(r, "fig4_15rings", 3000) : NAN;
  pp_row *w = add_row(t, "4c", "FE apex at 3 kV, 15 rings (1 mm apart)",
                      "about 8 (Sec. 4; Fig. 4c experiment)", "mm", fe3);
  dev_rel(w, 8.0);
  note(w, "the experiment's value; demorph's FE and mesh convergence: " VAL
          "#the-papers-actuator-15-rings-0-3-kv (15 rings set the 2D cells: the same mesh in "
          "both qualities)");
  /* Fig. 4a: spacings 2..5 mm against 1 mm */
  const char *pn[2] = {"r_mm", "z_mm"};
  double *p1[2];
  const size_t n1 = ok ? read_cols(r, "fig4_15rings", "profile_3000V.csv", 2, pn, p1) : 0;
  double worst = n1 ? 0 : NAN;
  static const char *const q[4] = {"apex at 3 kV, rings 2 mm apart, against 1 mm",
                                   "apex at 3 kV, rings 3 mm apart, against 1 mm",
                                   "apex at 3 kV, rings 4 mm apart, against 1 mm",
                                   "apex at 3 kV, rings 5 mm apart, against 1 mm"};
  for (int k = 0; k < 4; k++) {
    char id[64];
    snprintf(id, sizeof id, "fig4a_spacing_%dmm", spacings_mm[k]);
    const int oks = find_job(r, id) != NULL;
    const double a = oks ? apex_at(r, id, 3000) : NAN;
    w = add_row(t, "4a", q[k], "0 (Sec. 4: profiles independent of the spacing, FE and experiment)",
                "%", 100 * (a / fe3 - 1));
    dev_abs(w, 0);
    if (spacings_mm[k] == 4)
      note(w, "the last ring at 12 mm leaves 3 mm of electrode outside it, free to grow in every "
              "direction (the profile runs out past the rim); and the hoop growth between wide "
              "gaps as Fig. 3 (" VAL "#ring-count-where-the-fe-and-the-paper-differ)");
    else
      note(w, "as Fig. 3: the hoop growth between wide gaps (" VAL
              "#ring-count-where-the-fe-and-the-paper-differ)");
    double *p[2];
    const size_t np = oks && n1 ? read_cols(r, id, "profile_3000V.csv", 2, pn, p) : 0;
    if (!np) worst = NAN;
    for (size_t i = 0; i < np && isfinite(worst); i++) {
      const double z1 = interp(n1, p1[0], p1[1], p[0][i]);
      if (isfinite(z1)) worst = fmax(worst, fabs(p[1][i] - z1));
    }
    free(p[0]), free(p[1]);
  }
  w = add_row(t, "4a", "largest height difference of the 2-5 mm profiles from the 1 mm one at 3 kV",
              "0 (Sec. 4: one curve)", "mm", worst);
  dev_abs(w, 0);
  note(w, "the 5 mm spacing's lower apex; 1-3 mm agree within a few %% (" VAL
          "#ring-count-where-the-fe-and-the-paper-differ)");
  if (n1) free(p1[0]), free(p1[1]);
  /* closed form against FE (Fig. 4b-c) */
  static const double vq[3] = {1000, 2000, 3000};
  static const char *const qc[3] = {"closed-form apex at 1 kV against FE",
                                    "closed-form apex at 2 kV against FE",
                                    "closed-form apex at 3 kV against FE"};
  for (int k = 0; k < 3; k++) {
    const double fe = ok ? apex_at(r, "fig4_15rings", vq[k]) : NAN;
    const double cf = okc ? apex_at(r, "cone", vq[k]) : NAN;
    w = add_row(t, "4b-c", qc[k], "close agreement (Sec. 4: 'close agreement' of the models)", "%",
                100 * (cf / fe - 1));
    dev_check(w, fabs(cf / fe - 1) < 0.15, "within 15 %");
    note(w, "the closed form is linear in E^2 from 0 V; the FE sheet stays flat first, so the two "
            "meet only at high voltage (" VAL "#the-papers-actuator-15-rings-0-3-kv)");
  }
  double rms = NAN;
  if (ok && okc) {
    double *pc[2];
    const size_t nc = read_cols(r, "cone", "profile_3000V.csv", 2, pn, pc);
    double *pf[2];
    const size_t nf = nc ? read_cols(r, "fig4_15rings", "profile_3000V.csv", 2, pn, pf) : 0;
    double s = 0;
    size_t m = 0;
    for (size_t i = 0; i < nf; i++) {
      const double zc = interp(nc, pc[0], pc[1], pf[0][i]);
      if (isfinite(zc)) s += (zc - pf[1][i]) * (zc - pf[1][i]), m++;
    }
    if (m) rms = 100 * sqrt(s / (double)m) / fe3;
    if (nc) free(pc[0]), free(pc[1]);
    if (nf) free(pf[0]), free(pf[1]);
  }
  w = add_row(t, "4b", "RMS difference of the closed-form and FE profiles at 3 kV, % of the apex",
              "close agreement (Fig. 4b)", "%", rms);
  dev_check(w, rms < 10, "< 10 %");
  note(w, "the closed form is a sharp cone over the electrode; the FE rounds the tip and bends "
          "into the passive rim");
  /* Fig. 4d: strains on the section, 5 < r < 12 mm (deformed radius) */
  const char *sn[4] = {"r_mm", "radial", "hoop", "thickness"};
  double *sc[4];
  const size_t ns = ok ? read_cols(r, "fig4_15rings", "strain_section_3000V.csv", 4, sn, sc) : 0;
  double mean[3] = {NAN, NAN, NAN};
  if (ns) {
    double s[3] = {0, 0, 0};
    size_t m = 0;
    for (size_t i = 0; i < ns; i++)
      if (sc[0][i] > 5 && sc[0][i] < 12) {
        for (int k = 0; k < 3; k++) s[k] += sc[k + 1][i];
        m++;
      }
    for (int k = 0; k < 3 && m; k++) mean[k] = 100 * s[k] / (double)m;
    for (int k = 0; k < 4; k++) free(sc[k]);
  }
  w = add_row(t, "4d", "first principal (radial) strain at 3 kV, mean over r = 5..12 mm",
              "about +15 (Sec. 4)", "%", mean[0]);
  dev_rel(w, 15);
  note(w, "logarithmic strain over the section's samples (strain_section_3000V.csv)");
  w = add_row(t, "4d", "second principal (hoop) strain at 3 kV, mean over r = 5..12 mm",
              "about 0, negligible (Sec. 4)", "%", mean[1]);
  dev_abs(w, 0);
  note(w, "rings of finite stiffness 1 mm apart let the hoop strain reach a few %% (" VAL
          "#ring-count-where-the-fe-and-the-paper-differ, hoop column)");
  w = add_row(t, "4d", "third principal (thickness) strain at 3 kV, mean over r = 5..12 mm",
              "about -15 (Sec. 4)", "%", mean[2]);
  dev_rel(w, -15);
  note(w, "near incompressibility: thickness = -(radial + hoop) in log strain, so the hoop "
          "strain adds to it (" VAL "#the-papers-actuator-15-rings-0-3-kv)");
}

static void rows_fig5(const pp_run *r, pp_rows *t)
{
  const int ok = find_job(r, "fig5_forcemap") != NULL;
  double v[4] = {NAN, NAN, NAN, NAN};
  if (ok && read_row(r, "fig5_forcemap", "summary.txt", "2500", v, 4) < 4) v[2] = v[3] = NAN;
  pp_row *w = add_row(t, "5a-b", "largest FE force at 2.5 kV",
                      "above 0.5 (Sec. 4: 'half a Newton', measured)", "N", v[2]);
  dev_rel(w, 0.5);
  note(w, "the model neglects friction and electro-adhesion at the plates (Sec. 4); past a fold of "
          "the pressed equilibrium part of the map has no stable state: " VAL
          "#rigid-plate-contact-demorph-forcemap");
  w = add_row(t, "5b", "plate position of the largest FE force at 2.5 kV",
              "about 1, not at 0 (Sec. 4)", "mm", v[3]);
  dev_check(w, v[3] > 0.1, "maximum away from the flat position");
  note(w, "position = apex height the plate holds; on the map's grid%s",
       r->quick ? " (quick: 0.5 mm grid)" : "");
  const double cm = ok ? read_key(r, "fig5_forcemap", "summary.txt", "cone_max_force_N") : NAN;
  w = add_row(t, "5c", "largest closed-form force (0-2.5 kV)",
              "above the measured (Sec. 4: the cone assumed to stay a cone under load)", "N", cm);
  dev_check(w, cm > 0.5, "> 0.5 N");
  note(w, "docs/cone.md: the cone's force map; the FE sheet dimples under the plate instead");
}

static void rows_fig6(const pp_run *r, pp_rows *t)
{
  /* oblique: the highest node from the footprint's centre (the mean of the
   * height-map nodes: the solver pins the material centre) */
  double off = NAN;
  if (find_job(r, "fig6_oblique")) {
    const char *names[3] = {"x_mm", "y_mm", "z_mm"};
    double *c[3];
    const size_t n = read_cols(r, "fig6_oblique", "heightmap_2500V.csv", 3, names, c);
    double cx = 0, zt = -INFINITY, xt = 0;
    for (size_t i = 0; i < n; i++) {
      cx += c[0][i] / (double)n;
      if (c[2][i] > zt) zt = c[2][i], xt = c[0][i];
    }
    if (n) off = xt - cx;
    for (int k = 0; k < 3; k++) free(c[k]);
  }
  pp_row *w = add_row(t, "6 oblique", "highest point from the centre towards the dense rings (+x)",
                      "off-centre: an oblique circular cone (Sec. 4)", "mm", off);
  dev_check(w, off > 0.5, "> 0.5 mm towards +x");
  note(w, "the rings' vanishing point is at about 4.4 mm; the rings tilt, which puts the highest "
          "point at 2.6-2.8 mm (" VAL "#oblique-cone)");
  const double gb = find_job(r, "fig6_anticone_curvature")
                        ? read_key(r, "fig6_anticone_curvature", "fit.txt", "gauss_bonnet_integral")
                        : NAN;
  w = add_row(t, "6 anticone", "total Gaussian curvature of the disk (radial ribs on the top face)",
              "negative: a saddle-like anticone (Sec. 4)", "-", gb);
  dev_check(w, gb < 0, "< 0");
  note(w, "ribs on one face let the sheet curl along them: a wavy dome; ribs on both faces with "
          "the rim free give the two-fold saddle (next row): " VAL
          "#anticone-a-dome-with-the-ribs-on-one-face-a-wavy-anticone-with-them-on-both");
  const double gb2 =
      find_job(r, "fig6_anticone_both_curvature")
          ? read_key(r, "fig6_anticone_both_curvature", "fit.txt", "gauss_bonnet_integral")
          : NAN;
  w = add_row(t, "6 anticone",
              "total Gaussian curvature r < 10 mm, the ribs on both faces, rim free, the branch "
              "switched at the first bifurcation, 3 kV",
              "negative: a saddle-like anticone (Sec. 4)", "-", gb2);
  dev_check(w, gb2 < 0, "< 0");
  note(w, "the paper's two-fold saddle: the flat sheet's first bifurcation (m = 2), stable and "
          "the lowest state at 3 kV; the value is mesh-sensitive (-0.35 on this 3 mm mesh, -0.72 "
          "on 4 mm) because the curvature concentrates near the hub: " VAL
          "#the-free-rim-anticone-every-branch-below-3-kv-anticone_free-cli_test_anticone_switch");
  const double nm = find_job(r, "fig6_segments_curvature")
                        ? read_key(r, "fig6_segments_curvature", "fit.txt", "height_maxima")
                        : NAN;
  w = add_row(t, "6 segments", "local maxima of the height map (four sets of ring segments)",
              "4 lobes (Fig. 6, third column)", "-", nm);
  dev_abs(w, 4);
  note(w, "`demorph curvature` height_maxima (" VAL "#four-lobes)");
}

static void rows_fit(const pp_run *r, pp_rows *t)
{
  const double e = find_job(r, "fit_permittivity")
                       ? read_key(r, "fit_permittivity", "permittivity.txt", "permittivity")
                       : NAN;
  pp_row *w = add_row(t, "fit",
                      "relative permittivity fitted to the FE apex curve (from 6, FE "
                      "backend)",
                      "8 (Sec. 4: 'a value of 8 is used, as a fitting parameter')", "-", e);
  dev_rel(w, 8);
  note(w, "round trip: the Fig. 4 run (eps_r = 8) fitted back (docs/fit.md)");
}

/* ---------- figures drawn here ---------- */

/* Fig. 4a: the 3 kV profiles of the five spacings */
static dm_status fig4a_png(const pp_run *r, const char *dir)
{
  const char *pn[2] = {"r_mm", "z_mm"};
  double *p[5][2] = {{NULL}};
  dm_series s[5];
  char lab[5][32];
  int ns = 0;
  for (int k = 0; k < 5; k++) {
    char id[64];
    const int sp = k ? spacings_mm[k - 1] : 1;
    if (k)
      snprintf(id, sizeof id, "fig4a_spacing_%dmm", sp);
    else
      snprintf(id, sizeof id, "fig4_15rings");
    if (!find_job(r, id)) continue;
    const size_t n = read_cols(r, id, "profile_3000V.csv", 2, pn, p[ns]);
    if (!n) continue;
    snprintf(lab[ns], sizeof lab[ns], "rings %d mm apart", sp);
    s[ns] = (dm_series){(int)n, p[ns][0], p[ns][1], lab[ns], ns % 8, DM_LINE_SOLID};
    ns++;
  }
  dm_status st = ns ? dm_plot_xy(dir, "fig4a_profiles.png", "Fig. 4a: FE profiles at 3 kV",
                                 "r (mm)", "height above the rim (mm)", DM_LEGEND_TOP_RIGHT, ns, s)
                    : dm_error_set(DM_ERR_SOLVE, "no Fig. 4a run finished");
  for (int k = 0; k < ns; k++) free(p[k][0]), free(p[k][1]);
  return st;
}

/* Fig. 6 first row: the pattern (stiffener lines, electrode edge) */
static dm_status pattern_png(const char *dir, const char *name, const char *title, const char *path,
                             const dm_actuator *a)
{
  dm_pattern p;
  dm_pattern_init(&p);
  dm_status st = dm_pattern_read_yaml(path, a, &p);
  int nseg = 0;
  dm_segment *seg = NULL;
  if (!st) st = dm_pattern_segments(&p, 1e-3, &nseg, &seg);
  /* one series per curve: its chords' end points in order */
  dm_series *s = st ? NULL : calloc((size_t)p.n + 1, sizeof *s);
  double *xy = st ? NULL : malloc(sizeof(double) * 2 * ((size_t)nseg * 2 + 2 * 181));
  if (!st && (!s || !xy)) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  int ns = 0;
  size_t used = 0;
  for (int i = 0; !st && i < nseg;) {
    const int c = seg[i].curve;
    double *x = xy + used;
    int n = 0;
    x[n++] = 1e3 * seg[i].x0[0];
    for (; i < nseg && seg[i].curve == c; i++) x[n++] = 1e3 * seg[i].x1[0];
    double *y = x + n;
    int m = 0;
    for (int k = i - (n - 1); k < i; k++) {
      if (!m) y[m++] = 1e3 * seg[k].x0[1];
      y[m++] = 1e3 * seg[k].x1[1];
    }
    used += 2 * (size_t)n;
    const char *label = ns ? NULL : "stiffener line";
    s[ns] = (dm_series){n, x, y, label, 1, DM_LINE_SOLID};
    ns++;
  }
  if (!st) {
    double *cx = xy + used, *cy = cx + 181;
    for (int k = 0; k < 181; k++)
      cx[k] = 1e3 * a->electrode_radius * cos(2 * M_PI * k / 180.0),
      cy[k] = 1e3 * a->electrode_radius * sin(2 * M_PI * k / 180.0);
    s[ns] = (dm_series){181, cx, cy, "electrode edge", 0, DM_LINE_DASHED};
    ns++;
    st = dm_plot_xy_equal(dir, name, title, "x (mm)", "y (mm)", DM_LEGEND_TOP_LEFT, ns, s);
  }
  free(s), free(xy), free(seg);
  dm_pattern_free(&p);
  return st;
}

/* ---------- the report ---------- */

typedef struct {
  const char *figure, *caption;
  char path[160];
  int present;
} pp_fig;

static void b64(FILE *out, const unsigned char *d, size_t n)
{
  static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (size_t i = 0; i < n; i += 3) {
    const unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) |
                       (i + 2 < n ? d[i + 2] : 0);
    fputc(t[v >> 18 & 63], out), fputc(t[v >> 12 & 63], out);
    fputc(i + 1 < n ? t[v >> 6 & 63] : '=', out), fputc(i + 2 < n ? t[v & 63] : '=', out);
  }
}

static void html_text(FILE *f, const char *s)
{
  for (; *s; s++)
    if (*s == '<')
      fputs("&lt;", f);
    else if (*s == '>')
      fputs("&gt;", f);
    else if (*s == '&')
      fputs("&amp;", f);
    else
      fputc(*s, f);
}

static void csv_field(FILE *f, const char *s)
{
  dm_csv_put_field(f, s);
}

static void value_text(char *buf, size_t n, double v)
{
  if (isfinite(v))
    snprintf(buf, n, "%.6g", v);
  else
    snprintf(buf, n, "not computed");
}

static dm_status write_report(const pp_run *r, const char *dir, const pp_rows *t, pp_fig *figs,
                              int nfig, double wall)
{
  dm_outfile f;
  dm_status st = dm_outfile_open(&f, dir, "paper.csv", 1);
  if (st) return st;
  fprintf(f.f, "figure,quantity,paper_value,demorph_value,unit,deviation,note\n");
  for (int i = 0; i < t->n; i++) {
    const pp_row *w = &t->row[i];
    char v[32];
    value_text(v, sizeof v, w->value);
    csv_field(f.f, w->figure), fputc(',', f.f), csv_field(f.f, w->quantity), fputc(',', f.f);
    csv_field(f.f, w->paper), fputc(',', f.f), csv_field(f.f, v), fputc(',', f.f);
    csv_field(f.f, w->unit), fputc(',', f.f);
    csv_field(f.f, w->dev[0] ? w->dev : "not computed"), fputc(',', f.f);
    csv_field(f.f, w->note), fputc('\n', f.f);
  }
  if ((st = dm_outfile_commit(&f))) return st;

  /* report.md */
  if ((st = dm_outfile_open(&f, dir, "report.md", 1))) return st;
  fprintf(f.f,
          "# demorph reproduces the paper\n\n"
          "Hajiesmaili et al., voltage-driven morphing of multilayer dielectric-elastomer sheets "
          "with printed stiff rings. Quality `%s`, %.0f s of wall time. Every number is computed "
          "by this run from the runs in the sub-folders; each `<figure>.yaml` reruns its figure "
          "(`demorph <command> -options_file <figure>.yaml -output_dir <figure>`, the command in "
          "its first line; its console output is `<figure>.log`).\n\n",
          r->quick ? "quick" : "full", wall);
  fprintf(f.f, "## Runs\n\n| run | command | figure | exit | wall time (s) | CPU time (s) |\n"
               "|---|---|---|---|---|---|\n");
  for (int k = 0; k < r->njob; k++)
    fprintf(f.f, "| `%s` | %s | %s | %d | %.1f | %.1f |\n", r->job[k].id, r->job[k].cmd,
            r->job[k].figure, r->job[k].code, r->job[k].seconds, r->job[k].cpu);
  fprintf(f.f, "\n## The paper's statements against demorph (paper.csv)\n\n"
               "| figure | quantity | paper | demorph | unit | deviation | note |\n"
               "|---|---|---|---|---|---|---|\n");
  for (int i = 0; i < t->n; i++) {
    const pp_row *w = &t->row[i];
    char v[32];
    value_text(v, sizeof v, w->value);
    fprintf(f.f, "| %s | %s | %s | %s | %s | %s | %s |\n", w->figure, w->quantity, w->paper, v,
            w->unit, w->dev[0] ? w->dev : "not computed", w->note);
  }
  fprintf(f.f, "\n## Figures\n\n");
  for (int k = 0; k < nfig; k++)
    if (figs[k].present)
      fprintf(f.f, "**%s** %s\n\n![%s](%s)\n\n", figs[k].figure, figs[k].caption, figs[k].figure,
              figs[k].path);
    else
      fprintf(f.f, "**%s** %s: not produced (`%s` missing, see the run's log)\n\n", figs[k].figure,
              figs[k].caption, figs[k].path);
  if ((st = dm_outfile_commit(&f))) return st;

  /* report.html: the same, figures embedded (one file to take elsewhere) */
  if ((st = dm_outfile_open(&f, dir, "report.html", 1))) return st;
  fprintf(f.f, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
               "<title>demorph reproduces the paper</title>\n<style>body{font-family:sans-serif;"
               "max-width:1100px;margin:auto;padding:1em}table{border-collapse:collapse;"
               "font-size:90%%}td,th{border:1px solid #999;padding:3px 6px;vertical-align:top}"
               "figure{display:inline-block;margin:0.5em;vertical-align:top}"
               "img{max-width:520px;border:1px solid #ccc}</style>\n</head><body>\n"
               "<h1>demorph reproduces the paper</h1>\n<p>Quality <code>");
  fprintf(f.f,
          "%s</code>, %.0f s of wall time. Every number is computed by this run; each "
          "<code>&lt;figure&gt;.yaml</code> beside this file reruns its figure.</p>\n",
          r->quick ? "quick" : "full", wall);
  fprintf(f.f, "<h2>The paper's statements against demorph</h2>\n<table id=\"paper\">\n<tr>"
               "<th>figure</th><th>quantity</th><th>paper</th><th>demorph</th><th>unit</th>"
               "<th>deviation</th><th>note</th></tr>\n");
  for (int i = 0; i < t->n; i++) {
    const pp_row *w = &t->row[i];
    char v[32];
    value_text(v, sizeof v, w->value);
    const char *cells[7] = {
        w->figure, w->quantity, w->paper, v, w->unit, w->dev[0] ? w->dev : "not computed", w->note};
    fprintf(f.f, "<tr>");
    for (int c = 0; c < 7; c++)
      fprintf(f.f, "<td>"), html_text(f.f, cells[c]), fprintf(f.f, "</td>");
    fprintf(f.f, "</tr>\n");
  }
  fprintf(f.f, "</table>\n<h2>Figures</h2>\n");
  for (int k = 0; k < nfig && !st; k++) {
    fprintf(f.f, "<figure><figcaption><b>");
    html_text(f.f, figs[k].figure);
    fprintf(f.f, "</b> ");
    html_text(f.f, figs[k].caption);
    fprintf(f.f, "</figcaption>\n");
    char path[PATH_MAX];
    char *data = NULL;
    size_t n = 0;
    if (figs[k].present && !join(path, sizeof path, r->root, figs[k].path, NULL) &&
        !dm_input_slurp(path, 64u << 20, &data, &n)) {
      fprintf(f.f, "<img alt=\"%s\" src=\"data:image/png;base64,", figs[k].path);
      b64(f.f, (const unsigned char *)data, n);
      fprintf(f.f, "\">");
    } else
      fprintf(f.f, "<p>not produced: %s</p>", figs[k].path);
    free(data);
    fprintf(f.f, "</figure>\n");
  }
  /* the count of decoded images, for a browser check (tests/cli/test_paper.sh) */
  fprintf(f.f, "<script>window.addEventListener('load',function(){var im=document.images,ok=0;"
               "for(var i=0;i<im.length;i++)if(im[i].complete&&im[i].naturalWidth>0)ok++;"
               "document.body.setAttribute('data-images',im.length);"
               "document.body.setAttribute('data-images-decoded',ok);});</script>\n"
               "</body></html>\n");
  return dm_outfile_commit(&f);
}

static int file_exists(const char *root, const char *rel)
{
  char path[PATH_MAX];
  struct stat sb;
  return !join(path, sizeof path, root, rel, NULL) && !stat(path, &sb) && S_ISREG(sb.st_mode) &&
         sb.st_size > 0;
}

static int parse_figures(const char *s, int *groups)
{
  *groups = 0;
  char buf[DM_STR_MAX];
  snprintf(buf, sizeof buf, "%s", s);
  for (char *save = NULL, *w = strtok_r(buf, ", ", &save); w; w = strtok_r(NULL, ", ", &save)) {
    if (!strcmp(w, "all"))
      *groups |= G_ALL;
    else if (!strcmp(w, "2"))
      *groups |= G_2;
    else if (!strcmp(w, "3"))
      *groups |= G_3;
    else if (!strcmp(w, "4"))
      *groups |= G_4;
    else if (!strcmp(w, "5"))
      *groups |= G_5;
    else if (!strcmp(w, "6"))
      *groups |= G_6;
    else if (!strcmp(w, "fit"))
      *groups |= G_FIT;
    else
      return dm_error_set(DM_ERR_INPUT,
                          "option -paper_figures: '%s' is not one of 2,3,4,5,6,fit,all", w);
  }
  if (!*groups)
    return dm_error_set(DM_ERR_INPUT, "option -paper_figures: give at least one figure");
  return DM_OK;
}

static int run_paper(int npos, char **pos)
{
  const char *cmd = "paper";
  const double t0 = dm_cli_wtime();
  pp_opts o;
  dm_outopts out;
  memset(&o, 0, sizeof o);
  dm_status st = DM_OK;
  int groups = 0;
  PetscMPIInt size = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (npos) st = dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
  if (!st && size > 1)
    st = dm_error_set(DM_ERR_INPUT,
                      "run demorph paper as one process (its figures are serial "
                      "runs of this binary), not under mpiexec -n %d",
                      (int)size);
  if (!st) st = dm_options_read(&pp_options, &o);
  if (!st && strcmp(o.quality, "quick") && strcmp(o.quality, "full"))
    st = dm_error_set(DM_ERR_INPUT, "option -paper_quality: '%s' is not one of quick|full",
                      o.quality);
  if (!st) st = parse_figures(o.figures, &groups);
  char pat[4][PATH_MAX];
  for (int k = 0; k < 4 && !st && (groups & G_6); k++) {
    snprintf(pat[k], sizeof pat[k], "%s/%s.yaml", o.patterns[0] ? o.patterns : DEMORPH_EXAMPLES_DIR,
             fig6_designs[k]);
    if (access(pat[k], R_OK))
      st = dm_error_set(DM_ERR_INPUT,
                        "option -paper_patterns_dir: no readable %s.yaml in '%s' (the folder of "
                        "the Fig. 6 patterns, the source tree's examples/)",
                        fig6_designs[k], o.patterns[0] ? o.patterns : DEMORPH_EXAMPLES_DIR);
  }
  dm_actuator *a = st ? NULL : calloc(1, sizeof *a);
  if (!st && !a) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  if (!st) st = dm_actuator_from_options(a); /* the defaults: the paper's actuator */
  if (!st) st = dm_cli_read_output(cmd, &out);
  if (st) {
    free(a);
    return dm_cli_fail(cmd, st);
  }
  pp_run *r = calloc(1, sizeof *r);
  if (!r) {
    free(a);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  }
  r->quick = !strcmp(o.quality, "quick");
  snprintf(r->root, sizeof r->root, "%s", dm_run_dir(out.output_dir));
  plan(r, groups);

  /* the Fig. 6 patterns beside their YAML, so that the folder reruns alone */
  for (int k = 0; k < 4 && !st && (groups & G_6); k++) {
    char name[64], *text = NULL;
    size_t n = 0;
    snprintf(name, sizeof name, "fig6_%s_pattern.yaml", fig6_designs[k]);
    dm_outfile f;
    if (!(st = dm_input_slurp(pat[k], 1u << 20, &text, &n)) &&
        !(st = dm_outfile_open(&f, out.output_dir, name, 1))) {
      fwrite(text, 1, n, f.f);
      st = dm_outfile_commit(&f);
    }
    free(text);
  }
  int failed = 0;
  PetscPrintf(PETSC_COMM_WORLD, "paper: %d runs (%s), results in %s/\n", r->njob, o.quality,
              out.output_dir);
  for (int k = 0; k < r->njob && !st; k++) {
    pp_job *j = &r->job[k];
    /* a run whose input another run makes is skipped if that run failed */
    if (j->input[0]) {
      char dep[64];
      snprintf(dep, sizeof dep, "%.*s", (int)strcspn(j->input, "/"), j->input);
      if (!find_job(r, dep)) {
        PetscPrintf(PETSC_COMM_WORLD, "paper [%d/%d] %-26s skipped: %s did not finish\n", k + 1,
                    r->njob, j->id, dep);
        j->code = -1, failed = 1;
        continue;
      }
    }
    if ((st = write_yaml(r, j))) break;
    PetscPrintf(PETSC_COMM_WORLD, "paper [%d/%d] %-26s %-16s %s ...\n", k + 1, r->njob, j->id,
                j->cmd, j->figure);
    const double t1 = dm_cli_wtime();
    j->code = spawn(r, j);
    j->seconds = dm_cli_wtime() - t1;
    failed |= j->code != 0;
    PetscPrintf(PETSC_COMM_WORLD,
                "paper [%d/%d] %-26s %s in %.1f s (elapsed %.1f s; CPU %.1f s)%s\n", k + 1, r->njob,
                j->id, j->code ? "FAILED" : "done", j->seconds, dm_cli_wtime() - t0, j->cpu,
                j->code ? " (see its .log)" : "");
    fflush(stdout); /* progress as it happens, also into a file */
  }
  if (st) {
    free(a), free(r);
    return dm_cli_fail(cmd, st);
  }

  /* figures drawn here, then the list of every figure */
  pp_fig figs[40];
  int nfig = 0;
#define FIG(fg, cap, ...)                                                                          \
  do {                                                                                             \
    figs[nfig] = (pp_fig){fg, cap, "", 0};                                                         \
    snprintf(figs[nfig].path, sizeof figs[nfig].path, __VA_ARGS__);                                \
    nfig++;                                                                                        \
  } while (0)
  if (groups & G_2) {
    FIG("Fig. 2c", "15 rings at 3 kV (3D): height with contour lines",
        "fig2_3d/heightmap_3000V.png");
    FIG("Fig. 2d", "Gaussian curvature at 3 kV", "fig2_3d/curvature_3000V.png");
  }
  if (groups & G_3) {
    FIG("Fig. 3b", "profiles at 3 kV of 3, 5, 10 and 15 rings", "fig3_rings/sweep_profiles.png");
    FIG("Fig. 3c", "apex against voltage, 3, 5, 10 and 15 rings", "fig3_rings/sweep_apex.png");
  }
  if (groups & G_4) {
    fig4a_png(r, out.output_dir); /* a missing figure is reported below */
    FIG("Fig. 4a", "FE profiles at 3 kV, rings 1-5 mm apart", "fig4a_profiles.png");
    FIG("Fig. 4b", "profiles at 1, 2, 3 kV: FE and closed form", "fig4_15rings/profiles.png");
    FIG("Fig. 4c", "apex against voltage: FE and closed form", "fig4_15rings/apex.png");
    FIG("Fig. 4d", "radial, hoop and thickness strains on the deformed section at 3 kV",
        "fig4_15rings/strain_section_3000V.png");
  }
  if (groups & G_5) {
    FIG("Fig. 5b-c", "force maps: FE beside the closed form", "fig5_forcemap/forcemap.png");
    FIG("Fig. 5b-c", "force against plate position per voltage", "fig5_forcemap/force_curves.png");
  }
  if (groups & G_6)
    for (int k = 0; k < 3; k++) {
      static const char *const cap[3] = {"oblique rings", "radial stiffeners",
                                         "four sets of ring segments"};
      char name[64], title[96];
      snprintf(name, sizeof name, "fig6_%s_pattern.png", fig6_designs[k]);
      snprintf(title, sizeof title, "Fig. 6: %s", cap[k]);
      pattern_png(out.output_dir, name, title, pat[k], a);
      FIG("Fig. 6", cap[k], "%s", name);
      FIG("Fig. 6", "height at 2.5 kV", "fig6_%s/heightmap_2500V.png", fig6_designs[k]);
      FIG("Fig. 6", "Gaussian curvature at 2.5 kV", "fig6_%s/curvature_2500V.png", fig6_designs[k]);
    }
  if (groups & G_6) {
    pattern_png(out.output_dir, "fig6_anticone_both_pattern.png",
                "Fig. 6: radial ribs on both faces", pat[3], a);
    FIG("Fig. 6", "radial ribs on both faces (demorph's anticone)",
        "fig6_anticone_both_pattern.png");
    FIG("Fig. 6", "height at 3 kV, ribs on both faces, rim free: the two-fold saddle",
        "fig6_anticone_both/branch1_heightmap_3000V.png");
    FIG("Fig. 6", "Gaussian curvature at 3 kV, ribs on both faces, rim free",
        "fig6_anticone_both/branch1_curvature_3000V.png");
  }
  if (groups & G_FIT)
    FIG("Permittivity fit",
        "the Fig. 4 FE apex curve (as the measured data) and the fitted FE model",
        "fit_permittivity/fit_apex.png");
#undef FIG
  int missing = 0;
  for (int k = 0; k < nfig; k++) missing += !(figs[k].present = file_exists(r->root, figs[k].path));

  pp_rows *t = calloc(1, sizeof *t);
  if (!t) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  if (!st) {
    if (groups & G_2) rows_fig2(r, t);
    if (groups & G_3) rows_fig3(r, t);
    if (groups & G_4) rows_fig4(r, t);
    if (groups & G_5) rows_fig5(r, t);
    if (groups & G_6) rows_fig6(r, t);
    if (groups & G_FIT) rows_fit(r, t);
    st = write_report(r, out.output_dir, t, figs, nfig, dm_cli_wtime() - t0);
  }
  int blank = 0;
  for (int i = 0; t && i < t->n; i++) blank += !isfinite(t->row[i].value) || !t->row[i].dev[0];
  dm_summary s;
  if (!st && !(st = dm_summary_begin(&s, out.output_dir, cmd, "the paper's figures"))) {
    fprintf(s.f, "paper_quality: %s\npaper_figures: %s\n", o.quality, o.figures);
    dm_summary_section(&s, "result");
    fprintf(s.f,
            "runs: %d\nruns_failed: %d\nfigures: %d\nfigures_missing: %d\nrows: %d\n"
            "rows_not_computed: %d\n",
            r->njob, failed, nfig, missing, t->n, blank);
    double cpu = 0;
    for (int k = 0; k < r->njob; k++) cpu += r->job[k].cpu;
    fprintf(s.f, "cpu_time_s: %.1f\n# run command exit_code wall_s cpu_s\n", cpu);
    for (int k = 0; k < r->njob; k++)
      fprintf(s.f, "%s %s %d %.1f %.1f\n", r->job[k].id, r->job[k].cmd, r->job[k].code,
              r->job[k].seconds, r->job[k].cpu);
    const char *files[] = {"report.md", "report.html", "paper.csv"};
    st = dm_summary_end(&s, 3, files, failed || missing || blank,
                        failed ? "a run failed (its .log)" : "figures or rows missing",
                        dm_cli_wtime() - t0);
  }
  int code = 0;
  if (st)
    code = dm_cli_fail(cmd, st);
  else {
    printf("paper: %d runs (%d failed), %d figures (%d missing), %d rows of paper.csv (%d not "
           "computed) in %.1f s\nresults in %s/ (report.md, report.html, paper.csv, summary.txt)\n",
           r->njob, failed, nfig, missing, t->n, blank, dm_cli_wtime() - t0, out.output_dir);
    if (failed || missing || blank) {
      dm_error_set(DM_ERR_SOLVE, "the report is incomplete (see summary.txt and the runs' logs)");
      code = dm_cli_fail(cmd, DM_ERR_SOLVE);
    }
  }
  free(t), free(r), free(a);
  return code;
}

const dm_command dm_cmd_paper = {
    "paper", "regenerate the paper's figures: report.md, report.html, paper.csv", NULL, pp_groups,
    run_paper};
