/* demorph simulate: the axisymmetric coupled FE model, continuation in voltage. */
#include "cli.h"
#include "demorph/actuator.h"
#include "demorph/cone.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/simulate.h"
#include "demorph/solve.h"

#include <math.h>
#include <petscsnes.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  double min_step;
  int profile_every;
} sim_opts;

#define OFF(f) offsetof(sim_opts, f)
static const dm_optspec sim_specs[] = {
    {"continuation_min_step", DM_OPT_REAL, OFF(min_step), "0.5", "V", NULL,
     "smallest voltage step before a failed step is given up"},
};
static const dm_optgroup sim_options = {"Continuation", sim_specs,
                                        sizeof sim_specs / sizeof sim_specs[0]};
static const dm_optgroup *const sim_groups[] = {&dm_actuator_options, &dm_voltage_options,
                                                &dm_mesh_options, &sim_options,
                                                &dm_output_options, NULL};

typedef struct {
  dm_sim sim;
  dm_cone cone;
  dm_outopts out;
  int nrows, cap;
  double *V, *apex, *capex;
  int *its;
  double t0;
  int nrep_done;
  char written[64][128];
  int nwritten;
} run_ctx;

static PetscErrorCode set_voltage(void *ctx, PetscReal v)
{
  run_ctx *r = ctx;
  return DMSimSetVoltage(&r->sim, v);
}

static dm_status write_profile(run_ctx *r, double volts, PetscInt n, const PetscReal *rr,
                               const PetscReal *zz)
{
  char name[128];
  dm_outfile o;
  snprintf(name, sizeof name, "profile_%gV.csv", volts);
  dm_status st = dm_outfile_open(&o, r->out.output_dir, name, 1);
  if (st) return st;
  fprintf(o.f, "r_mm,z_mm\n");
  for (PetscInt i = 0; i < n; i++) fprintf(o.f, "%.8g,%.8g\n", 1e3 * rr[i], 1e3 * zz[i]);
  st = dm_outfile_commit(&o);
  if (!st && r->nwritten < 64) snprintf(r->written[r->nwritten++], 128, "%s", name);
  return st;
}

static PetscErrorCode accept(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  run_ctx *r = ctx;
  PetscInt n;
  PetscReal *rr, *zz, apex;
  PetscFunctionBeginUser;
  PetscCall(DMSimTopSurface(&r->sim, &n, &rr, &zz, &apex));
  if (r->nrows == r->cap) {
    r->cap = r->cap ? 2 * r->cap : 256;
    r->V = realloc(r->V, sizeof(double) * r->cap), r->apex = realloc(r->apex, sizeof(double) * r->cap);
    r->capex = realloc(r->capex, sizeof(double) * r->cap), r->its = realloc(r->its, sizeof(int) * r->cap);
  }
  dm_cone_state cs;
  const double ca = dm_cone_solve(&r->cone, v, &cs) ? NAN : cs.apex;
  r->V[r->nrows] = v, r->apex[r->nrows] = apex, r->capex[r->nrows] = ca, r->its[r->nrows] = (int)its;
  r->nrows++;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "V = %8.2f V  Newton %2d  apex = %8.4f mm  (cone %.4f mm)  %.1f s\n",
                        (double)v, (int)its, 1e3 * apex, 1e3 * ca, dm_cli_wtime() - r->t0));
  /* profiles at the reported voltages */
  for (int k = 0; k < r->sim.act.voltage_report.n; k++)
    if (fabs(r->sim.act.voltage_report.v[k] - v) < 1e-9 * (1 + v) && !dm_cli_rank())
      if (write_profile(r, v, n, rr, zz)) SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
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
  dm_meshopts mo;
  sim_opts so;
  dm_status st;
  if (!r || !a) return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  r->t0 = dm_cli_wtime();
  if (npos) st = dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
  else if (!(st = dm_actuator_from_options(a)) && !(st = dm_options_read(&dm_mesh_options, &mo)) &&
           !(st = dm_meshopts_check(&mo)) && !(st = dm_options_read(&sim_options, &so)) &&
           !(st = dm_cli_read_output(cmd, &r->out)))
    st = dm_cone_init(&r->cone, a);
  if (!st && !(so.min_step > 0))
    st = dm_error_set(DM_ERR_INPUT, "option -continuation_min_step: must be > 0 V");
  if (st) {
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  /* solver objects read their -snes_/-ksp_/-pc_ options now */
  if (DMSimCreate(PETSC_COMM_WORLD, a, &mo, &r->sim)) {
    free(r), free(a);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "could not set up the FE problem"));
  }
  if ((st = dm_options_check_unused())) {
    DMSimDestroy(&r->sim);
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  if (!dm_cli_rank() && (st = dm_output_mkdir(r->out.output_dir))) {
    DMSimDestroy(&r->sim);
    free(r), free(a);
    return dm_cli_fail(cmd, st);
  }
  PetscPrintf(PETSC_COMM_WORLD, "simulate: %d radial cells, %d unknowns, 0..%g V\n",
              (int)r->sim.ncells, (int)r->sim.ndofs, a->voltage_max);
  /* stops: the ramp and the reported voltages */
  const int ns = a->voltage_steps + a->voltage_report.n;
  double *stops = malloc(sizeof(double) * (size_t)ns);
  for (int k = 1; k <= a->voltage_steps; k++) stops[k - 1] = a->voltage_max * k / a->voltage_steps;
  for (int k = 0; k < a->voltage_report.n; k++) stops[a->voltage_steps + k] = a->voltage_report.v[k];
  qsort(stops, (size_t)ns, sizeof(double), cmp_d);
  dm_continuation cont;
  dm_continuation_defaults(&cont, a->voltage_max / a->voltage_steps);
  cont.min_step = so.min_step;
  PetscReal reached = 0;
  PetscBool ok = PETSC_FALSE;
  PetscErrorCode ierr = accept(r, 0.0, 0, r->sim.u);
  if (!ierr)
    ierr = DMContinuationRun(r->sim.snes, r->sim.u, &cont, 0.0, a->voltage_max, ns, stops,
                             set_voltage, accept, r, &reached, &ok);
  free(stops);
  int code = 0;
  if (ierr) code = dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "PETSc error %d during the solve", (int)ierr));
  if (!code && !dm_cli_rank()) {
    dm_outfile o;
    if (!(st = dm_outfile_open(&o, r->out.output_dir, "apex.csv", 1))) {
      fprintf(o.f, "voltage_V,apex_mm,newton_iterations,cone_apex_mm\n");
      for (int k = 0; k < r->nrows; k++)
        fprintf(o.f, "%.8g,%.8g,%d,%.8g\n", r->V[k], 1e3 * fabs(r->apex[k]), r->its[k], 1e3 * r->capex[k]);
      st = dm_outfile_commit(&o);
    }
    if (!st && !(st = dm_outfile_open(&o, r->out.output_dir, "summary.txt", 1))) {
      fprintf(o.f, "demorph %s simulate (axisymmetric FE, Q2 displacement and potential)\n", DEMORPH_VERSION);
      fprintf(o.f, "status: %s\n", ok ? "complete" : "stopped");
      if (!ok) fprintf(o.f, "stop_reason: Newton failed below the smallest step after %g V\n", (double)reached);
      dm_actuator_print(o.f, a);
      fprintf(o.f, "radial_cells: %d\nunknowns: %d\nwall_time_s: %.2f\n", (int)r->sim.ncells,
              (int)r->sim.ndofs, dm_cli_wtime() - r->t0);
      fprintf(o.f, "\n[steps] voltage_V newton apex_mm cone_apex_mm\n");
      for (int k = 0; k < r->nrows; k++)
        fprintf(o.f, "%g %d %.6f %.6f\n", r->V[k], r->its[k], 1e3 * fabs(r->apex[k]), 1e3 * r->capex[k]);
      st = dm_outfile_commit(&o);
    }
    if (!st && r->out.plots) {
      double *vk = malloc(sizeof(double) * (r->nrows + 1)), *zk = malloc(sizeof(double) * (r->nrows + 1)),
             *ck = malloc(sizeof(double) * (r->nrows + 1));
      for (int k = 0; k < r->nrows; k++)
        vk[k] = 1e-3 * r->V[k], zk[k] = 1e3 * fabs(r->apex[k]), ck[k] = 1e3 * r->capex[k];
      const dm_series s2[2] = {{r->nrows, vk, zk, "FE (axisymmetric)", 1, DM_LINE_SOLID},
                               {r->nrows, vk, ck, "closed-form cone", 2, DM_LINE_DASHED}};
      st = dm_plot_xy(r->out.output_dir, "apex.png", "Apex displacement", "voltage (kV)", "apex (mm)",
                      DM_LEGEND_TOP_LEFT, 2, s2);
      free(vk), free(zk), free(ck);
    }
    if (st) code = dm_cli_fail(cmd, st);
    else
      printf("results in %s/ (apex.csv, profile_*V.csv, summary.txt%s)\n", r->out.output_dir,
             r->out.plots ? ", apex.png" : "");
  }
  if (!code && !ok) {
    dm_error_set(DM_ERR_SOLVE, "Newton failed below -continuation_min_step after %g V; the last converged state is written and flagged", (double)reached);
    code = dm_cli_rank() ? 3 : dm_cli_fail(cmd, DM_ERR_SOLVE);
  }
  DMSimDestroy(&r->sim);
  free(r->V), free(r->apex), free(r->capex), free(r->its);
  free(r), free(a);
  return code;
}

const dm_command dm_cmd_simulate = {"simulate",
                                    "axisymmetric coupled FE: shape versus voltage with rings",
                                    NULL, sim_groups, run_simulate};
