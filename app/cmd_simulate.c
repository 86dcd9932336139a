/* demorph simulate: the axisymmetric coupled FE model, continuation in voltage. */
#include "cli.h"
#include "compare.h"
#include "demorph/actuator.h"
#include "demorph/bifurcation.h"
#include "demorph/blas.h"
#include "demorph/cone.h"
#include "demorph/field.h"
#include "demorph/output.h"
#include "demorph/path_log.h"
#include "demorph/plot.h"
#include "demorph/scan.h"
#include "demorph/simulate.h"
#include "demorph/solve.h"
#include "demorph/stiffeners.h"
#include "demorph/summary.h"
#include "demorph/vtu.h"

#include <math.h>
#include <petscsnes.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  double min_step;
  int pseudo_steps;
  int profile_every;
  char continuation[DM_STR_MAX], control[DM_STR_MAX], predictor[DM_STR_MAX], cswitch[DM_STR_MAX];
  double reuse_rate, arc_step, arc_max_step, charge_max;
  int arc_max_steps, charge_steps, bisections, locate_modes, arc_target_its;
  char vtu_format[DM_STR_MAX];
} sim_opts;

#define OFF(f) offsetof(sim_opts, f)
static const dm_optspec sim_specs[] = {
    {"continuation_min_step", DM_OPT_REAL, OFF(min_step), "0.5", "V", NULL,
     "smallest voltage step before a failed step is given up"},
    {"continuation_pseudo_steps", DM_OPT_INT, OFF(pseudo_steps), "100", "-", NULL,
     "most pseudo-transient damped solves to pass a limit point (0: no damping)"},
    {"continuation", DM_OPT_STRING, OFF(continuation), "voltage", "-", "voltage|arclength",
     "voltage steps landing on the requested voltages, or pseudo-arclength in (u, V) through "
     "limit points (path.csv)"},
    {"control", DM_OPT_STRING, OFF(control), "voltage", "-", "voltage|charge",
     "prescribe the electrode voltage, or the total electrode charge (-charge_max): the voltage "
     "is then an unknown"},
    {"continuation_predictor", DM_OPT_STRING, OFF(predictor), "quadratic", "-",
     "quadratic|tangent|secant|none",
     "start of each voltage step's Newton: second-order Taylor (K du/dV = -dR/dV and d2u/dV2), "
     "the tangent alone, or the secant"},
    {"continuation_reuse_rate", DM_OPT_REAL, OFF(reuse_rate), "0.7", "-", NULL,
     "modified Newton: from a step's third iterate on, keep the factorisation after a Newton "
     "step that cut the residual to this fraction, and while chord steps cut it 4x (0: "
     "refactorise every iteration)"},
    {"arclength_step", DM_OPT_REAL, OFF(arc_step), "0", "-", NULL,
     "first arclength step (nondimensional; 0: the voltage step over t0 sqrt(mu/eps))"},
    {"arclength_max_step", DM_OPT_REAL, OFF(arc_max_step), "0", "-", NULL,
     "largest arclength step (0: 50 x the first)"},
    {"arclength_target_iterations", DM_OPT_INT, OFF(arc_target_its), "4", "-", NULL,
     "Newton iterations per arclength step the step length aims at (fewer: the step grows, "
     "more: it shrinks; a buckled branch whose corrector needs 4 keeps its step at 4)"},
    {"arclength_max_steps", DM_OPT_INT, OFF(arc_max_steps), "400", "-", NULL,
     "most accepted steps of a path (arclength or charge control)"},
    {"charge_max", DM_OPT_REAL, OFF(charge_max), "0", "C", NULL,
     "final total charge of the high-voltage electrodes (-control charge)"},
    {"charge_steps", DM_OPT_INT, OFF(charge_steps), "30", "-", NULL,
     "charge steps (-control charge): the largest step is charge_max / charge_steps"},
    {"path_bisections", DM_OPT_INT, OFF(bisections), "8", "-", NULL,
     "locate each change of stability on a path (0: no location; the location takes at most 10 "
     "factorisations, docs/bifurcation.md)"},
    {"path_locate_modes", DM_OPT_INT, OFF(locate_modes), "2", "-", NULL,
     "locate a change of the unstable-mode count also while both counts are at most this (a "
     "change of stability is always located; higher counts of a compressed membrane are "
     "mesh-limited wrinkles)"},
    /* not a closed set (N is any point's number): checked after parsing */
    {"continuation_switch", DM_OPT_STRING, OFF(cswitch), "none", "-", NULL,
     "auto|all|N|none; -continuation arclength: after the path, follow the branch bifurcating at "
     "the first "
     "located bifurcation (auto), at every located bifurcation of the path (all), or at the "
     "N-th critical point, on both sides (branches 2k - 1, 2k for the k-th point switched at)"},
};
static const dm_optgroup sim_options = {"Continuation", sim_specs,
                                        sizeof sim_specs / sizeof sim_specs[0]};
static const dm_optspec vtu_specs[] = {
    {"vtu_format", DM_OPT_STRING, OFF(vtu_format), "auto", "-", "auto|ascii|binary|zlib",
     "solution_*V.vtu of the 2D coupled model: ASCII, appended raw binary, or binary zlib-"
     "compressed; auto: ASCII up to 20 000 points, binary above (3D and the prescribed field: "
     "PETSc's appended binary, displacement only)"},
};
static const dm_optgroup vtu_options = {"VTU output", vtu_specs,
                                        sizeof vtu_specs / sizeof vtu_specs[0]};
static int vtu_format_code(const char *s)
{
  return !strcmp(s, "ascii")    ? DM_VTU_ASCII
         : !strcmp(s, "binary") ? DM_VTU_BINARY
         : !strcmp(s, "zlib")   ? DM_VTU_ZLIB
                                : DM_VTU_AUTO;
}
static const dm_optgroup *const sim_groups[] = {&dm_actuator_options,
                                                &dm_stiffener_options,
                                                &dm_voltage_options,
                                                &dm_mesh_options,
                                                &dm_model3d_options,
                                                &sim_options,
                                                &dm_compare_options,
                                                &dm_breakdown_options,
                                                &vtu_options,
                                                &dm_output_options,
                                                NULL};

/* at most this many critical points are switched at (-continuation_switch all) */
enum { DM_SWITCH_MAX = 8, DM_MAX_CRITICAL_SHAPES = 64 };
/* circles (mm, about the footprint's centre) on which a branch's waves are
 * measured, and the radius of the disk whose total curvature is given */
static const double SHAPE_RADII[2] = {8.0, 12.0};
#define SHAPE_TOTAL_R 10.0

/* files a run lists: per reported voltage (at most DM_LIST_MAX) a profile, a
 * strain or height-map table, a VTU, and in 3D two PNGs */
enum { NWRITTEN = 8 * DM_LIST_MAX };

typedef struct {
  dm_sim sim;
  dm_cone cone;
  dm_outopts out;
  int nrows, cap;
  double *V, *apex, *capex;
  int *its;
  double t0;
  int nprof;
  double pv[DM_LIST_MAX];
  int pn[DM_LIST_MAX];
  double *pr[DM_LIST_MAX], *pz[DM_LIST_MAX];
  int sn;
  double *sr, *se, sv;  /* strains at the last reported voltage */
  double *smap, sw, sh; /* strain maps of the cross-section then (3 planes) */
  char written[NWRITTEN][128];
  int nwritten;
  char pattern[256]; /* 3D: the stiffener file's name ("" for the rings) */
  /* 3D: the pattern's pieces on the top face at their printed positions
   * (mirror images of a symmetric model included), as polylines (m), and
   * where each starts: drawn over the height and curvature maps */
  double *ovl;
  unsigned char *ovl_brk;
  int novl;
  int quiet; /* path mode prints its own progress line */
  /* path.csv rows (every accepted state and critical point) */
  dm_path_log path;
  int branch;   /* the branch being traced (0: from rest) */
  int nphi;     /* potential unknowns (negative eigenvalues of a stable state) */
  int sw_want;  /* the critical point to switch at (-1 auto, -2 all bifurcations) */
  int sw_found; /* the points stored to switch at */
  int ncritical;
  int bend[2 * DM_SWITCH_MAX + 1];              /* branch b: traced to the end of its range */
  Vec sw_u[DM_SWITCH_MAX], sw_z[DM_SWITCH_MAX]; /* their states and null vectors */
  double sw_load[DM_SWITCH_MAX];                /* their nondimensional loads */
  int sw_crit[DM_SWITCH_MAX];                   /* their numbers among the critical points */
  /* 3D: the shape at each branch's end (0 the path from rest): waves on
   * the circles SHAPE_RADII, the total curvature of r < SHAPE_TOTAL_R */
  int nshape[2 * DM_SWITCH_MAX + 1];
  dm_circle_waves waves[2 * DM_SWITCH_MAX + 1][2];
  dm_sheet_shape shape[2 * DM_SWITCH_MAX + 1];
  /* the same of the critical points' modes (the sheet displaced by the
   * mode, scaled to a largest entry of one thickness) */
  int nmshape[DM_MAX_CRITICAL_SHAPES];
  dm_circle_waves mwaves[DM_MAX_CRITICAL_SHAPES][2];
  dm_sheet_shape mshape[DM_MAX_CRITICAL_SHAPES];
  double mvolt[DM_MAX_CRITICAL_SHAPES];
  int mbranch[DM_MAX_CRITICAL_SHAPES];
  double *pemax; /* the largest true field of each path row (V/m) */
  int pecap;
  double qscale; /* C per nondimensional charge */
  /* 3D: apex position per step (m) */
  double *ax, *ay;
  double *en; /* 3D: the whole sheet's electric enthalpy per row, J */
  int nvtu;   /* VTU files so far, for solution.pvd */
  char vtu[DM_LIST_MAX][128];
  double vtuv[DM_LIST_MAX];
  dm_compare cmp; /* measured data for the figures */
  /* the true field: per apex row its maximum and margin, the run's track,
   * the last reported state's report */
  dm_breakdown_opts bd;
  double *emax, *emargin;
  dm_breakdown_track track;
  dm_field_report field;
  int nfield;
} run_ctx;

static PetscErrorCode set_voltage(void *ctx, PetscReal v)
{
  run_ctx *r = ctx;
  return DemorphSimSetVoltage(&r->sim, v);
}

/* <prefix>_<V>V.csv: r in mm, then k columns of v (stride k) times scale. */
static dm_status write_table(run_ctx *r, const char *prefix, double volts, const char *header,
                             PetscInt n, const PetscReal *rr, const PetscReal *v, int k,
                             double scale)
{
  char name[128];
  dm_outfile o;
  snprintf(name, sizeof name, "%s_%gV.csv", prefix, volts);
  dm_status st = dm_outfile_open(&o, r->out.output_dir, name, 1);
  if (st) return st;
  fprintf(o.f, "%s\n", header);
  for (PetscInt i = 0; i < n; i++) {
    fprintf(o.f, "%.8g", 1e3 * rr[i]);
    for (int j = 0; j < k; j++) fprintf(o.f, ",%.8g", scale * v[k * i + j]);
    fprintf(o.f, "\n");
  }
  st = dm_outfile_commit(&o);
  if (!st && r->nwritten < NWRITTEN) snprintf(r->written[r->nwritten++], 128, "%s", name);
  return st;
}

/* strain map samples over the section (edges included): radial (about 50 um
 * apart, 4 across a ring; what a 1000-pixel figure shows), through the stack */
enum { MAP_NX = 300, MAP_NY = 37 };

/* strain_section_<V>V.csv: the section's samples where they went (the
 * planes of DemorphSimStrainMap), and with plots its figure at true scale,
 * like the paper's Fig. 4d (rank 0) */
static dm_status write_section(run_ctx *r, double volts, const PetscReal *maps, double w, double h)
{
  const size_t N = (size_t)MAP_NX * MAP_NY;
  char name[128];
  dm_outfile o;
  snprintf(name, sizeof name, "strain_section_%gV.csv", volts);
  dm_status st = dm_outfile_open(&o, r->out.output_dir, name, 1);
  if (st) return st;
  fprintf(o.f, "R_mm,Z_mm,r_mm,z_mm,radial,hoop,thickness\n");
  for (int i = 0; i < MAP_NX; i++)
    for (int j = 0; j < MAP_NY; j++) {
      const size_t k = (size_t)i * MAP_NY + j;
      fprintf(o.f, "%.6f,%.6f,%.8g,%.8g,%.8g,%.8g,%.8g\n", 1e3 * w * i / (MAP_NX - 1),
              1e3 * h * j / (MAP_NY - 1), 1e3 * maps[3 * N + k], 1e3 * maps[4 * N + k], maps[k],
              maps[N + k], maps[2 * N + k]);
    }
  st = dm_outfile_commit(&o);
  if (st) return st;
  if (r->nwritten < 64) snprintf(r->written[r->nwritten++], 128, "%s", name);
  if (!r->out.plots) return DM_OK;
  double *p = malloc(sizeof(double) * 5 * N);
  if (!p) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (size_t k = 0; k < 3 * N; k++) p[k] = 100 * maps[k];
  for (size_t k = 3 * N; k < 5 * N; k++) p[k] = 1e3 * maps[k];
  char t0[128];
  snprintf(t0, sizeof t0, "Radial log strain, deformed section at %g kV", 1e-3 * volts);
  const char *titles[3] = {t0, "Hoop log strain", "Thickness log strain"};
  const char *zl[3] = {"%", "%", "%"};
  const double *z3[3] = {p, p + N, p + 2 * N};
  snprintf(name, sizeof name, "strain_section_%gV.png", volts);
  st = dm_plot_sections(r->out.output_dir, name, 3, titles, "r (mm)", "height (mm)", zl, MAP_NX,
                        MAP_NY, p + 3 * N, p + 4 * N, z3, NULL);
  free(p);
  if (!st && r->nwritten < 64) snprintf(r->written[r->nwritten++], 128, "%s", name);
  return st;
}

enum { HMAP_STEP_UM = 250 }; /* height-map grid spacing */

/* 3D at a reported voltage (rank 0): heightmap_<V>V.csv (x_mm,y_mm,z_mm on a
 * regular grid of the deformed top surface, z positive in the direction the
 * sheet bends), and with plots the height map with contours and its
 * Gaussian curvature (curvature module, 1.5 mm window) as PNGs. */
/* The pattern's pieces as polylines for the maps: each piece cut into
 * steps of at most 0.25 mm (so that the pieces bend with the sheet), in
 * every mirror image of the modelled part. Without memory: no overlay. */
static void pattern_overlay(run_ctx *r, int nseg, const dm_segment *seg)
{
  const int nimg = r->sim.quadrants == 1 ? 4 : r->sim.quadrants == 2 ? 2 : 1;
  const double step = 0.25e-3;
  size_t np = 0;
  for (int i = 0; i < nseg; i++)
    np += 2 + (size_t)(hypot(seg[i].x1[0] - seg[i].x0[0], seg[i].x1[1] - seg[i].x0[1]) / step);
  np *= (size_t)nimg;
  if (!np || np > 4000000) return;
  r->ovl = malloc(sizeof(double) * 2 * np), r->ovl_brk = calloc(np, 1);
  if (!r->ovl || !r->ovl_brk) {
    free(r->ovl), free(r->ovl_brk), r->ovl = NULL, r->ovl_brk = NULL;
    return;
  }
  int k = 0;
  for (int img = 0; img < nimg; img++) {
    const double mx = nimg == 4 && (img & 1) ? -1 : 1, my = img >= (nimg == 4 ? 2 : 1) ? -1 : 1;
    for (int i = 0; i < nseg; i++) {
      const double dx = seg[i].x1[0] - seg[i].x0[0], dy = seg[i].x1[1] - seg[i].x0[1];
      const int m = 1 + (int)(hypot(dx, dy) / step);
      for (int j = 0; j <= m; j++) {
        r->ovl_brk[k] = j == 0;
        r->ovl[2 * k] = mx * (seg[i].x0[0] + dx * j / m);
        r->ovl[2 * k + 1] = my * (seg[i].x0[1] + dy * j / m);
        k++;
      }
    }
  }
  r->novl = k;
}

static dm_status write_heightmap(run_ctx *r, const char *prefix, double volts, PetscInt n,
                                 const PetscReal *xyz, double sign, const double *dov)
{
  dm_grid g = {0};
  double *x = calloc((size_t)(3 * (n + 1)), sizeof(double));
  if (!x) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  double *y = x + n, *z = y + n;
  for (PetscInt i = 0; i < n; i++)
    x[i] = 1e3 * xyz[3 * i], y[i] = 1e3 * xyz[3 * i + 1], z[i] = 1e3 * sign * xyz[3 * i + 2];
  dm_status st = dm_grid_from_points((size_t)n, x, y, z, 1e-3 * HMAP_STEP_UM, &g, NULL);
  /* nodes beyond the deformed outline stay empty */
  double rmax = 0;
  for (PetscInt i = 0; i < n; i++) rmax = fmax(rmax, hypot(x[i], y[i]));
  free(x);
  for (int j = 0; !st && j < g.ny; j++)
    for (int i = 0; i < g.nx; i++)
      if (hypot(g.x0 + i * g.h, g.y0 + j * g.h) > rmax) g.z[j * g.nx + i] = NAN;
  char name[128];
  dm_outfile o;
  snprintf(name, sizeof name, "%sheightmap_%gV.csv", prefix, volts);
  if (!st && !(st = dm_outfile_open(&o, r->out.output_dir, name, 1))) {
    fprintf(o.f, "x_mm,y_mm,z_mm\n");
    for (int j = 0; j < g.ny; j++)
      for (int i = 0; i < g.nx; i++)
        if (!isnan(g.z[j * g.nx + i]))
          fprintf(o.f, "%.6f,%.6f,%.6f\n", g.x0 + i * g.h, g.y0 + j * g.h, g.z[j * g.nx + i]);
    st = dm_outfile_commit(&o);
    if (!st && r->nwritten < NWRITTEN) snprintf(r->written[r->nwritten++], 128, "%s", name);
  }
  if (!st && r->out.plots) {
    const size_t N = (size_t)g.nx * g.ny;
    double *K = malloc(sizeof(double) * N), *t = malloc(sizeof(double) * N);
    dm_curvature_out co = {0};
    co.K = K;
    if (!K || !t)
      st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    else
      st = dm_curvature(&g, 1.5, &co);
    const double xmin = g.x0, xmax = g.x0 + (g.nx - 1) * g.h, ymin = g.y0,
                 ymax = g.y0 + (g.ny - 1) * g.h;
    /* K colour range symmetric and robust: the apex concentrates curvature */
    const dm_mapopts hz = {NAN, NAN, 1, 1}, kz = st ? hz : dm_map_robust_range(N, K, 1, 0);
    char title[320], png[128];
    for (int pass = 0; !st && pass < 2; pass++) {
      const double *src = pass ? K : g.z;
      for (int i = 0; i < g.nx; i++)
        for (int j = 0; j < g.ny; j++) t[i * g.ny + j] = src[j * g.nx + i];
      snprintf(title, sizeof title, "%s%s, %g kV%s%s", pass ? "Gaussian curvature" : "Height",
               prefix[0] ? " (switched branch)" : "", 1e-3 * volts, r->pattern[0] ? ", " : "",
               r->pattern);
      snprintf(png, sizeof png, pass ? "%scurvature_%gV.png" : "%sheightmap_%gV.png", prefix,
               volts);
      st = dm_plot_map_overlay(r->out.output_dir, png, title, "x (mm)", "y (mm)",
                               pass ? "K (1/mm#u2#d)" : "z (mm)", g.nx, g.ny, xmin, xmax, ymin,
                               ymax, t, pass ? &kz : &hz, dov ? r->novl : 0, dov, r->ovl_brk);
      /* the summary and the console list what was written, these included */
      if (!st && r->nwritten < NWRITTEN) snprintf(r->written[r->nwritten++], 128, "%s", png);
    }
    free(K), free(t);
  }
  dm_grid_free(&g);
  return st;
}

/* -log_view stages of a run, so that its breakdown shows the serial parts
 * (mesh, distribution, outputs) apart from the solve: registered once per
 * process (a sweep runs several simulations) */
enum { STAGE_SETUP, STAGE_SOLVE, STAGE_OUTPUT };
static PetscLogStage stage_id(int which)
{
  static PetscLogStage id[3];
  static int registered = 0;
  if (!registered) {
    PetscLogStageRegister("Demorph set-up", &id[STAGE_SETUP]);
    PetscLogStageRegister("Demorph solve", &id[STAGE_SOLVE]);
    PetscLogStageRegister("Demorph outputs", &id[STAGE_OUTPUT]);
    registered = 1;
  }
  return id[which];
}

/* the pattern where the sheet carried it: each printed point moved with
 * the top face (white lines over the maps); NULL without plots or pattern */
static PetscErrorCode deformed_overlay(run_ctx *r, double **dov)
{
  PetscFunctionBeginUser;
  *dov = NULL;
  if (r->out.plots && r->novl) {
    PetscInt nr = 0;
    PetscReal *xr = NULL, *ref = NULL;
    PetscCall(DemorphSimTopPointsRef(&r->sim, &nr, &xr, &ref));
    if (xr && ref && (*dov = malloc(sizeof(double) * 2 * (size_t)r->novl))) {
      dm_deformed_positions((size_t)nr, ref, xr, (size_t)r->novl, r->ovl, *dov);
      for (int i = 0; i < 2 * r->novl; i++) (*dov)[i] *= 1e3;
    }
    if (xr) PetscCall(PetscFree(xr));
    if (ref) PetscCall(PetscFree(ref));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode accept_outputs(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  run_ctx *r = ctx;
  PetscInt n;
  PetscReal *rr, *zz, apex;
  PetscFunctionBeginUser;
  PetscCall(DemorphSimTopSurface(&r->sim, &n, &rr, &zz, &apex));
  PetscInt n3 = 0;
  PetscReal *xyz = NULL, ap3[3] = {0, 0, 0};
  double *dov = NULL; /* the pattern on the deformed sheet, mm */
  int report = 0;
  for (int k = 0; k < r->sim.act.voltage_report.n; k++)
    report |= fabs(r->sim.act.voltage_report.v[k] - v) < 1e-9 * (1 + v);
  if (r->sim.dim == 3) {
    /* the apex is the highest point, wherever it is; the dense sampling of
     * the top face only for the height maps */
    if (report) {
      PetscCall(DemorphSimTopPoints(&r->sim, &n3, &xyz, ap3));
      PetscCall(deformed_overlay(r, &dov));
    } else
      PetscCall(DemorphSimApexPoint(&r->sim, ap3));
    apex = fabs(ap3[2]); /* positive in the direction the sheet bends */
  }
  if (r->nrows == r->cap) {
    r->cap = r->cap ? 2 * r->cap : 256;
    r->ax = realloc(r->ax, sizeof(double) * r->cap),
    r->ay = realloc(r->ay, sizeof(double) * r->cap);
    r->en = realloc(r->en, sizeof(double) * r->cap);
    r->V = realloc(r->V, sizeof(double) * r->cap),
    r->apex = realloc(r->apex, sizeof(double) * r->cap);
    r->capex = realloc(r->capex, sizeof(double) * r->cap),
    r->its = realloc(r->its, sizeof(int) * r->cap);
    r->emax = realloc(r->emax, sizeof(double) * r->cap);
    r->emargin = realloc(r->emargin, sizeof(double) * r->cap);
  }
  /* the true field of every state (one pass over the quadrature points) */
  dm_field_report fr;
  PetscCall(DemorphSimField(&r->sim, u, &r->bd, &fr));
  r->emax[r->nrows] = fr.Emax, r->emargin[r->nrows] = fr.margin;
  if (dm_breakdown_track_add(&r->track, &fr)) {
    char w[160], line[320];
    dm_field_where(w, sizeof w, fr.dim, fr.Xmargin, fr.margin_layer);
    /* formatted here: PETSc's printf appends a dot to integral %g values */
    snprintf(line, sizeof line,
             "demorph simulate: warning: breakdown field exceeded at %g V (%s, margin %.3f); the "
             "run goes on\n",
             (double)v, w, fr.margin);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s", line));
  }
  dm_cone_state cs;
  const double ca = dm_cone_solve(&r->cone, v, &cs) ? NAN : cs.apex;
  r->V[r->nrows] = v, r->apex[r->nrows] = apex, r->capex[r->nrows] = ca,
  r->its[r->nrows] = (int)its;
  r->ax[r->nrows] = ap3[0], r->ay[r->nrows] = ap3[1];
  /* the enthalpy tells which of two states at one voltage (e.g. buckling
   * modes picked by -imperfection_*) the sheet prefers */
  PetscReal en = 0;
  if (r->sim.dim == 3) PetscCall(DemorphSimEnthalpy(&r->sim, u, &en));
  r->en[r->nrows] = en;
  r->nrows++;
  /* the closed-form cone drives every layer over the whole electrode: beside
   * a zoned design (a re-simulated design.yaml) it compares nothing */
  const dm_actuator *ac = &r->sim.act;
  const int zoned = ac->zone_radii.n > 1 || ac->zone_layers.n || ac->zone_scale.n;
  char cone[48];
  if (zoned)
    snprintf(cone, sizeof cone, "(zoned electrodes)");
  else
    snprintf(cone, sizeof cone, "(cone %.4f mm)", 1e3 * ca);
  if (!r->quiet)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "V = %8.2f V  Newton %2d  apex = %8.4f mm  %s  %.1f s\n", (double)v,
                          (int)its, 1e3 * apex, cone, dm_cli_wtime() - r->t0));
  /* profiles, strains and fields at the reported voltages */
  if (report) {
    PetscInt ns;
    PetscReal *sr, *se;
    PetscCall(DemorphSimMidplaneStrains(&r->sim, &ns, &sr, &se));
    PetscReal *maps, w, h;
    PetscCall(DemorphSimStrainMap(&r->sim, MAP_NX, MAP_NY, &w, &h, &maps));
    if (maps && r->out.plots) {
      free(r->smap);
      r->smap = malloc(sizeof(double) * 3 * MAP_NX * MAP_NY);
      for (int i = 0; r->smap && i < 3 * MAP_NX * MAP_NY; i++) r->smap[i] = 100 * maps[i];
      r->sw = 1e3 * w, r->sh = 1e3 * h;
    }
    if (!dm_cli_rank()) {
      dm_status st = write_table(r, "profile", v, "r_mm,z_mm", n, rr, zz, 1, 1e3);
      if (!st && r->sim.dim == 2)
        st = write_table(r, "strains", v, "r_mm,radial,hoop,thickness", ns, sr, se, 3, 1.0);
      if (!st && maps) st = write_section(r, v, maps, w, h);
      if (!st && r->sim.dim == 3)
        st = write_heightmap(r, "", v, n3, xyz, ap3[2] < 0 ? -1.0 : 1.0, dov);
      /* keep for the figures */
      if (r->nprof < DM_LIST_MAX) {
        const int k = r->nprof++;
        r->pv[k] = v, r->pn[k] = (int)n;
        r->pr[k] = malloc(sizeof(double) * (n + 1)), r->pz[k] = malloc(sizeof(double) * (n + 1));
        for (PetscInt i = 0; i < n; i++) r->pr[k][i] = 1e3 * rr[i], r->pz[k][i] = 1e3 * zz[i];
      }
      free(r->sr), free(r->se);
      r->sn = (int)ns, r->sv = v;
      r->sr = malloc(sizeof(double) * (ns + 1)), r->se = malloc(sizeof(double) * (3 * ns + 1));
      for (PetscInt i = 0; i < ns; i++) r->sr[i] = 1e3 * sr[i];
      for (PetscInt i = 0; i < 3 * ns; i++) r->se[i] = 100 * se[i];
      PetscCall(PetscFree2(sr, se));
      PetscCall(PetscFree(maps));
      PetscCheck(!st, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
    }
    /* the VTU (metres, voltage in its field data) and the .pvd collection
     * over the voltages written so far, for ParaView's time slider */
    /* the true field: table, point cloud, map */
    {
      char fn[3][128];
      int nfn = 0;
      PetscCall(DemorphSimFieldWrite(&r->sim, &r->bd, r->out.output_dir, r->out.plots, fn, &nfn));
      for (int k = 0; k < nfn && r->nwritten < NWRITTEN; k++)
        snprintf(r->written[r->nwritten++], 128, "%s", fn[k]);
      r->field = fr, r->nfield++;
    }
    char name[128];
    snprintf(name, sizeof name, "solution_%gV.vtu", (double)v);
    PetscCall(DemorphSimWriteVTUField(&r->sim, &r->bd, r->out.output_dir, name, v));
    if (!dm_cli_rank() && r->nvtu < DM_LIST_MAX) {
      const int k = r->nvtu++;
      snprintf(r->vtu[k], sizeof r->vtu[k], "%s", name);
      r->vtuv[k] = v;
      const char *files[DM_LIST_MAX];
      for (int i = 0; i < r->nvtu; i++) files[i] = r->vtu[i];
      const dm_status pst =
          dm_pvd_write(r->out.output_dir, "solution.pvd", r->nvtu, r->vtuv, files);
      PetscCheck(!pst, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
      if (r->nwritten < NWRITTEN) snprintf(r->written[r->nwritten++], 128, "%s", name);
    }
  }
  if (xyz) PetscCall(PetscFree(xyz));
  free(dov);
  if (!dm_cli_rank()) PetscCall(PetscFree2(rr, zz));
  PetscFunctionReturn(0);
}

/* the outputs of a converged state, in their own -log_view stage */
static PetscErrorCode accept(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(stage_id(STAGE_OUTPUT)));
  const PetscErrorCode ierr = accept_outputs(ctx, v, its, u);
  PetscCall(PetscLogStagePop());
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* the true field of the path row about to be added (path.csv) */
static PetscErrorCode path_field(run_ctx *r, double emax)
{
  PetscFunctionBeginUser;
  if (r->path.n >= r->pecap) {
    r->pecap = r->pecap ? 2 * r->pecap : 256;
    r->pemax = realloc(r->pemax, sizeof(double) * (size_t)r->pecap);
    PetscCheck(r->pemax, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  }
  r->pemax[r->path.n] = emax;
  PetscFunctionReturn(0);
}

/* voltage continuation: the state's stability from the last factorisation
 * (LDL^T inertia of J at the last iterate, or at most a few chord steps
 * before it under modified Newton: the same inertia away from a critical
 * point) and its charge */
static PetscErrorCode voltage_accept(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  run_ctx *r = ctx;
  dm_path_row row;
  PetscFunctionBeginUser;
  PetscCall(accept(ctx, v, its, u));
  PetscCall(DemorphSimVoltageStability(&r->sim, u, v, &row));
  row.step = r->path.n, row.apex = fabs(r->apex[r->nrows - 1]), row.its = (int)its;
  r->nphi = row.nphi;
  PetscCall(path_field(r, r->emax[r->nrows - 1]));
  PetscCall(DemorphPathLogAdd(&r->path, &row));
  PetscFunctionReturn(0);
}

/* the path's load is the nondimensional voltage: every channel follows it */
static PetscErrorCode set_vhat(void *ctx, PetscReal l)
{
  run_ctx *r = ctx;
  return DemorphSimSetVoltage(&r->sim, l * r->sim.V0);
}

/* The simulation's current state as PREFIX_<V>V.vtu and its top surface as
 * PREFIX_profile_<V>V.csv (both listed in the summary) */
static PetscErrorCode write_state(run_ctx *r, const char *prefix, double v)
{
  PetscReal *rr, *zz, a;
  PetscInt n;
  char name[128];
  PetscFunctionBeginUser;
  snprintf(name, sizeof name, "%s_%gV.vtu", prefix, v);
  PetscCall(DemorphSimWriteVTUField(&r->sim, &r->bd, r->out.output_dir, name, v));
  if (!dm_cli_rank() && r->nwritten < NWRITTEN)
    snprintf(r->written[r->nwritten++], 128, "%s", name);
  PetscCall(DemorphSimTopSurface(&r->sim, &n, &rr, &zz, &a));
  if (!dm_cli_rank()) {
    snprintf(name, sizeof name, "%s_profile", prefix);
    const dm_status st = write_table(r, name, v, "r_mm,z_mm", n, rr, zz, 1, 1e3);
    PetscCall(PetscFree2(rr, zz));
    PetscCheck(!st, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode sheet_shape(run_ctx *r, dm_circle_waves *waves, dm_sheet_shape *shape,
                                  int *have);

/* A critical point's files: its null vector as the displacement of the
 * sheet (VTU; scaled to a largest entry of 1, i.e. t0) and the top surface
 * it gives (profile CSV) */
static PetscErrorCode write_mode(run_ctx *r, Vec z, double v, int k)
{
  PetscReal zmax, zmin;
  char name[32];
  PetscFunctionBeginUser;
  PetscCall(VecCopy(z, r->sim.u));
  PetscCall(VecMax(z, NULL, &zmax));
  PetscCall(VecMin(z, NULL, &zmin));
  PetscCall(VecScale(r->sim.u, 1.0 / PetscMax(zmax, -zmin)));
  snprintf(name, sizeof name, "mode%d", k);
  PetscCall(write_state(r, name, v));
  if (r->sim.dim == 3 && k >= 1 && k <= DM_MAX_CRITICAL_SHAPES) {
    r->mvolt[k - 1] = v, r->mbranch[k - 1] = r->branch;
    PetscCall(sheet_shape(r, r->mwaves[k - 1], &r->mshape[k - 1], &r->nmshape[k - 1]));
  }
  PetscFunctionReturn(0);
}

/* a switched branch's last state: profile CSV and VTU, in 3D also its
 * height map (branch<b>_heightmap_<V>V.csv, the same grid and sign rule as
 * the path's maps, and its figures): a buckled branch is not axisymmetric,
 * so the map is its shape (`demorph curvature` reads it) */
static PetscErrorCode write_branch_end(run_ctx *r, int b, double v)
{
  char name[32];
  PetscFunctionBeginUser;
  snprintf(name, sizeof name, "branch%d", b);
  PetscCall(write_state(r, name, v));
  if (r->sim.dim == 3) {
    PetscInt n3 = 0;
    PetscReal *xyz = NULL, ap3[3] = {0, 0, 0};
    double *dov = NULL;
    PetscCall(DemorphSimTopPoints(&r->sim, &n3, &xyz, ap3));
    PetscCall(deformed_overlay(r, &dov));
    dm_status st = DM_OK;
    snprintf(name, sizeof name, "branch%d_", b);
    if (!dm_cli_rank()) st = write_heightmap(r, name, v, n3, xyz, ap3[2] < 0 ? -1.0 : 1.0, dov);
    free(dov);
    if (xyz) PetscCall(PetscFree(xyz));
    PetscCheck(!st, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
  }
  PetscFunctionReturn(0);
}

/* 3D: the shape of branch b's last state (the simulation's vector): its
 * waves (cos / sin m theta of the height on circles about the footprint's
 * centre) and total curvature, for the summary; the heights upwards (z),
 * so that the mirror branch shows its waves turned */
static PetscErrorCode sheet_shape(run_ctx *r, dm_circle_waves *waves, dm_sheet_shape *shape,
                                  int *have)
{
  PetscInt n3 = 0;
  PetscReal *xyz = NULL, ap3[3];
  PetscFunctionBeginUser;
  PetscCall(DemorphSimTopPoints(&r->sim, &n3, &xyz, ap3));
  if (!dm_cli_rank() && n3 > 0) {
    double *x = malloc(sizeof(double) * 3 * (size_t)n3);
    PetscCheck(x, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    double *y = x + n3, *z = y + n3;
    for (PetscInt i = 0; i < n3; i++)
      x[i] = 1e3 * xyz[3 * i], y[i] = 1e3 * xyz[3 * i + 1], z[i] = 1e3 * xyz[3 * i + 2];
    const dm_status st = dm_sheet_waves((size_t)n3, x, y, z, 1e-3 * HMAP_STEP_UM, 2.0, 2,
                                        SHAPE_RADII, 8, waves, SHAPE_TOTAL_R, shape, NULL);
    free(x);
    if (st) dm_error_clear(); /* no shape: the summary says so */
    *have = st ? 0 : 1;
  }
  if (xyz) PetscCall(PetscFree(xyz));
  PetscFunctionReturn(0);
}

static PetscErrorCode branch_shape(run_ctx *r, int b)
{
  PetscFunctionBeginUser;
  if (r->sim.dim != 3 || b > 2 * DM_SWITCH_MAX) PetscFunctionReturn(0);
  PetscCall(sheet_shape(r, r->waves[b], &r->shape[b], &r->nshape[b]));
  PetscFunctionReturn(0);
}

static PetscErrorCode path_accept(void *ctx, const dm_path_point *p, Vec u)
{
  run_ctx *r = ctx;
  const double v = p->load * r->sim.V0;
  double apex, emax;
  PetscReal en = NAN;
  PetscFunctionBeginUser;
  if (!p->critical && !r->branch) {
    PetscCall(accept(ctx, v, p->its, u));
    apex = fabs(r->apex[r->nrows - 1]);
    emax = r->emax[r->nrows - 1];
  } else {
    /* critical points and switched branches: the apex of u (the path's
     * own state vector is the simulation's for branches) */
    dm_field_report fr;
    PetscCall(DemorphSimField(&r->sim, u, &r->bd, &fr));
    emax = fr.Emax;
    PetscInt n;
    PetscReal *rr, *zz, a;
    if (u != r->sim.u) PetscCall(VecCopy(u, r->sim.u));
    PetscCall(DemorphSimTopSurface(&r->sim, &n, &rr, &zz, &a));
    if (!dm_cli_rank()) PetscCall(PetscFree2(rr, zz));
    apex = fabs(a);
    if (r->sim.dim == 3) {
      PetscReal ap3[3];
      PetscCall(DemorphSimApexPoint(&r->sim, ap3));
      apex = fabs(ap3[2]);
    }
  }
  if (!p->critical) PetscCall(DemorphSimEnthalpy(&r->sim, u, &en));
  r->nphi = (int)(p->negative < 0 ? r->nphi : p->negative - p->modes);
  dm_path_row row;
  DemorphSimPathRow(&r->sim, p, apex, &row);
  row.branch = r->branch, row.enthalpy = en;
  PetscCall(path_field(r, emax));
  PetscCall(DemorphPathLogAdd(&r->path, &row));
  if (p->critical) {
    const int k = ++r->ncritical;
    /* the point to switch branches at: its state and null vector */
    const int want = r->sw_want == k ||
                     (r->sw_want == -1 && !r->sw_found && p->kind == DM_CRITICAL_BIFURCATION) ||
                     (r->sw_want == -2 && p->kind == DM_CRITICAL_BIFURCATION);
    if (!r->branch && want && p->mode && r->sw_found < DM_SWITCH_MAX) {
      const int j = r->sw_found++;
      PetscCall(VecDuplicate(u, &r->sw_u[j]));
      PetscCall(VecDuplicate(u, &r->sw_z[j]));
      PetscCall(VecCopy(u, r->sw_u[j]));
      PetscCall(VecCopy(p->mode, r->sw_z[j]));
      r->sw_load[j] = p->load, r->sw_crit[j] = k;
    }
    if (p->mode) PetscCall(write_mode(r, p->mode, v, k));
  }
  char what[64] = "step    ";
  if (p->critical)
    snprintf(what, sizeof what, "%-11s", dm_critical_kind_name((dm_critical_kind)p->kind));
  else if (r->branch)
    snprintf(what, sizeof what, "branch %d", r->branch);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "%s %4d  V = %8.2f V  apex = %8.4f mm  q = %.4g C  %s (%d unstable modes)  "
                        "Newton %2d  %.1f s\n",
                        what, (int)p->step, v, 1e3 * apex, p->charge * r->qscale + 0.0,
                        p->stable < 0 ? "stability ?"
                        : p->stable   ? "stable  "
                                      : "UNSTABLE",
                        (int)p->modes, (int)p->its, dm_cli_wtime() - r->t0));
  PetscFunctionReturn(0);
}

/* a critical point of the voltage continuation (load in V): as on a path,
 * with the continuation's state (the simulation's vector) kept */
static PetscErrorCode voltage_critical(void *ctx, const dm_path_point *p, Vec u)
{
  run_ctx *r = ctx;
  dm_path_point q = *p;
  Vec keep;
  PetscFunctionBeginUser;
  q.load = p->load / r->sim.V0, q.charge = p->charge * r->sim.V0;
  q.step = r->path.n;
  PetscCall(VecDuplicate(r->sim.u, &keep));
  PetscCall(VecCopy(r->sim.u, keep));
  const PetscErrorCode ierr = path_accept(ctx, &q, u);
  PetscCall(VecCopy(keep, r->sim.u));
  PetscCall(VecDestroy(&keep));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static int cmp_d(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static int run_simulate(int npos, char **pos)
{
  const char *cmd = "simulate";
  run_ctx *r = calloc(1, sizeof *r);
  dm_actuator *a = calloc(1, sizeof *a);
  dm_meshopts mo = {0};
  sim_opts so = {0};
  dm_status st;
  int nseg = 0;
  dm_segment *seg = NULL;
  if (!r || !a) return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  r->t0 = dm_cli_wtime();
  dm_breakdown_track_init(&r->track);
  if (npos)
    st = dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
  else if (!(st = dm_actuator_from_options(a)) &&
           !(st = dm_options_read(&dm_model3d_options, &mo)) && !(st = dm_meshopts_check3d(&mo)) &&
           !(st = mo.dimension == 3 ? dm_cli_pattern_segments3d(a, &mo, &nseg, &seg, r->pattern,
                                                                sizeof r->pattern)
                                    : dm_cli_pattern_axisym(a)) &&
           !(st = dm_options_read(&dm_mesh_options, &mo)) &&
           !(st = dm_meshopts_choose_model(a, &mo)) && !(st = dm_meshopts_check(&mo)) &&
           !(st = dm_meshopts_check_dimension(&mo)) && !(st = dm_options_read(&sim_options, &so)) &&
           !(st = dm_options_read(&vtu_options, &so)) &&
           !(st = dm_options_read(&dm_breakdown_options, &r->bd)) &&
           !(st = dm_breakdown_check(&r->bd)) && !(st = dm_cli_read_output(cmd, &r->out)))
    st = dm_cone_init(&r->cone, a);
  if (!st && !(so.min_step > 0))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_min_step: must be > 0 V");
  if (!st && (so.pseudo_steps < 0 || so.pseudo_steps > 10000))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_pseudo_steps: must be 0..10000 (got %d)",
                      so.pseudo_steps);
  const int charge = !st && !strcmp(so.control, "charge"),
            arc = !st && !strcmp(so.continuation, "arclength");
  if (!st && charge && !(so.charge_max > 0))
    st = dm_error_set(DM_ERR_INPUT, "option -charge_max: must be > 0 C with -control charge");
  if (!st && !(so.reuse_rate >= 0 && so.reuse_rate < 1))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_reuse_rate: must be in [0, 1) (got %g)",
                      so.reuse_rate);
  if (!st && !(so.arc_step >= 0 && so.arc_max_step >= 0))
    st = dm_error_set(DM_ERR_INPUT, "options -arclength_step, -arclength_max_step: must be >= 0");
  if (!st && (so.arc_max_steps < 1 || so.charge_steps < 1 || so.bisections < 0 ||
              so.bisections > 50 || so.locate_modes < 0 || so.locate_modes > 1000 ||
              so.arc_target_its < 1 || so.arc_target_its > 20))
    st = dm_error_set(DM_ERR_INPUT, "options -arclength_max_steps, -charge_steps: must be >= 1; "
                                    "-path_bisections: 0..50; -path_locate_modes: 0..1000; "
                                    "-arclength_target_iterations: 1..20");
  if (!st && strcmp(so.cswitch, "none")) {
    char *end = NULL;
    const long k = strtol(so.cswitch, &end, 10);
    if (!strcmp(so.cswitch, "auto"))
      r->sw_want = -1;
    else if (!strcmp(so.cswitch, "all"))
      r->sw_want = -2;
    else if (end != so.cswitch && !*end && k >= 1 && k <= 1000)
      r->sw_want = (int)k;
    else
      st = dm_error_set(
          DM_ERR_INPUT,
          "option -continuation_switch: '%s' is not auto, all, none or a critical point's "
          "number 1..1000",
          so.cswitch);
    if (!st && (!arc || charge))
      st = dm_error_set(DM_ERR_INPUT, "option -continuation_switch: needs -continuation arclength "
                                      "(and voltage control)");
  }
  if (st) {
    free(seg);
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  /* solver objects read their -snes_/-ksp_/-pc_ options now: a bad value or
   * a misspelt name is an input error before the first solve */
  /* 3D: the pattern read above (file, toolpath or rings), not the rings */
  PetscLogStagePush(stage_id(STAGE_SETUP));
  PetscErrorCode ierr0 =
      mo.dimension == 3 ? DemorphSimCreateSegments(PETSC_COMM_WORLD, a, &mo, nseg, seg, &r->sim)
                        : DemorphSimCreate(PETSC_COMM_WORLD, a, &mo, &r->sim);
  PetscLogStagePop();
  r->sim.vtu_format = vtu_format_code(so.vtu_format);
  if (!ierr0 && mo.dimension == 3) pattern_overlay(r, nseg, seg);
  free(seg);
  if (ierr0) {
    DemorphSimDestroy(&r->sim);
    free(r), free(a);
    return dm_cli_fail(cmd, dm_cli_petsc_status(ierr0, "setting up the FE problem"));
  }
  if (!(st = dm_compare_read(&a->voltage_report, a->voltage_max, &r->cmp)))
    st = dm_options_check_unused_ex(DM_CHECK_SKIP_PETSC_LAZY);
  if (st) {
    DemorphSimDestroy(&r->sim);
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  if (!dm_cli_rank() && (st = dm_output_mkdir(r->out.output_dir))) {
    DemorphSimDestroy(&r->sim);
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  {
    /* formatted here: PETSc's printf appends a dot to integral %g values */
    char line[160];
    snprintf(line, sizeof line, "simulate: %d %s, %d unknowns, 0..%g V\n", (int)r->sim.ncells,
             r->sim.dim == 3 ? "hexahedra" : "radial cells", (int)r->sim.ndofs, a->voltage_max);
    PetscPrintf(PETSC_COMM_WORLD, "%s", line);
  }
  /* stops: the ramp and the reported voltages */
  const int ns = a->voltage_steps + a->voltage_report.n;
  double *stops = malloc(sizeof(double) * (size_t)ns);
  for (int k = 1; k <= a->voltage_steps; k++) stops[k - 1] = a->voltage_max * k / a->voltage_steps;
  for (int k = 0; k < a->voltage_report.n; k++)
    stops[a->voltage_steps + k] = a->voltage_report.v[k];
  qsort(stops, (size_t)ns, sizeof(double), cmp_d);
  dm_continuation cont;
  dm_continuation_defaults(&cont, a->voltage_max / a->voltage_steps);
  cont.min_step = so.min_step;
  cont.max_pseudo = so.pseudo_steps;
  cont.damping = so.pseudo_steps > 0 ? PETSC_TRUE : PETSC_FALSE;
  cont.predictor = !strcmp(so.predictor, "quadratic") ? DM_PREDICT_QUADRATIC
                   : !strcmp(so.predictor, "tangent") ? DM_PREDICT_TANGENT
                   : !strcmp(so.predictor, "secant")  ? DM_PREDICT_SECANT
                                                      : DM_PREDICT_NONE;
  cont.start_factored = PETSC_TRUE; /* the 0 V state is factorised below */
  cont.reuse_rate = so.reuse_rate;
  if (so.bisections > 0) cont.critical = voltage_critical;
  dm_continuation_stats stats = {0};
  cont.stats = &stats;
  /* charge: the residual's reactions are per radian, nondimensional */
  r->qscale = DemorphSimChargeScale(&r->sim);
  PetscReal reached = 0;
  PetscBool ok = PETSC_FALSE;
  PetscErrorCode ierr = 0;
  dm_path path;
  PetscLogStagePush(stage_id(STAGE_SOLVE));
  if (arc || charge) {
    const double dl = a->voltage_max / a->voltage_steps / r->sim.V0;
    dm_path_defaults(&path, charge ? DM_PATH_CHARGE : DM_PATH_ARCLENGTH,
                     charge ? so.charge_max / r->qscale / so.charge_steps
                            : (so.arc_step > 0 ? so.arc_step : dl));
    if (!charge) path.ds_max = so.arc_max_step > 0 ? so.arc_max_step : 50 * path.ds;
    path.ds_min = path.ds / 4096;
    path.q_to = so.charge_max / r->qscale;
    path.max_steps = so.arc_max_steps;
    path.bisections = so.bisections;
    path.locate_modes = so.locate_modes;
    path.target_its = so.arc_target_its;
    path.reuse_rate = so.reuse_rate;
    path.stats = &stats;
    r->quiet = 1;
    ierr = DemorphPathRun(r->sim.snes, r->sim.u, &path, 0.0, a->voltage_max / r->sim.V0, set_vhat,
                          path_accept, r, &reached, &ok);
    reached *= r->sim.V0;
    if (!ierr) ierr = branch_shape(r, 0);
    /* the bifurcating branches, both sides of each; a branch that does not
     * get far (its corrector failed) is reported, not an error of the run */
    for (int b = 1; !ierr && b <= 2 * r->sw_found; b++) {
      PetscReal rb;
      PetscBool okb;
      const int j = (b - 1) / 2;
      r->branch = b;
      ierr = DemorphBranchSwitch(r->sim.snes, r->sim.u, r->sw_u[j], r->sw_load[j], r->sw_z[j],
                                 b % 2 ? 1.0 : -1.0, &path, a->voltage_max / r->sim.V0, 0.0,
                                 set_vhat, path_accept, r, &rb, &okb);
      r->bend[b] = okb ? 1 : 0;
      if (!ierr) ierr = write_branch_end(r, b, rb * r->sim.V0);
      if (!ierr) ierr = branch_shape(r, b);
    }
  } else {
    /* the state at 0 V, factorised for its inertia */
    Mat J, P;
    KSP ksp;
    /* each call's own code (not `a || b`, which makes every error 1): the
     * error class decides between exit 2 (a bad solver option) and 5 */
    ierr = SNESSetUp(r->sim.snes);
    if (!ierr) ierr = SNESGetJacobian(r->sim.snes, &J, &P, NULL, NULL);
    if (!ierr) ierr = SNESComputeJacobian(r->sim.snes, r->sim.u, J, P);
    if (!ierr) ierr = SNESGetKSP(r->sim.snes, &ksp);
    if (!ierr) ierr = KSPSetOperators(ksp, J, P);
    if (!ierr) ierr = KSPSetUp(ksp);
    if (!ierr) ierr = voltage_accept(r, 0.0, 0, r->sim.u);
    if (!ierr)
      ierr = DemorphContinuationRun(r->sim.snes, r->sim.u, &cont, 0.0, a->voltage_max, ns, stops,
                                    set_voltage, voltage_accept, r, &reached, &ok);
  }
  PetscLogStagePop();
  free(stops);
  int code = 0;
  if (ierr) code = dm_cli_fail(cmd, dm_cli_petsc_status(ierr, "during the solve"));
  /* a path that used up its steps stopped where it was asked to */
  const int limited = (arc || charge) && !ok && stats.steps >= so.arc_max_steps;
  if (limited) ok = PETSC_TRUE;
  PetscLogStagePush(stage_id(STAGE_OUTPUT));
  if (!code && !dm_cli_rank()) {
    dm_outfile o;
    if (!(st = dm_outfile_open(&o, r->out.output_dir, "path.csv", 1))) {
      fprintf(o.f,
              "step,voltage_V,apex_mm,stable,charge_C,arclength,negative_eigenvalues,"
              "unstable_modes,newton_iterations,factorizations,critical,critical_type,"
              "eigenvalue,load_cosine,tangent_cosine,branch,enthalpy_J,true_field_max_V_per_m\n");
      for (int k = 0; k < r->path.n; k++) {
        const dm_path_row *w = &r->path.rows[k];
        fprintf(o.f,
                "%d,%.10g,%.10g,%d,%.10g,%.10g,%d,%d,%d,%d,%d,%s,%.6g,%.6g,%.6g,%d,%.10e,%.8g\n",
                w->step, w->V, 1e3 * w->apex, w->stable, w->q, w->s, w->negative, w->modes, w->its,
                w->fact, w->critical, w->critical ? dm_critical_kind_name(w->kind) : "",
                w->critical ? w->eig : 0.0, w->critical ? w->load_cosine : 0.0,
                w->critical ? w->tangent_cosine : 0.0, w->branch, w->enthalpy,
                k < r->pecap ? r->pemax[k] : NAN);
      }
      st = dm_outfile_commit(&o);
    }
    if (!st && !(st = dm_outfile_open(&o, r->out.output_dir, "apex.csv", 1))) {
      fprintf(o.f, "voltage_V,apex_mm,newton_iterations,cone_apex_mm%s,true_field_max_V_per_m%s\n",
              r->sim.dim == 3 ? ",apex_x_mm,apex_y_mm,enthalpy_J" : "",
              r->bd.Eb > 0 ? ",breakdown_margin" : "");
      for (int k = 0; k < r->nrows; k++) {
        fprintf(o.f, "%.8g,%.8g,%d,%.8g", r->V[k], 1e3 * r->apex[k], r->its[k], 1e3 * r->capex[k]);
        if (r->sim.dim == 3)
          fprintf(o.f, ",%.6f,%.6f,%.10e", 1e3 * r->ax[k], 1e3 * r->ay[k], r->en[k]);
        fprintf(o.f, ",%.8g", r->emax[k]);
        /* no field (0 V): no margin, an empty cell */
        if (r->bd.Eb > 0) fprintf(o.f, isfinite(r->emargin[k]) ? ",%.6g" : ",", r->emargin[k]);
        fprintf(o.f, "\n");
      }
      st = dm_outfile_commit(&o);
    }
    if (!st && r->out.plots) {
      /* the path in pieces of one stability: unstable ones dashed */
      enum { MAXSEG = 48, NCONE = 61 };
      const int n = r->path.n;
      double *vk = malloc(sizeof(double) * (n + 1)), *zk = malloc(sizeof(double) * (n + 1));
      double cv[NCONE], cz[NCONE];
      dm_series ser[MAXSEG + 2];
      int nser = 0, seen_s = 0, seen_u = 0, ncone = 0;
      for (int k = 0; k < n; k++)
        vk[k] = 1e-3 * r->path.rows[k].V, zk[k] = 1e3 * r->path.rows[k].apex;
      for (int k = 0; k < n && nser < MAXSEG;) {
        const int unst = r->path.rows[k].stable == 0;
        int e = k + 1;
        while (e < n && (r->path.rows[e].stable == 0) == unst &&
               r->path.rows[e].branch == r->path.rows[k].branch)
          e++;
        /* share the boundary state with the next piece */
        const int len = e - k + (e < n && r->path.rows[e].branch == r->path.rows[k].branch ? 1 : 0);
        const char *lab = NULL;
        if (unst && !seen_u) lab = "FE, unstable", seen_u = 1;
        if (!unst && !seen_s) lab = "FE, stable", seen_s = 1;
        ser[nser++] = (dm_series){len, vk + k,       zk + k,
                                  lab, unst ? 2 : 1, unst ? DM_LINE_DASHED : DM_LINE_SOLID};
        k = e;
      }
      for (int k = 0; k < NCONE; k++) {
        dm_cone_state cs;
        const double v = a->voltage_max * k / (NCONE - 1);
        if (dm_cone_solve(&r->cone, v, &cs)) break;
        cv[ncone] = 1e-3 * v, cz[ncone] = 1e3 * cs.apex, ncone++;
      }
      ser[nser++] = (dm_series){ncone, cv, cz, "closed-form cone", 6, DM_LINE_DASHED};
      if (r->cmp.na)
        ser[nser++] = (dm_series){r->cmp.na, r->cmp.av, r->cmp.az, "measured", 0, DM_LINE_POINTS};
      st = dm_plot_xy(r->out.output_dir, "apex.png",
                      seen_u ? "Apex displacement (unstable states dashed)" : "Apex displacement",
                      "voltage (kV)", "apex (mm)", DM_LEGEND_TOP_LEFT, nser, ser);
      free(vk), free(zk);
      /* profiles: FE (solid) and closed-form cone (dashed) */
      if (!st && r->nprof) {
        dm_series ser[2 * DM_LIST_MAX];
        char lab[DM_LIST_MAX][48];
        double cr[DM_LIST_MAX][2], cz[DM_LIST_MAX][2];
        int nser = 0;
        for (int k = 0; k < r->nprof && k < DM_LIST_MAX / 2; k++) {
          dm_cone_state cs;
          snprintf(lab[k], sizeof lab[k], "%g kV FE", 1e-3 * r->pv[k]);
          ser[nser++] = (dm_series){r->pn[k], r->pr[k], r->pz[k], lab[k], k % 8, DM_LINE_SOLID};
          /* the closed form, dashed in the same colour: one legend entry
           * says what the dashes are (none beside a zoned design) */
          const int zoned = a->zone_radii.n > 1 || a->zone_layers.n || a->zone_scale.n;
          if (!zoned && !dm_cone_solve(&r->cone, r->pv[k], &cs)) {
            cr[k][0] = 0, cr[k][1] = 1e3 * a->radius;
            cz[k][0] = 1e3 * cs.apex, cz[k][1] = 0;
            ser[nser++] = (dm_series){2,     cr[k],
                                      cz[k], k ? NULL : "closed form (dashed, same colours)",
                                      k % 8, DM_LINE_DASHED};
          }
        }
        char mlab[48];
        snprintf(mlab, sizeof mlab, "measured, %g kV", 1e-3 * r->cmp.pv);
        if (r->cmp.np)
          ser[nser++] = (dm_series){r->cmp.np, r->cmp.pr, r->cmp.pz, mlab, 0, DM_LINE_POINTS};
        st = dm_plot_xy(r->out.output_dir, "profiles.png",
                        "Profiles: FE (solid), closed-form cone (dashed)", "r (mm)",
                        "height above the rim (mm)", DM_LEGEND_TOP_RIGHT, nser, ser);
      }
      if (!st && r->sn) {
        double *e3 = malloc(sizeof(double) * 3 * (r->sn + 1));
        for (int i = 0; i < r->sn; i++)
          for (int c = 0; c < 3; c++) e3[c * r->sn + i] = r->se[3 * i + c];
        const dm_series s3[3] = {{r->sn, r->sr, e3, "radial", 1, DM_LINE_SOLID},
                                 {r->sn, r->sr, e3 + r->sn, "hoop", 3, DM_LINE_SOLID},
                                 {r->sn, r->sr, e3 + 2 * r->sn, "thickness", 2, DM_LINE_SOLID}};
        char title[96];
        snprintf(title, sizeof title, "Principal log strains on the active mid-plane, %g kV",
                 1e-3 * r->sv);
        st = dm_plot_xy(r->out.output_dir, "strains.png", title, "r (mm)", "strain (%)",
                        DM_LEGEND_TOP_RIGHT, 3, s3);
        free(e3);
      }
      /* the strain fields on the cross-section, like the paper's Fig. 4d */
      if (!st && r->smap) {
        char t0[96];
        snprintf(t0, sizeof t0, "Radial log strain at %g kV", 1e-3 * r->sv);
        const char *titles[3] = {t0, "Hoop log strain", "Thickness log strain"};
        const char *zl[3] = {"%", "%", "%"};
        const double *z3[3] = {r->smap, r->smap + MAP_NX * MAP_NY, r->smap + 2 * MAP_NX * MAP_NY};
        st = dm_plot_maps(r->out.output_dir, "strain_map.png", 3, titles, "R (mm, undeformed)",
                          "Z (mm)", zl, MAP_NX, MAP_NY, 0, r->sw, 0, r->sh, z3, NULL);
      }
    }
    /* summary.txt last: it lists every file of the run */
    dm_summary sm;
    const char *files[NWRITTEN + 7];
    int nf = 0;
    char what[128];
    snprintf(what, sizeof what, "%s FE, Q2 displacement%s", r->sim.dim == 3 ? "3D" : "axisymmetric",
             r->sim.prescribed ? ", prescribed ideal-electrode field" : " and potential");
    if (!st && !(st = dm_summary_begin(&sm, r->out.output_dir, "simulate", what))) {
      dm_actuator_print(sm.f, a);
      fprintf(sm.f, "support: %s\nassembly: fused element loop, Q2/Q2\n", r->sim.mesh.support);
      if (r->sim.dim == 3 && r->pattern[0])
        fprintf(sm.f, "stiffener_pattern: %s (instead of the rings above)\n", r->pattern);
      if (r->sim.dim == 3)
        fprintf(sm.f, "symmetry: %s\nhexahedra: %d\nstiffener_pieces: %d\n", r->sim.mesh.symmetry,
                (int)r->sim.ncells, (int)r->sim.nlines);
      if (r->sim.dim == 3 && r->sim.prescribed)
        fprintf(sm.f, "stack_layout: %s\nstack_elements: %d\n", r->sim.mesh.stack_layout,
                r->sim.mesh.stack_elements);
      dm_meshopts_print_model(sm.f, &r->sim.mesh);
      if (r->sim.dim == 3 && r->sim.mesh.imperfection_amplitude != 0)
        fprintf(sm.f, "imperfection_amplitude_m: %g\nimperfection_mode: %d\n",
                r->sim.mesh.imperfection_amplitude, r->sim.mesh.imperfection_mode);
      else
        fprintf(sm.f, "radial_cells: %d\n", (int)r->sim.ncells);
      fprintf(sm.f, "unknowns: %d\n", (int)r->sim.ndofs);
      fprintf(sm.f, "continuation: %s\ncontrol: %s\n", so.continuation, so.control);
      dm_summary_section(&sm, "result");
      if (limited) fprintf(sm.f, "path: complete at the step limit (-arclength_max_steps)\n");
      fprintf(sm.f,
              "accepted_steps: %d\nnewton_iterations: %d\nfactorizations: %d (%.2f per accepted "
              "step)\nrejected_attempts: %d\n",
              (int)stats.steps, (int)stats.newton, (int)stats.factorizations,
              stats.steps ? (double)stats.factorizations / (double)stats.steps : 0.0,
              (int)stats.rejected);
      {
        int nstab, nuns, nunk, ncrit;
        dm_path_log_count(&r->path, &nstab, &nuns, &nunk, &ncrit);
        /* the hint only where it explains something: states without an inertia */
        fprintf(sm.f, "states: %d stable, %d unstable, %d unknown%s\n", nstab, nuns, nunk,
                nunk ? " (the inertia needs -pc_type cholesky with MUMPS, the default)" : "");
        int mmax = 0;
        for (int k = 0; k < r->path.n; k++) mmax = PetscMax(mmax, r->path.rows[k].modes);
        fprintf(sm.f,
                "n_phi: %d (potential unknowns: a stable state has this many negative "
                "eigenvalues; unstable_modes = negative_eigenvalues - n_phi)\nmost_unstable_modes: "
                "%d\n",
                r->nphi, mmax);
        if (mmax > 2)
          fprintf(sm.f, "note: beyond the first modes the count of a compressed membrane is "
                        "mesh-limited (it resolves ever shorter wrinkles and grows with "
                        "refinement): judge by the critical points and their modes\n");
        fprintf(sm.f, "# critical points: branch voltage_V apex_mm charge_C type eigenvalue "
                      "load_cosine tangent_cosine unstable_modes becomes\n");
        for (int k = 0; k < r->path.n; k++)
          if (r->path.rows[k].critical)
            fprintf(sm.f, "%d %.6f %.6f %.8g %s %.4g %.3g %.3g %d %s\n", r->path.rows[k].branch,
                    r->path.rows[k].V, 1e3 * r->path.rows[k].apex, r->path.rows[k].q,
                    dm_critical_kind_name(r->path.rows[k].kind), r->path.rows[k].eig,
                    r->path.rows[k].load_cosine, r->path.rows[k].tangent_cosine,
                    r->path.rows[k].modes, r->path.rows[k].stable ? "stable" : "unstable");
        if (!ncrit) fprintf(sm.f, "critical_points: none\n");
        /* the branches' end states, and the lowest enthalpy at the last voltage */
        enum { NB = 2 * DM_SWITCH_MAX + 1 };
        int nb = 0, low = -1, lows = -1, atend[NB] = {0};
        double elow = 0, elows = 0, eend[NB] = {0};
        for (int b = 0; b < NB; b++) {
          int last = -1;
          double vmax = -1;
          for (int k = 0; k < r->path.n; k++)
            if (r->path.rows[k].branch == b && !r->path.rows[k].critical) {
              last = k;
              vmax = fmax(vmax, r->path.rows[k].V);
            }
          if (last < 0) continue;
          if (!nb++)
            fprintf(sm.f, "# branches: id end_voltage_V max_voltage_V apex_mm stable "
                          "unstable_modes enthalpy_J from_voltage_V\n");
          const dm_path_row *w = &r->path.rows[last];
          fprintf(sm.f, "%d %.6f %.6f %.6f %d %d %.10e %.6f\n", b, w->V, vmax, 1e3 * w->apex,
                  w->stable, w->modes, w->enthalpy, b ? r->sw_load[(b - 1) / 2] * r->sim.V0 : 0.0);
          if (fabs(w->V - a->voltage_max) <= 1e-6 * a->voltage_max && isfinite(w->enthalpy)) {
            eend[b] = w->enthalpy, atend[b] = 1;
            if (low < 0 || w->enthalpy < elow) low = b, elow = w->enthalpy;
            if (w->stable == 1 && (lows < 0 || w->enthalpy < elows)) lows = b, elows = w->enthalpy;
          }
        }
        /* 3D: the end states' shapes (heights upwards, about the
         * footprint's centre): which waves each branch carries */
        int nsh = 0;
        for (int b = 0; b < NB; b++)
          for (int c = 0; c < 2 && r->nshape[b]; c++) {
            const dm_circle_waves *cw = &r->waves[b][c];
            if (!nsh++)
              fprintf(sm.f,
                      "# branch_waves: id r_mm m_dominant half_crest_to_trough_mm "
                      "amplitude_mm_m1..m8 crest_deg_of_m_dominant "
                      "total_curvature_r<%g_mm\n",
                      SHAPE_TOTAL_R);
            if (!cw->valid) {
              fprintf(sm.f, "%d %g outside_the_sheet\n", b, SHAPE_RADII[c]);
              continue;
            }
            fprintf(sm.f, "%d %g %d %.4f", b, cw->radius, cw->m_dominant, cw->half_range);
            for (int m = 1; m <= 8; m++) fprintf(sm.f, " %.4f", cw->amp[m]);
            fprintf(sm.f, " %.1f %.4f\n", cw->m_dominant ? cw->phase[cw->m_dominant] : 0.0,
                    r->shape[b].total);
          }
        int nms = 0;
        for (int k = 0; k < DM_MAX_CRITICAL_SHAPES; k++)
          for (int c = 0; c < 2 && r->nmshape[k]; c++) {
            const dm_circle_waves *cw = &r->mwaves[k][c];
            if (!nms++)
              fprintf(sm.f, "# critical_modes: point branch voltage_V r_mm m_dominant "
                            "amplitude_mm_m1..m8 (the mode scaled to one thickness)\n");
            fprintf(sm.f, "%d %d %.6f %g", k + 1, r->mbranch[k], r->mvolt[k], SHAPE_RADII[c]);
            if (!cw->valid) {
              fprintf(sm.f, " outside_the_sheet\n");
              continue;
            }
            fprintf(sm.f, " %d", cw->m_dominant);
            for (int m = 1; m <= 8; m++) fprintf(sm.f, " %.4f", cw->amp[m]);
            fprintf(sm.f, "\n");
          }
        if (nb > 1 && low >= 0) {
          fprintf(sm.f, "lowest_branch_at_last_voltage: %d", low);
          /* mirror images tie */
          for (int b = 0; b < NB; b++)
            if (b != low && atend[b] && fabs(eend[b] - elow) <= 1e-8 * fabs(elow))
              fprintf(sm.f, " and %d (equal enthalpy)", b);
          fprintf(sm.f, " (enthalpy %.10e J)\n", elow);
          if (lows >= 0) {
            fprintf(sm.f, "lowest_stable_branch_at_last_voltage: %d", lows);
            for (int b = 0; b < NB; b++)
              if (b != lows && atend[b] && fabs(eend[b] - elows) <= 1e-8 * fabs(elows))
                fprintf(sm.f, " and %d (equal enthalpy)", b);
            fprintf(sm.f, " (enthalpy %.10e J)\n", elows);
          } else
            fprintf(sm.f,
                    "lowest_stable_branch_at_last_voltage: none (no branch ends stable there)\n");
        }
      }
      if (r->nrows)
        fprintf(sm.f, "last_voltage_V: %g\napex_mm: %.6f\ncone_apex_mm: %.6f\n", r->V[r->nrows - 1],
                1e3 * r->apex[r->nrows - 1], 1e3 * r->capex[r->nrows - 1]);
      double *vk = malloc(sizeof(double) * (r->nrows + 1)),
             *zk = malloc(sizeof(double) * (r->nrows + 1));
      int kp = -1;
      for (int k = 0; k < r->nprof; k++)
        if (fabs(r->pv[k] - r->cmp.pv) < 1e-9 * (1 + r->cmp.pv)) kp = k;
      for (int k = 0; vk && zk && k < r->nrows; k++)
        vk[k] = 1e-3 * r->V[k], zk[k] = 1e3 * r->apex[k];
      if (vk && zk)
        dm_compare_report(sm.f, &r->cmp, r->nrows, vk, zk, kp >= 0 ? r->pn[kp] : 0,
                          kp >= 0 ? r->pr[kp] : NULL, kp >= 0 ? r->pz[kp] : NULL);
      free(vk), free(zk);
      if (r->nfield) dm_field_report_print(sm.f, &r->field, &r->bd);
      dm_breakdown_track_print(sm.f, &r->track, &r->bd);
      fprintf(sm.f, "# steps: voltage_V newton apex_mm cone_apex_mm\n");
      for (int k = 0; k < r->nrows; k++)
        fprintf(sm.f, "%g %d %.6f %.6f\n", r->V[k], r->its[k], 1e3 * r->apex[k], 1e3 * r->capex[k]);
      static const char *const more[] = {"apex.csv",      "solution.pvd", "path.csv",
                                         "apex.png",      "profiles.png", "strains.png",
                                         "strain_map.png"};
      for (int k = 0; k < r->nwritten; k++) files[nf++] = r->written[k];
      for (int k = 0; k < (r->out.plots ? 7 : 3); k++)
        /* the strain outputs exist in 2D only (the 3D run has no mid-plane rows) */
        if ((k != 1 || r->nvtu) && (k != 5 || r->sn) && (k != 6 || r->smap)) files[nf++] = more[k];
      char why[192];
      if (arc || charge)
        snprintf(why, sizeof why,
                 "the path corrector failed below the smallest step at %g V (a bifurcation or "
                 "the model's domain, e.g. the Gent lock)",
                 (double)reached);
      else
        snprintf(why, sizeof why,
                 "no converged state beyond %g V (Newton and pseudo-transient damping failed: "
                 "electromechanical instability or a limit point)",
                 (double)reached);
      st = dm_summary_end(&sm, nf, files, !ok, why, dm_cli_wtime() - r->t0);
    }
    if (st)
      code = dm_cli_fail(cmd, st);
    else
      dm_cli_print_results(r->out.output_dir, nf, files);
  }
  if (!code && !ok && (arc || charge)) {
    dm_error_set(DM_ERR_SOLVE,
                 "the path stopped at %g V: its corrector failed below the smallest step; the "
                 "states traced so far are written and flagged",
                 (double)reached);
    code = dm_cli_rank() ? 3 : dm_cli_fail(cmd, DM_ERR_SOLVE);
  } else if (!code && !ok) {
    dm_error_set(DM_ERR_SOLVE,
                 "no converged state beyond %g V: Newton failed below -continuation_min_step and "
                 "pseudo-transient damping found no equilibrium there (electromechanical "
                 "instability or a limit point); the states up to %g V are written and flagged",
                 (double)reached, (double)reached);
    code = dm_cli_rank() ? 3 : dm_cli_fail(cmd, DM_ERR_SOLVE);
  }
  PetscLogStagePop();
  /* solver options nobody read, now that the solver has run */
  if (dm_options_check_unused_ex(DM_CHECK_STRICT))
    PetscPrintf(PETSC_COMM_WORLD, "demorph simulate: warning: %s\n", dm_error_message());
  DemorphSimDestroy(&r->sim);
  for (int k = 0; k < r->nprof; k++) free(r->pr[k]), free(r->pz[k]);
  free(r->sr), free(r->se), free(r->smap);
  free(r->V), free(r->apex), free(r->capex), free(r->its), dm_path_log_free(&r->path), free(r->ax),
      free(r->ay), free(r->en), free(r->emax), free(r->emargin), free(r->pemax), free(r->ovl),
      free(r->ovl_brk);
  for (int j = 0; j < r->sw_found; j++) VecDestroy(&r->sw_u[j]), VecDestroy(&r->sw_z[j]);
  dm_compare_free(&r->cmp);
  free(r), free(a);
  return code;
}

/* the PETSc options that change what a run does (any other PETSc option works too) */
const char dm_simulate_notes[] =
    "PETSc solver options that matter (defaults in brackets):\n"
    "  -snes_rtol, -snes_atol [1e-9]      Newton tolerances (relative, absolute residual norm)\n"
    "  -snes_max_it [25]                  Newton iterations per step before the step is cut\n"
    "  -snes_linesearch_type [basic]      plain Newton steps (bt backtracks on |F|^2, which the\n"
    "                                     saddle point of the enthalpy defeats)\n"
    "  -ksp_type [preonly] -pc_type [cholesky]  direct solve, MUMPS LDL^T (half the flops of\n"
    "                                     LU, and the inertia: stable/unstable states);\n"
    "                                     -pc_type lu works too, without the inertia\n"
    "  -pc_factor_mat_solver_type [mumps] the factorisation package\n"
    "  -snes_monitor, -ksp_converged_reason, -log_view   diagnostics\n"
    "An unknown or misspelled PETSc option is reported by name.\n";

const dm_command dm_cmd_simulate = {"simulate",
                                    "axisymmetric coupled FE: shape versus voltage with rings",
                                    NULL, sim_groups, run_simulate};
