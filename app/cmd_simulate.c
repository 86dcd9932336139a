/* demorph simulate: the axisymmetric coupled FE model, continuation in voltage. */
#include "cli.h"
#include "compare.h"
#include "demorph/actuator.h"
#include "demorph/blas.h"
#include "demorph/cone.h"
#include "demorph/output.h"
#include "demorph/plot.h"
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
} sim_opts;

#define OFF(f) offsetof(sim_opts, f)
static const dm_optspec sim_specs[] = {
    {"continuation_min_step", DM_OPT_REAL, OFF(min_step), "0.5", "V", NULL,
     "smallest voltage step before a failed step is given up"},
    {"continuation_pseudo_steps", DM_OPT_INT, OFF(pseudo_steps), "100", "-", NULL,
     "most pseudo-transient damped solves to pass a limit point (0: no damping)"},
};
static const dm_optgroup sim_options = {"Continuation", sim_specs,
                                        sizeof sim_specs / sizeof sim_specs[0]};
static const dm_optgroup *const sim_groups[] = {
    &dm_actuator_options, &dm_stiffener_options, &dm_voltage_options, &dm_mesh_options,
    &sim_options,         &dm_compare_options,   &dm_output_options,  NULL};

/* The axisymmetric run takes a pattern file only as concentric rings. */
static dm_status pattern_axisym(dm_actuator *a)
{
  dm_pattern p;
  dm_status st = dm_pattern_from_options(a, &p);
  if (!st) st = dm_pattern_apply_axisym(&p, a);
  dm_pattern_free(&p);
  return st;
}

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
  char written[64][128];
  int nwritten;
  int nvtu; /* VTU files so far, for solution.pvd */
  char vtu[DM_LIST_MAX][128];
  double vtuv[DM_LIST_MAX];
  dm_compare cmp; /* measured data for the figures */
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
  if (!st && r->nwritten < 64) snprintf(r->written[r->nwritten++], 128, "%s", name);
  return st;
}

enum { MAP_NX = 620, MAP_NY = 48 }; /* strain map samples: radial, through the stack */

static PetscErrorCode accept(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  run_ctx *r = ctx;
  PetscInt n;
  PetscReal *rr, *zz, apex;
  PetscFunctionBeginUser;
  PetscCall(DemorphSimTopSurface(&r->sim, &n, &rr, &zz, &apex));
  if (r->nrows == r->cap) {
    r->cap = r->cap ? 2 * r->cap : 256;
    r->V = realloc(r->V, sizeof(double) * r->cap),
    r->apex = realloc(r->apex, sizeof(double) * r->cap);
    r->capex = realloc(r->capex, sizeof(double) * r->cap),
    r->its = realloc(r->its, sizeof(int) * r->cap);
  }
  dm_cone_state cs;
  const double ca = dm_cone_solve(&r->cone, v, &cs) ? NAN : cs.apex;
  r->V[r->nrows] = v, r->apex[r->nrows] = apex, r->capex[r->nrows] = ca,
  r->its[r->nrows] = (int)its;
  r->nrows++;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "V = %8.2f V  Newton %2d  apex = %8.4f mm  (cone %.4f mm)  %.1f s\n",
                        (double)v, (int)its, 1e3 * apex, 1e3 * ca, dm_cli_wtime() - r->t0));
  /* profiles, strains and fields at the reported voltages */
  int report = 0;
  for (int k = 0; k < r->sim.act.voltage_report.n; k++)
    report |= fabs(r->sim.act.voltage_report.v[k] - v) < 1e-9 * (1 + v);
  if (report) {
    PetscInt ns;
    PetscReal *sr, *se;
    PetscCall(DemorphSimMidplaneStrains(&r->sim, &ns, &sr, &se));
    if (r->out.plots) {
      PetscReal *maps, w, h;
      PetscCall(DemorphSimStrainMap(&r->sim, MAP_NX, MAP_NY, &w, &h, &maps));
      if (maps) {
        free(r->smap);
        r->smap = malloc(sizeof(double) * 3 * MAP_NX * MAP_NY);
        for (int i = 0; i < 3 * MAP_NX * MAP_NY; i++) r->smap[i] = 100 * maps[i];
        r->sw = 1e3 * w, r->sh = 1e3 * h;
        PetscCall(PetscFree(maps));
      }
    }
    if (!dm_cli_rank()) {
      dm_status st = write_table(r, "profile", v, "r_mm,z_mm", n, rr, zz, 1, 1e3);
      if (!st) st = write_table(r, "strains", v, "r_mm,radial,hoop,thickness", ns, sr, se, 3, 1.0);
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
      PetscCheck(!st, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
    }
    /* the VTU (metres, voltage in its field data) and the .pvd collection
     * over the voltages written so far, for ParaView's time slider */
    char name[128];
    snprintf(name, sizeof name, "solution_%gV.vtu", (double)v);
    PetscCall(DemorphSimWriteVTU(&r->sim, r->out.output_dir, name, v));
    if (!dm_cli_rank() && r->nvtu < DM_LIST_MAX) {
      const int k = r->nvtu++;
      snprintf(r->vtu[k], sizeof r->vtu[k], "%s", name);
      r->vtuv[k] = v;
      const char *files[DM_LIST_MAX];
      for (int i = 0; i < r->nvtu; i++) files[i] = r->vtu[i];
      const dm_status pst =
          dm_pvd_write(r->out.output_dir, "solution.pvd", r->nvtu, r->vtuv, files);
      PetscCheck(!pst, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
      if (r->nwritten < 64) snprintf(r->written[r->nwritten++], 128, "%s", name);
    }
  }
  if (!dm_cli_rank()) PetscCall(PetscFree2(rr, zz));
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
  if (!r || !a) return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  r->t0 = dm_cli_wtime();
  if (npos)
    st = dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
  else if (!(st = dm_actuator_from_options(a)) && !(st = pattern_axisym(a)) &&
           !(st = dm_options_read(&dm_mesh_options, &mo)) && !(st = dm_meshopts_check(&mo)) &&
           !(st = dm_options_read(&sim_options, &so)) && !(st = dm_cli_read_output(cmd, &r->out)))
    st = dm_cone_init(&r->cone, a);
  if (!st && !(so.min_step > 0))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_min_step: must be > 0 V");
  if (!st && (so.pseudo_steps < 0 || so.pseudo_steps > 10000))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_pseudo_steps: must be 0..10000 (got %d)",
                      so.pseudo_steps);
  if (st) {
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  /* solver objects read their -snes_/-ksp_/-pc_ options now: a bad value or
   * a misspelt name is an input error before the first solve */
  PetscErrorCode ierr0 = DemorphSimCreate(PETSC_COMM_WORLD, a, &mo, &r->sim);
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
    snprintf(line, sizeof line, "simulate: %d radial cells, %d unknowns, 0..%g V\n",
             (int)r->sim.ncells, (int)r->sim.ndofs, a->voltage_max);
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
  PetscReal reached = 0;
  PetscBool ok = PETSC_FALSE;
  PetscErrorCode ierr = accept(r, 0.0, 0, r->sim.u);
  if (!ierr)
    ierr = DemorphContinuationRun(r->sim.snes, r->sim.u, &cont, 0.0, a->voltage_max, ns, stops,
                                  set_voltage, accept, r, &reached, &ok);
  free(stops);
  int code = 0;
  if (ierr) code = dm_cli_fail(cmd, dm_cli_petsc_status(ierr, "during the solve"));
  if (!code && !dm_cli_rank()) {
    dm_outfile o;
    if (!(st = dm_outfile_open(&o, r->out.output_dir, "apex.csv", 1))) {
      fprintf(o.f, "voltage_V,apex_mm,newton_iterations,cone_apex_mm\n");
      for (int k = 0; k < r->nrows; k++)
        fprintf(o.f, "%.8g,%.8g,%d,%.8g\n", r->V[k], 1e3 * r->apex[k], r->its[k],
                1e3 * r->capex[k]);
      st = dm_outfile_commit(&o);
    }
    if (!st && r->out.plots) {
      double *vk = malloc(sizeof(double) * (r->nrows + 1)),
             *zk = malloc(sizeof(double) * (r->nrows + 1)),
             *ck = malloc(sizeof(double) * (r->nrows + 1));
      for (int k = 0; k < r->nrows; k++)
        vk[k] = 1e-3 * r->V[k], zk[k] = 1e3 * r->apex[k], ck[k] = 1e3 * r->capex[k];
      const dm_series s2[3] = {{r->nrows, vk, zk, "FE (axisymmetric)", 1, DM_LINE_SOLID},
                               {r->nrows, vk, ck, "closed-form cone", 2, DM_LINE_DASHED},
                               {r->cmp.na, r->cmp.av, r->cmp.az, "measured", 0, DM_LINE_POINTS}};
      st = dm_plot_xy(r->out.output_dir, "apex.png", "Apex displacement", "voltage (kV)",
                      "apex (mm)", DM_LEGEND_TOP_LEFT, r->cmp.na ? 3 : 2, s2);
      free(vk), free(zk), free(ck);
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
          if (!dm_cone_solve(&r->cone, r->pv[k], &cs)) {
            cr[k][0] = 0, cr[k][1] = 1e3 * a->radius;
            cz[k][0] = 1e3 * cs.apex, cz[k][1] = 0;
            ser[nser++] = (dm_series){2, cr[k], cz[k], NULL, k % 8, DM_LINE_DASHED};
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
    if (!st && !(st = dm_summary_begin(&sm, r->out.output_dir, "simulate",
                                       "axisymmetric FE, Q2 displacement and potential"))) {
      dm_actuator_print(sm.f, a);
      fprintf(sm.f, "support: %s\nassembly: fused element loop, Q2/Q2\n", r->sim.mesh.support);
      fprintf(sm.f, "radial_cells: %d\nunknowns: %d\n", (int)r->sim.ncells, (int)r->sim.ndofs);
      dm_summary_section(&sm, "result");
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
      fprintf(sm.f, "# steps: voltage_V newton apex_mm cone_apex_mm\n");
      for (int k = 0; k < r->nrows; k++)
        fprintf(sm.f, "%g %d %.6f %.6f\n", r->V[k], r->its[k], 1e3 * r->apex[k], 1e3 * r->capex[k]);
      static const char *const more[] = {"apex.csv",     "solution.pvd", "apex.png",
                                         "profiles.png", "strains.png",  "strain_map.png"};
      const char *files[64 + 6];
      int nf = 0;
      for (int k = 0; k < r->nwritten; k++) files[nf++] = r->written[k];
      for (int k = 0; k < (r->out.plots ? 6 : 2); k++)
        if (k != 1 || r->nvtu) files[nf++] = more[k];
      char why[160];
      snprintf(why, sizeof why,
               "no converged state beyond %g V (Newton and pseudo-transient damping failed: "
               "electromechanical instability or a limit point)",
               (double)reached);
      st = dm_summary_end(&sm, nf, files, !ok, why, dm_cli_wtime() - r->t0);
    }
    if (st)
      code = dm_cli_fail(cmd, st);
    else
      printf("results in %s/ (apex.csv, profile_*V.csv, strains_*V.csv, solution_*V.vtu, "
             "solution.pvd, summary.txt%s)\n",
             r->out.output_dir,
             r->out.plots ? ", apex.png, profiles.png, strains.png, strain_map.png" : "");
  }
  if (!code && !ok) {
    dm_error_set(DM_ERR_SOLVE,
                 "no converged state beyond %g V: Newton failed below -continuation_min_step and "
                 "pseudo-transient damping found no equilibrium there (electromechanical "
                 "instability or a limit point); the states up to %g V are written and flagged",
                 (double)reached, (double)reached);
    code = dm_cli_rank() ? 3 : dm_cli_fail(cmd, DM_ERR_SOLVE);
  }
  /* solver options nobody read, now that the solver has run */
  if (dm_options_check_unused_ex(DM_CHECK_STRICT))
    PetscPrintf(PETSC_COMM_WORLD, "demorph simulate: warning: %s\n", dm_error_message());
  DemorphSimDestroy(&r->sim);
  for (int k = 0; k < r->nprof; k++) free(r->pr[k]), free(r->pz[k]);
  free(r->sr), free(r->se), free(r->smap);
  free(r->V), free(r->apex), free(r->capex), free(r->its);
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
    "  -ksp_type [preonly] -pc_type [lu]  direct solve; -pc_type cholesky (MUMPS LDL^T) is\n"
    "                                     about 30 % faster on this symmetric tangent\n"
    "  -pc_factor_mat_solver_type [mumps] the factorisation package\n"
    "  -snes_monitor, -ksp_converged_reason, -log_view   diagnostics\n"
    "An unknown or misspelled PETSc option is reported by name.\n";

const dm_command dm_cmd_simulate = {"simulate",
                                    "axisymmetric coupled FE: shape versus voltage with rings",
                                    NULL, sim_groups, run_simulate};
