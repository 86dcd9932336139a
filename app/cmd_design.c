/* demorph design: target shape -> electrode zones with active layers or
 * voltages; closed form, FE verification, FE refinement (adjoint + TAO),
 * final FE verification. */
#include "cli.h"
#include "demorph/design.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/summary.h"

#include <math.h>
#include <petscsys.h>
#include <petsctao.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
  char profile[DM_STR_MAX], shape[DM_STR_MAX], vars[DM_STR_MAX];
  double height, width, voltage, bmargin;
  int zones, max_it, passes;
  dm_reallist radii;
} design_opts;

#define OFF(f) offsetof(design_opts, f)
static const dm_optspec design_specs[] = {
    {"target_profile", DM_OPT_STRING, OFF(profile), "", "-", NULL,
     "target surface FILE.csv with columns r_mm,z_mm (height above the outer edge)"},
    {"target_shape", DM_OPT_STRING, OFF(shape), "", "-", NULL,
     "or a named target: cone|cap|paraboloid|gaussian"},
    {"target_height", DM_OPT_REAL, OFF(height), "0", "m", NULL, "height of the named target"},
    {"target_width", DM_OPT_REAL, OFF(width), "0", "m", NULL,
     "base radius of the named target (gaussian: standard deviation); 0: the electrode radius "
     "(gaussian: a third of it)"},
    {"design_voltage", DM_OPT_REAL, OFF(voltage), "3000", "V", NULL,
     "applied voltage (layers) or the largest zone voltage (voltages)"},
    {"design_zones", DM_OPT_INT, OFF(zones), "8", "-", NULL,
     "equal annular zones of the electrode"},
    {"design_zone_radii", DM_OPT_REALLIST, OFF(radii), "", "m", NULL,
     "outer radii of the zones r1,...,rN (rN = electrode radius), instead of -design_zones"},
    {"design_variables", DM_OPT_STRING, OFF(vars), "voltages", "-", "layers|voltages",
     "integer active layers per zone at one voltage, or one voltage per zone"},
    {"design_max_it", DM_OPT_INT, OFF(max_it), "30", "-", NULL,
     "most optimiser (TAO BLMVM) iterations per refinement"},
    {"design_search_passes", DM_OPT_INT, OFF(passes), "1", "-", NULL,
     "passes of the +-1 layer search (layers)"},
    {"design_breakdown_margin", DM_OPT_REAL, OFF(bmargin), "1", "-", NULL,
     "with -elastomer_breakdown_field: no zone's true field may exceed this fraction of Eb "
     "(zone voltages bounded; a target needing more is refused)"},
};
static const dm_optgroup design_options = {"Design", design_specs,
                                           sizeof design_specs / sizeof design_specs[0]};
static const dm_optgroup *const design_groups[] = {
    &design_options,       &dm_design3d_options, &dm_model3d_options,
    &dm_actuator_options,  &dm_voltage_options,  &dm_mesh_options,
    &dm_breakdown_options, &dm_output_options,   NULL};

enum { NCF = 401, NSTAGE = 4 };

typedef struct {
  const char *name;
  double rms, maxerr; /* m */
  int done;
} stage_t;

typedef struct {
  dm_outopts out;
  double t0;
  int nsolves, nnewton, ngrad;
  double t_eval; /* time in refinement objective + gradient */
  int nevals;
  stage_t st[NSTAGE];
  double *pr[3], *pz[3]; /* FE profiles (mm): closed form, refined/final */
  int pn[3];
  /* the best FE-evaluated design so far: what a stopped run writes */
  dm_design best;
  double best_rms;
  int have_best;
  char stop[512]; /* why the run stopped (exit 3); empty: complete */
  /* breakdown: options, the limit margin x Eb applies to, the final FE
   * state's largest true field per zone and its area stretch, zones whose
   * voltage bound the field set (and was reached) */
  dm_breakdown_opts bd;
  double bmargin;
  int have_zfield, nbound, bound[DM_LIST_MAX];
  double zE[DM_LIST_MAX], zA[DM_LIST_MAX];
  int have_free;
  double rms_free; /* RMS (m) of the refinement without the breakdown limit */
  char tao[160];   /* the optimiser's last stop reason, for summary.txt */
} run_t;

/* The largest voltage of zone j that keeps its true field below
 * margin x Eb: from the closed form at the zone's stretch, then tightened
 * by the FE fields (bounds_from_fe). Without Eb, vmax. */
static double zone_bound(const run_t *r, const dm_actuator *a, double stretch, double vmax)
{
  if (!(r->bd.Eb > 0)) return vmax;
  return fmin(vmax, dm_design_zone_vmax(a, stretch, &r->bd, r->bmargin));
}

/* After an optimisation: the FE true field of each zone (fe's state) against
 * margin x Eb; the bounds of zones beyond it shrink by the excess (the field
 * is proportional to the voltage at a given stretch). Returns how many. */
static PetscErrorCode bounds_from_fe(run_t *r, dm_design_fe *fe, const dm_design *d, int np,
                                     const double *p, double *hi, int *nover, int apply)
{
  double E[DM_LIST_MAX], A[DM_LIST_MAX];
  PetscFunctionBeginUser;
  *nover = 0;
  if (!(r->bd.Eb > 0)) PetscFunctionReturn(0);
  PetscCall(DemorphSimFieldZones(&fe->sim, NULL, &r->bd, d->nz, d->edge, E, A));
  for (int j = 0; j < np && j < d->nz; j++) {
    const double lim = r->bmargin * dm_breakdown_field(&r->bd, A[j]);
    if (E[j] > lim * (1 + 1e-6)) {
      hi[j] = fmin(hi[j], p[j] * lim / E[j] * (1 - 1e-4));
      (*nover)++;
      if (apply)
        PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                              "  zone %d: true field %.4g V/m above %.4g V/m: voltage bound %.1f "
                              "V\n",
                              j + 1, E[j], lim, hi[j]));
      else
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  zone %d: true field %.4g V/m above %.4g V/m\n",
                              j + 1, E[j], lim));
    }
  }
  PetscFunctionReturn(0);
}

static void tally(run_t *r, const dm_design_fe *fe)
{
  r->nsolves += fe->nsolves, r->nnewton += fe->nnewton, r->ngrad += fe->ngrad;
}

static PetscErrorCode keep_profile(run_t *r, int k, dm_design_fe *fe)
{
  PetscInt n;
  PetscReal *rr, *zz;
  PetscFunctionBeginUser;
  PetscCall(DemorphDesignFEProfile(fe, &n, &rr, &zz));
  free(r->pr[k]), free(r->pz[k]);
  r->pr[k] = malloc(sizeof(double) * (n + 1)), r->pz[k] = malloc(sizeof(double) * (n + 1));
  for (PetscInt i = 0; i < n; i++) r->pr[k][i] = 1e3 * rr[i], r->pz[k][i] = 1e3 * zz[i];
  r->pn[k] = (int)n;
  PetscCall(PetscFree2(rr, zz));
  PetscFunctionReturn(0);
}

static void report(run_t *r, int k, double rms, double maxerr, double H)
{
  r->st[k].rms = rms, r->st[k].maxerr = maxerr, r->st[k].done = 1;
  PetscPrintf(PETSC_COMM_WORLD, "%-28s RMS %.4f mm (%.2f %% of H), max %.4f mm (%.2f %%)  %.1f s\n",
              r->st[k].name, 1e3 * rms, 100 * rms / H, 1e3 * maxerr, 100 * maxerr / H,
              dm_cli_wtime() - r->t0);
}

/* parameters of a design: zone voltages, or the applied voltage */
static int design_params(const dm_design *d, int *chan, double *p)
{
  if (d->vars == DM_DESIGN_LAYERS) {
    chan[0] = 1, p[0] = d->voltage;
    return 1;
  }
  for (int i = 0; i < d->nz; i++) chan[i] = 1 + i, p[i] = d->volts[i];
  return d->nz;
}

/* Set up the FE problem of design d (its solver reads its options here). */
static PetscErrorCode fe_setup(const dm_actuator *base, const dm_meshopts *mo, const dm_target *t,
                               const dm_design *d, const run_t *r, dm_design_fe *fe)
{
  dm_actuator *a = malloc(sizeof *a);
  int chan[DM_LIST_MAX];
  double p[DM_LIST_MAX];
  PetscFunctionBeginUser;
  PetscCheck(a, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  *a = *base;
  const int np = design_params(d, chan, p);
  const dm_status st = dm_design_apply(d, a);
  const PetscErrorCode ierr =
      st ? 0 : DemorphDesignFECreate(a, mo, t, np, chan, a->voltage_steps, fe);
  free(a);
  PetscCheck(!st, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s", dm_error_message());
  PetscCall(ierr);
  fe->progress = 1, fe->t0 = r->t0;
  PetscFunctionReturn(0);
}

/* Solve the FE problem of design d: a ramp from zero, or Newton from the
 * state of `from` (same mesh) when given. */
static PetscErrorCode fe_solve(const dm_design *d, dm_design_fe *from, dm_design_fe *fe,
                               PetscBool *ok)
{
  int chan[DM_LIST_MAX];
  double p[DM_LIST_MAX];
  PetscFunctionBeginUser;
  const int np = design_params(d, chan, p);
  int same = 0;
  if (from) {
    /* same mesh and fields: the local vectors share their layout (the
     * electrodes, and with them the constrained dofs, may differ); checked
     * on every rank, else the ramp from the flat sheet */
    PetscInt n0, n1;
    Vec l0, l1;
    PetscCall(DMGetLocalVector(from->sim.dm, &l0));
    PetscCall(DMGetLocalVector(fe->sim.dm, &l1));
    PetscCall(VecGetLocalSize(l0, &n0));
    PetscCall(VecGetLocalSize(l1, &n1));
    same = n0 == n1;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &same, 1, MPI_INT, MPI_LAND,
                               PetscObjectComm((PetscObject)fe->sim.dm)));
    if (same) {
      PetscCall(VecSet(l0, 0.0));
      PetscCall(DMGlobalToLocal(from->sim.dm, from->sim.u, INSERT_VALUES, l0));
      PetscCall(VecCopy(l0, l1));
      PetscCall(DMLocalToGlobal(fe->sim.dm, l1, INSERT_VALUES, fe->sim.u));
    }
    PetscCall(DMRestoreLocalVector(from->sim.dm, &l0));
    PetscCall(DMRestoreLocalVector(fe->sim.dm, &l1));
  }
  if (from && same) {
    fe->sigma = from->sigma;
    /* should Newton fail from there, a coarser ramp (it cuts back itself) */
    fe->steps = fe->steps > 24 ? fe->steps / 3 : 8;
    for (int j = 0; j < np; j++) fe->p[j] = p[j];
  }
  PetscCall(DemorphDesignFESolve(fe, p, ok));
  PetscFunctionReturn(0);
}

static PetscErrorCode fe_of_design(const dm_actuator *base, const dm_meshopts *mo,
                                   const dm_target *t, const dm_design *d, dm_design_fe *from,
                                   const run_t *r, dm_design_fe *fe, PetscBool *ok)
{
  PetscFunctionBeginUser;
  PetscCall(fe_setup(base, mo, t, d, r, fe));
  PetscCall(fe_solve(d, from, fe, ok));
  PetscFunctionReturn(0);
}

/* d, FE-evaluated with RMS error rms (fe's state), is the best so far? Keep
 * it and its profile. */
static PetscErrorCode consider(run_t *r, const dm_design *d, dm_design_fe *fe)
{
  PetscFunctionBeginUser;
  if (!r->have_best || fe->rms < r->best_rms) {
    r->best = *d, r->best_rms = fe->rms, r->have_best = 1;
    PetscCall(keep_profile(r, 1, fe));
  }
  PetscFunctionReturn(0);
}

static double stage_err_closed_form(const dm_actuator *a, const dm_design *d, const dm_target *t,
                                    double *rr, double *zz, double *maxerr)
{
  dm_design_closed_form_profile(a, d, NCF, rr, zz);
  double s = 0, m = 0;
  for (int k = 0; k < NCF; k++) {
    const double e = zz[k] - dm_target_eval(t, rr[k], NULL);
    s += (k == 0 || k == NCF - 1 ? 0.5 : 1.0) * e * e, m = fmax(m, fabs(e));
  }
  *maxerr = m;
  return sqrt(s / (NCF - 1));
}

/* zone voltage of a design as design.csv states it */
static double zone_volts(const dm_design *d, int i)
{
  return d->vars == DM_DESIGN_LAYERS ? (d->layers[i] ? d->voltage : 0.0) : d->volts[i];
}

/* Rank 0: the files of design fin (the final one, or on a stopped run the
 * best so far, flagged in summary.txt and design.yaml). */
static dm_status write_outputs(run_t *r, const dm_actuator *a, const dm_meshopts *mo,
                               const dm_target *t, const dm_design *cf, const dm_design *fin,
                               const design_opts *o, const double *cfr, const double *cfz)
{
  dm_outfile f;
  const char *dir = r->out.output_dir;
  const int stopped = r->stop[0] != 0, fe_profile = r->pn[1] > 0;
  dm_status st = dm_outfile_open(&f, dir, "design.yaml", 1);
  if (st) return st;
  fprintf(f.f,
          "# demorph %s design (%s, %d zones): the complete actuator of the %s design.\n"
          "# Reproduce it with: demorph simulate -options_file design.yaml\n",
          DEMORPH_VERSION, o->vars, fin->nz, stopped ? "best" : "final");
  if (stopped)
    fprintf(f.f, "# STOPPED: the best design so far, not the refined one: %s\n", r->stop);
  dm_options_write_yaml(f.f, &dm_actuator_options, a, NULL);
  dm_options_write_yaml(f.f, &dm_voltage_options, a, NULL);
  /* the run's FE model, so that simulate reproduces the design's shape:
   * the stack's options instead of the per-layer rows */
  const int stacked = dm_meshopts_stacked(mo);
  dm_options_write_yaml(f.f, &dm_mesh_options, mo, stacked ? "mesh_layer_elements" : NULL);
  fprintf(f.f, "electrostatics: %s\n", dm_meshopts_prescribed(mo) ? "prescribed" : "coupled");
  if (stacked)
    fprintf(f.f, "mesh_stack_layout: %s\nmesh_stack_elements: %d\n", mo->stack_layout,
            mo->stack_elements);
  if ((st = dm_outfile_commit(&f))) return st;

  if ((st = dm_outfile_open(&f, dir, "design.csv", 1))) return st;
  fprintf(f.f, "zone,r_inner_mm,r_outer_mm,active_layers,voltage_V\n");
  for (int i = 0; i < fin->nz; i++)
    fprintf(f.f, "%d,%.6f,%.6f,%d,%.6f\n", i + 1, 1e3 * fin->edge[i], 1e3 * fin->edge[i + 1],
            fin->layers[i], zone_volts(fin, i));
  if ((st = dm_outfile_commit(&f))) return st;

  if (fe_profile) {
    if ((st = dm_outfile_open(&f, dir, "design_profile.csv", 1))) return st;
    fprintf(f.f, "r_mm,z_mm,target_z_mm\n");
    for (int i = 0; i < r->pn[1]; i++)
      fprintf(f.f, "%.8g,%.8g,%.8g\n", r->pr[1][i], r->pz[1][i],
              1e3 * dm_target_eval(t, 1e-3 * r->pr[1][i], NULL));
    if ((st = dm_outfile_commit(&f))) return st;
  }

  dm_summary sm;
  const double H = t->height;
  if ((st = dm_summary_begin(&sm, dir, "design", "inverse design, axisymmetric FE"))) return st;
  fprintf(sm.f, "target: %s\ntarget_height_mm: %.6f\ndesign_variables: %s\nzones: %d\n",
          *o->profile ? o->profile : o->shape, 1e3 * H, o->vars, fin->nz);
  fprintf(sm.f, "design_voltage_V: %g\n", o->voltage);
  dm_actuator_print(sm.f, a);
  dm_meshopts_print_model(sm.f, mo);
  dm_summary_section(&sm, "result");
  fprintf(sm.f, "applied_voltage_V: %.6f\n", fin->voltage);
  if (r->tao[0]) fprintf(sm.f, "optimiser: %s\n", r->tao);
  fprintf(sm.f, "# stages: stage rms_mm rms_pct_of_height max_mm max_pct_of_height\n");
  static const char *const key[NSTAGE] = {"closed_form", "fe_of_closed_form", "fe_refined",
                                          "fe_final"};
  for (int k = 0; k < NSTAGE; k++)
    if (r->st[k].done)
      fprintf(sm.f, "%s %.6f %.4f %.6f %.4f\n", key[k], 1e3 * r->st[k].rms, 100 * r->st[k].rms / H,
              1e3 * r->st[k].maxerr, 100 * r->st[k].maxerr / H);
  fprintf(sm.f, "# zones: zone r_inner_mm r_outer_mm closed_form_layers closed_form_voltage_V "
                "final_layers final_voltage_V\n");
  for (int i = 0; i < fin->nz; i++)
    fprintf(sm.f, "zone%d %.4f %.4f %d %.3f %d %.3f\n", i + 1, 1e3 * fin->edge[i],
            1e3 * fin->edge[i + 1], cf->layers[i], zone_volts(cf, i), fin->layers[i],
            zone_volts(fin, i));
  if (r->have_zfield) {
    fprintf(sm.f,
            "# zone fields (final FE state, away from electrode edges): zone "
            "closed_form_true_field_V_per_m fe_true_field_V_per_m%s\n",
            r->bd.Eb > 0 ? " limit_V_per_m margin" : "");
    for (int i = 0; i < fin->nz; i++) {
      fprintf(sm.f, "field%d %.6g %.6g", i + 1, dm_design_zone_field(a, cf, i, NULL), r->zE[i]);
      if (r->bd.Eb > 0) {
        const double lim = r->bmargin * dm_breakdown_field(&r->bd, r->zA[i]);
        fprintf(sm.f, " %.6g %.4f", lim, r->zE[i] > 0 ? lim / r->zE[i] : INFINITY);
      }
      fprintf(sm.f, "\n");
    }
    if (r->bd.Eb > 0) {
      int over = 0;
      for (int i = 0; i < fin->nz; i++)
        over += r->zE[i] > r->bmargin * dm_breakdown_field(&r->bd, r->zA[i]) * (1 + 1e-6);
      fprintf(sm.f, "breakdown_limit: %g x Eb, Eb = %g V/m (exponent %g)\n", r->bmargin, r->bd.Eb,
              r->bd.exponent);
      fprintf(sm.f, "breakdown_zones_at_bound:");
      for (int k = 0; k < r->nbound; k++) fprintf(sm.f, " %d", r->bound[k] + 1);
      fprintf(sm.f, "%s\n", r->nbound ? "" : " none");
      fprintf(sm.f, "breakdown: %s\n", over ? "exceeded in the final FE state" : "respected");
      if (r->have_free && r->st[3].done)
        fprintf(sm.f,
                "breakdown_shape_cost: RMS %.6f mm without the limit, %.6f mm with it (%+.4f %% "
                "of the height)\n",
                1e3 * r->rms_free, 1e3 * r->st[3].rms, 100 * (r->st[3].rms - r->rms_free) / H);
    }
  }
  fprintf(sm.f, "fe_solves: %d\nnewton_iterations: %d\nadjoint_gradients: %d\n", r->nsolves,
          r->nnewton, r->ngrad);
  if (r->nevals) fprintf(sm.f, "time_per_objective_and_gradient_s: %.3f\n", r->t_eval / r->nevals);
  fprintf(sm.f, "cpu_time_s: %.2f\n", (double)clock() / CLOCKS_PER_SEC);
  if (stopped && !fe_profile)
    fprintf(sm.f, "note: no FE state: design.csv holds the closed-form design, not FE-verified\n");
  const char *files[6];
  int nf = 0;
  files[nf++] = "design.yaml", files[nf++] = "design.csv";
  if (fe_profile) files[nf++] = "design_profile.csv";
  if (r->out.plots) files[nf++] = "design_profile.png", files[nf++] = "electrodes.png";
  if ((st = dm_summary_end(&sm, nf, files, stopped, r->stop, dm_cli_wtime() - r->t0))) return st;
  if (!r->out.plots) return DM_OK;

  /* profiles */
  double tr[NCF], tz[NCF], cr[NCF], cz[NCF];
  for (int k = 0; k < NCF; k++) {
    tr[k] = 1e3 * a->radius * k / (NCF - 1);
    tz[k] = 1e3 * dm_target_eval(t, 1e-3 * tr[k], NULL);
    cr[k] = 1e3 * cfr[k], cz[k] = 1e3 * cfz[k];
  }
  /* a one-point series draws nothing: headroom for the legend */
  double hx = 0, hy = 1.45 * 1e3 * t->height;
  dm_series s[5] = {
      {NCF, tr, tz, "target", 0, DM_LINE_SOLID},
      {NCF, cr, cz, "closed-form design", 3, DM_LINE_DASHED},
      {r->pn[0], r->pr[0], r->pz[0], "FE of the closed-form design", 1, DM_LINE_SOLID},
      {r->pn[1], r->pr[1], r->pz[1],
       stopped ? "FE of the best design so far" : "FE of the refined design", 2, DM_LINE_SOLID},
      {1, &hx, &hy, NULL, 0, DM_LINE_SOLID}};
  int ns = 0;
  dm_series shown[5];
  for (int k = 0; k < 5; k++)
    if (s[k].n > 0) shown[ns++] = s[k];
  char title[DM_STR_MAX + 64];
  snprintf(title, sizeof title, "Inverse design (%s, %d zones)%s", o->vars, fin->nz,
           stopped ? ", stopped" : "");
  if ((st = dm_plot_xy(dir, "design_profile.png", title, "r (mm)", "height above the rim (mm)",
                       DM_LEGEND_TOP_RIGHT, ns, shown)))
    return st;
  /* electrodes: one segment per electrode at its interface */
  const int ne = a->n_electrodes;
  dm_series *es = calloc((size_t)ne + 3, sizeof *es);
  double *xy = malloc(sizeof(double) * 4 * ((size_t)ne + 3));
  if (!es || !xy) {
    free(es), free(xy);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  int gl = 0, hl = 0;
  for (int k = 0; k < ne; k++) {
    const dm_electrode *e = &a->electrodes[k];
    double *x = xy + 4 * k, *y = x + 2;
    x[0] = 1e3 * e->r_inner, x[1] = 1e3 * e->r_outer, y[0] = y[1] = e->interface;
    const int hv = e->channel != 0;
    es[k] = (dm_series){2, x, y, NULL, hv ? 2 + (e->channel - 1) % 6 : 0, DM_LINE_SOLID};
    if (!hv && !gl++) es[k].label = "ground";
    if (hv && !hl++) es[k].label = "high voltage";
  }
  /* the stack's faces (grey, dashed) */
  double *x = xy + 4 * ne, *y = x + 2;
  x[0] = 0, x[1] = 1e3 * a->radius, y[0] = y[1] = 0;
  double *x2 = xy + 4 * (ne + 1), *y2 = x2 + 2;
  x2[0] = 0, x2[1] = 1e3 * a->radius, y2[0] = y2[1] = a->layers;
  es[ne] = (dm_series){2, x, y, "sheet faces", 6, DM_LINE_DASHED};
  es[ne + 1] = (dm_series){2, x2, y2, NULL, 6, DM_LINE_DASHED};
  double hy2 = 1.45 * a->layers;
  es[ne + 2] = (dm_series){1, x2, &hy2, NULL, 0, DM_LINE_SOLID};
  st = dm_plot_xy(
      dir, "electrodes.png", "Electrodes: interface and radii (high voltage coloured by channel)",
      "r (mm, undeformed)", "interface (0 = bottom face)", DM_LEGEND_TOP_RIGHT, ne + 3, es);
  free(es), free(xy);
  return st;
}

/* an error before any output: rank 0 says it, every rank exits alike */
static int fail_quiet(const char *cmd, dm_status st)
{
  if (!dm_cli_rank()) return dm_cli_fail(cmd, st);
  return st == DM_ERR_INPUT ? 2 : st == DM_ERR_SOLVE ? 3 : 1;
}

/* A stage could not finish: the run goes on to write the best design so far
 * and ends with exit 3. */
static void stop_at(run_t *r, const char *fmt, const char *what)
{
  if (!r->stop[0]) snprintf(r->stop, sizeof r->stop, fmt, what);
}

/* The optimiser's stop reason, converged or not, for summary.txt */
static void opt_reason(run_t *r, const dm_design_fe *fe)
{
  snprintf(r->tao, sizeof r->tao, "TAO %s",
           TaoConvergedReasons ? TaoConvergedReasons[fe->tao_reason] : "?");
}

/* TAO stopped without converging: its reason, for the stop message */
static const char *tao_why(const dm_design_fe *fe)
{
  static char why[160];
  snprintf(why, sizeof why, "the optimiser stopped (TAO %s%s)",
           TaoConvergedReasons ? TaoConvergedReasons[fe->tao_reason] : "failure",
           fe->tao_reason == TAO_DIVERGED_MAXITS ? ": -design_max_it reached, raise it" : "");
  return why;
}

/* Stage 3 for -design_variables voltages: TAO over the zone voltages from
 * the state of stage 2. fin gets the design of the state TAO leaves. */
static PetscErrorCode refine_voltages(run_t *r, const design_opts *o, dm_design_fe *fe,
                                      dm_design *fin)
{
  double lo[DM_LIST_MAX], hi[DM_LIST_MAX], p[DM_LIST_MAX], J;
  int chan[DM_LIST_MAX];
  PetscBool ok;
  PetscFunctionBeginUser;
  const int np = design_params(fin, chan, p);
  for (int j = 0; j < np; j++)
    lo[j] = 0, hi[j] = zone_bound(r, &fe->sim.act, fin->stretch[j], o->voltage);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "stage 3: FE refinement of %d zone voltages (TAO BLMVM, adjoint "
                        "gradients)\n",
                        np));
  const double te = MPI_Wtime();
  const int g0 = fe->ngrad;
  /* with a breakdown field: first without it (the shape error the
   * constraint costs is measured against that optimum), then within the
   * closed-form bounds, tightened while a zone's FE field exceeds
   * margin x Eb (a few passes) */
  if (r->bd.Eb > 0) {
    double hfree[DM_LIST_MAX];
    for (int j = 0; j < np; j++) hfree[j] = o->voltage;
    PetscCall(DemorphDesignFEOptimise(fe, p, lo, hfree, o->max_it, &ok));
    opt_reason(r, fe);
    PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
    r->rms_free = fe->rms, r->have_free = 1;
    for (int j = 0; j < np; j++) p[j] = fe->p[j];
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  without the breakdown limit: RMS %.4f mm\n",
                          1e3 * fe->rms));
    int nover;
    double hfe[DM_LIST_MAX];
    for (int j = 0; j < np; j++) hfe[j] = o->voltage;
    PetscCall(bounds_from_fe(r, fe, fin, np, fe->p, hfe, &nover, 0));
    /* within the limit already: that optimum is the design; otherwise the
     * closed-form bounds (the free optimum's fields, scaled, would bound
     * the zones tighter than they need: the other zones move too) */
    if (!nover)
      for (int j = 0; j < np; j++) hi[j] = o->voltage;
  }
  for (int pass = 0; pass < 6; pass++) {
    int inside = 1;
    for (int j = 0; j < np; j++) inside &= p[j] <= hi[j];
    if (r->have_free && inside && pass == 0) break; /* the free optimum respects the limit */
    /* start inside the bounds: the optimiser counts the state held as its
     * best point so far */
    for (int j = 0; j < np; j++) p[j] = fmin(p[j], hi[j]);
    if (!inside) {
      PetscBool sok;
      PetscCall(DemorphDesignFESolve(fe, p, &sok));
      if (!sok) break;
    }
    PetscCall(DemorphDesignFEOptimise(fe, p, lo, hi, o->max_it, &ok));
    opt_reason(r, fe);
    int nover;
    PetscCall(bounds_from_fe(r, fe, fin, np, fe->p, hi, &nover, 1));
    if (!nover) break;
    for (int j = 0; j < np; j++) p[j] = fe->p[j];
  }
  r->nbound = 0;
  for (int j = 0; j < np; j++)
    if (r->bd.Eb > 0 && hi[j] < o->voltage && fe->p[j] > hi[j] * (1 - 1e-3))
      r->bound[r->nbound++] = j;
  r->nevals += fe->ngrad - g0, r->t_eval += MPI_Wtime() - te;
  /* the design of the state held (TAO's best point when it was re-solved) */
  for (int j = 0; j < np; j++) fin->volts[j] = fe->p[j];
  PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
  PetscCall(consider(r, fin, fe));
  report(r, 2, fe->rms, fe->maxerr, fe->t->height);
  if (!ok) stop_at(r, "stage 3: %s; the best design evaluated is written", tao_why(fe));
  PetscFunctionReturn(0);
}

/* Stage 3 for -design_variables layers: the relaxed problem (all layers, a
 * voltage per zone), rounded to layers, a +-1 layer search, then the
 * applied voltage. fe holds the state of stage 2 and is destroyed. */
static PetscErrorCode refine_layers(run_t *r, const dm_actuator *a, const dm_meshopts *mo,
                                    const dm_target *t, const design_opts *o, const dm_design *cf,
                                    dm_design_fe *fe, dm_design *fin)
{
  const double H = t->height;
  const int nmax = a->active_layers;
  double lo[DM_LIST_MAX], hi[DM_LIST_MAX], p[DM_LIST_MAX], J;
  int chan[DM_LIST_MAX];
  dm_design_fe fe2;
  PetscBool ok;
  PetscFunctionBeginUser;
  dm_design rel = *cf;
  rel.vars = DM_DESIGN_VOLTAGES;
  for (int i = 0; i < rel.nz; i++) rel.layers[i] = nmax;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "stage 3a: relaxed refinement (all %d layers, a voltage per zone)\n",
                        nmax));
  PetscCall(fe_of_design(a, mo, t, &rel, fe, r, &fe2, &ok));
  tally(r, fe);
  PetscCall(DemorphDesignFEDestroy(fe));
  if (!ok) {
    tally(r, &fe2);
    PetscCall(DemorphDesignFEDestroy(&fe2));
    stop_at(r, "stage 3a: %s; the FE-verified closed-form design is written",
            "no FE equilibrium for the relaxed design (every layer active)");
    PetscFunctionReturn(0);
  }
  const int np = design_params(&rel, chan, p);
  for (int j = 0; j < np; j++)
    lo[j] = 0, hi[j] = zone_bound(r, &fe2.sim.act, cf->stretch[j], o->voltage);
  const int g0 = fe2.ngrad;
  const double ta = MPI_Wtime();
  PetscCall(DemorphDesignFEOptimise(&fe2, p, lo, hi, o->max_it, &ok));
  opt_reason(r, &fe2);
  r->nevals += fe2.ngrad - g0, r->t_eval += MPI_Wtime() - ta;
  /* the relaxed optimum's voltages, as layers: n_i ~ n (V_i / V)^2 (also
   * from TAO's best point when it did not converge: a start for the search) */
  for (int i = 0; i < rel.nz; i++) {
    const long n = lround(nmax * pow(fe2.p[i] / o->voltage, 2));
    fin->layers[i] = (int)(n < 0 ? 0 : n > nmax ? nmax : n);
  }
  PetscCall(DemorphDesignFEObjective(&fe2, &J, NULL));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  relaxed optimum: RMS %.4f mm (%.2f %%)%s\n",
                        1e3 * fe2.rms, 100 * fe2.rms / H, ok ? "" : " (optimiser stopped)"));
  if (!ok)
    stop_at(r, "stage 3a (relaxed voltages): %s; the best layers evaluated are written",
            tao_why(&fe2));
  /* the rounded layers, then +-1 per zone while it helps */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "stage 3b: integer layers, +-1 local search\n"));
  PetscCall(fe_of_design(a, mo, t, fin, &fe2, r, fe, &ok));
  tally(r, &fe2);
  PetscCall(DemorphDesignFEDestroy(&fe2));
  if (!ok) {
    tally(r, fe);
    PetscCall(DemorphDesignFEDestroy(fe));
    stop_at(r, "stage 3b: %s; the FE-verified closed-form design is written",
            "no FE equilibrium for the rounded layers");
    PetscFunctionReturn(0);
  }
  PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
  double best = fe->rms;
  PetscCall(consider(r, fin, fe));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  rounded layers: RMS %.4f mm  %.1f s\n", 1e3 * best,
                        dm_cli_wtime() - r->t0));
  for (int pass = 0; pass < o->passes; pass++) {
    int improved = 0;
    /* each zone in turn, its first change that helps kept */
    for (int i = 0; i < fin->nz; i++)
      for (int dn = -1, kept = 0; dn <= 1 && !kept; dn += 2) {
        dm_design c = *fin;
        c.layers[i] += dn;
        if (c.layers[i] < 0 || c.layers[i] > nmax) continue;
        PetscBool cok;
        PetscCall(fe_of_design(a, mo, t, &c, fe, r, &fe2, &cok));
        if (cok) PetscCall(DemorphDesignFEObjective(&fe2, &J, NULL));
        PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                              "  zone %d: %d -> %d layers: RMS %.4f mm%s  %.1f s\n", i + 1,
                              fin->layers[i], c.layers[i], cok ? 1e3 * fe2.rms : NAN,
                              cok && fe2.rms < best ? " (kept)" : "", dm_cli_wtime() - r->t0));
        if (cok && fe2.rms < best) {
          best = fe2.rms, *fin = c, improved = kept = 1;
          PetscCall(consider(r, fin, &fe2));
          tally(r, fe);
          PetscCall(DemorphDesignFEDestroy(fe));
          *fe = fe2;
        } else {
          tally(r, &fe2);
          PetscCall(DemorphDesignFEDestroy(&fe2));
        }
      }
    if (!improved) break;
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "stage 3c: applied voltage for these layers\n"));
  const double tc = MPI_Wtime();
  const int g1 = fe->ngrad;
  /* the applied voltage: every active zone's breakdown bound */
  hi[0] = o->voltage;
  for (int i = 0; i < fin->nz; i++)
    if (fin->layers[i] > 0) hi[0] = zone_bound(r, a, cf->stretch[i], hi[0]);
  lo[0] = fmin(0.5 * o->voltage, hi[0]), p[0] = fmin(fin->voltage, hi[0]);
  PetscCall(DemorphDesignFEOptimise(fe, p, lo, hi, o->max_it, &ok));
  opt_reason(r, fe);
  r->nevals += fe->ngrad - g1, r->t_eval += MPI_Wtime() - tc;
  fin->voltage = fe->p[0];
  PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
  PetscCall(consider(r, fin, fe));
  report(r, 2, fe->rms, fe->maxerr, H);
  if (!ok)
    stop_at(r, "stage 3c (applied voltage): %s; the best design evaluated is written", tao_why(fe));
  tally(r, fe);
  PetscCall(DemorphDesignFEDestroy(fe));
  PetscFunctionReturn(0);
}

/* Stages 2-4 from the stage-2 problem fe (set up, not solved). On return
 * r->best holds the design to write (the final one, or the best so far
 * with r->stop saying why the run stopped). */
static PetscErrorCode design_fe_stages(run_t *r, const dm_actuator *a, const dm_meshopts *mo,
                                       const dm_target *t, const design_opts *o,
                                       const dm_design *cf, dm_design_fe *fe)
{
  const double H = t->height;
  PetscBool ok;
  double J;
  dm_design fin = *cf;
  PetscFunctionBeginUser;
  /* 2: FE of the closed-form design */
  PetscCall(
      PetscPrintf(PETSC_COMM_WORLD, "stage 2: FE of the closed-form design (ramp from 0 V)\n"));
  PetscCall(fe_solve(cf, NULL, fe, &ok));
  if (!ok) {
    tally(r, fe);
    PetscCall(DemorphDesignFEDestroy(fe));
    r->best = *cf;
    stop_at(r, "stage 2: %s; the closed-form design is written, not FE-verified",
            "no FE equilibrium for the closed-form design (the ramp from 0 V failed)");
    PetscFunctionReturn(0);
  }
  PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
  report(r, 1, fe->rms, fe->maxerr, H);
  PetscCall(keep_profile(r, 0, fe));
  PetscCall(consider(r, cf, fe));
  /* 3: refinement */
  if (cf->vars == DM_DESIGN_VOLTAGES) {
    PetscCall(refine_voltages(r, o, fe, &fin));
    tally(r, fe);
    PetscCall(DemorphDesignFEDestroy(fe));
  } else
    PetscCall(refine_layers(r, a, mo, t, o, cf, fe, &fin));
  /* 4: the design to write, from scratch, as `demorph simulate` runs it */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "stage 4: final FE verification (ramp from 0 V)\n"));
  dm_design_fe fv;
  PetscCall(fe_of_design(a, mo, t, &r->best, NULL, r, &fv, &ok));
  if (ok) {
    PetscCall(DemorphDesignFEObjective(&fv, &J, NULL));
    report(r, 3, fv.rms, fv.maxerr, H);
    PetscCall(keep_profile(r, 1, &fv));
    /* the true field of every zone in the final state */
    PetscCall(DemorphSimFieldZones(&fv.sim, NULL, &r->bd, r->best.nz, r->best.edge, r->zE, r->zA));
    r->have_zfield = 1;
  } else
    stop_at(r, "stage 4: %s; the design is written with the FE state the refinement reached",
            "no FE equilibrium for the final design from 0 V (the ramp failed)");
  tally(r, &fv);
  PetscCall(DemorphDesignFEDestroy(&fv));
  PetscFunctionReturn(0);
}

/* The FE model of every FE problem of the run, decided once: with layer
 * counts as the variables the zones' electrodes end at different radii in
 * different layers (the rule of dm_meshopts_choose_model gives the coupled
 * potential), with voltages every zone drives the whole active block (the
 * prescribed field on the conforming stack; each zone's channel set on its
 * own) */
static dm_status design_model(const design_opts *o, const dm_actuator *a, dm_meshopts *mo)
{
  if (!strcmp(o->vars, "layers") && !strcmp(mo->electrostatics, "auto") &&
      !dm_options_given("mesh_stack_layout") && !dm_options_given("mesh_stack_elements")) {
    snprintf(mo->electrostatics, sizeof mo->electrostatics, "coupled");
    snprintf(mo->model_reason, sizeof mo->model_reason,
             "auto: the zones' layer counts are the design variables (the active layers' "
             "electrodes end at different radii), so the potential is solved");
    return DM_OK;
  }
  return dm_meshopts_choose_model(a, mo);
}

static int run_design(int npos, char **pos)
{
  const char *cmd = "design";
  dm_actuator *a = calloc(1, sizeof *a);
  run_t *r = calloc(1, sizeof *r);
  dm_meshopts mo = {0};
  design_opts o;
  dm_target t = {0};
  dm_design cf;
  dm_status st;
  if (!a || !r) {
    free(a), free(r);
    return fail_quiet(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  }
  memset(&o, 0, sizeof o), memset(&cf, 0, sizeof cf);
  r->t0 = dm_cli_wtime();
  r->st[0].name = "1 closed-form", r->st[1].name = "2 FE of closed-form";
  r->st[2].name = "3 FE refined", r->st[3].name = "4 final FE verification";
  if (npos)
    st = dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
  else if (!(st = dm_actuator_from_options(a)) && !(st = dm_options_read(&dm_mesh_options, &mo)) &&
           !(st = dm_options_read(&design_options, &o)) &&
           !(st = dm_options_read(&dm_breakdown_options, &r->bd)) &&
           !(st = dm_breakdown_check(&r->bd)))
    st = dm_cli_read_output(cmd, &r->out);
  r->bmargin = o.bmargin;
  if (!st && !(o.bmargin > 0 && o.bmargin <= 1))
    st = dm_error_set(DM_ERR_INPUT, "option -design_breakdown_margin: must be in (0, 1] (got %g)",
                      o.bmargin);
  /* -dimension 3: the metric design (cmd_design3d.c); the 2D design keeps
   * its mesh options as they were (the 3D table's defaults unread) */
  dm_meshopts m3 = mo;
  if (!st) st = dm_options_read(&dm_model3d_options, &m3);
  if (!st && m3.dimension == 3 && (o.max_it < 0 || o.max_it > 1000))
    st = dm_error_set(DM_ERR_INPUT, "option -design_max_it: %d is outside 0..1000", o.max_it);
  if (!st && m3.dimension == 3) {
    const dm_design3d_common c = {o.shape,   o.profile, o.vars, o.height, o.width,
                                  o.voltage, o.max_it,  &r->bd, o.bmargin};
    const int code = dm_cli_design3d(a, &m3, &c, &r->out, r->t0);
    free(a), free(r);
    return code;
  }
  /* the 2D design's FE model (docs/fe_model.md): -electrostatics and the
   * stack's options of the 3D table, the rule for the rest */
  if (!st) {
    snprintf(mo.electrostatics, sizeof mo.electrostatics, "%s", m3.electrostatics);
    snprintf(mo.stack_layout, sizeof mo.stack_layout, "%s", m3.stack_layout);
    mo.stack_elements = m3.stack_elements;
    st = design_model(&o, a, &mo);
  }
  if (!st) st = dm_meshopts_check(&mo);
  if (!st && !*o.profile == !*o.shape)
    st = dm_error_set(DM_ERR_INPUT, "give one of -target_profile FILE.csv or -target_shape "
                                    "cone|cap|paraboloid|gaussian");
  if (!st && !(o.voltage > 0 && isfinite(o.voltage)))
    st = dm_error_set(DM_ERR_INPUT, "option -design_voltage: must be > 0 V (got %g)", o.voltage);
  if (!st && (o.max_it < 0 || o.max_it > 1000))
    st = dm_error_set(DM_ERR_INPUT, "option -design_max_it: %d is outside 0..1000", o.max_it);
  if (!st && (o.passes < 0 || o.passes > 100))
    st = dm_error_set(DM_ERR_INPUT, "option -design_search_passes: %d is outside 0..100", o.passes);
  /* 0 (the default) means the electrode radius; a negative width is an error,
   * not the default (it was replaced silently) */
  if (!st && (o.width < 0 || !isfinite(o.width)))
    st =
        dm_error_set(DM_ERR_INPUT,
                     "option -target_width: must be > 0 m, or 0 for the default (got %g)", o.width);
  if (!st) {
    if (*o.profile)
      st = dm_target_read_csv(o.profile, a->radius, &t);
    else {
      const double W = o.width > 0 ? o.width
                                   : (!strcmp(o.shape, "gaussian") ? a->electrode_radius / 3
                                                                   : a->electrode_radius);
      st = dm_target_shape(o.shape, o.height, W, a->radius, &t);
    }
  }
  cf.vars = !strcmp(o.vars, "layers") ? DM_DESIGN_LAYERS : DM_DESIGN_VOLTAGES;
  if (!st && o.radii.n && dm_options_given("design_zones"))
    PetscPrintf(PETSC_COMM_WORLD,
                "demorph design: warning: -design_zone_radii (%d zones) overrides "
                "-design_zones %d (give one)\n",
                o.radii.n, o.zones);
  if (!st) st = dm_design_zones(a, o.zones, &o.radii, 2 * mo.radial_size, &cf);
  if (!st) {
    const double tp = dm_target_turning_point(&t);
    if (tp >= 0)
      PetscPrintf(PETSC_COMM_WORLD,
                  "demorph design: warning: the target is not monotone (its slope changes sign "
                  "at r = %.3f mm). The stretch sets |dz/dr| only, not its sign: the design "
                  "matches the mean |slope| of each zone and the sheet bends one way, so the "
                  "shape comes out monotone and the errors show what is out of reach.\n",
                  1e3 * tp);
    st = dm_design_closed_form(a, &t, o.voltage, &cf);
    /* a target that needs more than margin x Eb in some zone: before any FE solve */
    if (!st) st = dm_design_breakdown_check(a, &cf, &r->bd, o.bmargin);
  }
  /* the solver and the optimiser read their options now: a bad value or a
   * misspelt name is an input error before the first solve */
  dm_design_fe fe;
  int have_fe = 0;
  if (!st) {
    PetscErrorCode ierr = fe_setup(a, &mo, &t, &cf, r, &fe);
    have_fe = !ierr;
    if (!ierr) {
      Tao probe;
      ierr = TaoCreate(PETSC_COMM_WORLD, &probe);
      if (!ierr) ierr = TaoSetType(probe, TAOBLMVM);
      if (!ierr) ierr = TaoSetFromOptions(probe);
      TaoDestroy(&probe);
    }
    if (ierr) st = dm_cli_petsc_status(ierr, "setting up the FE problem and the optimiser");
  }
  if (!st) st = dm_options_check_unused_ex(DM_CHECK_SKIP_PETSC_LAZY);
  if (!st && !dm_cli_rank()) st = dm_output_mkdir(r->out.output_dir);
  if (st) {
    if (have_fe) DemorphDesignFEDestroy(&fe);
    dm_target_free(&t);
    free(a), free(r);
    return fail_quiet(cmd, st);
  }
  const double H = t.height;
  PetscPrintf(PETSC_COMM_WORLD, "design: %s, %d zones, target height %.4f mm, %.6g V\n", o.vars,
              cf.nz, 1e3 * H, o.voltage);
  for (int i = 0; i < cf.nz; i++)
    PetscPrintf(PETSC_COMM_WORLD,
                "  zone %d  %.3f..%.3f mm  slope %.4f  stretch %.4f  layers %d  voltage %.1f V\n",
                i + 1, 1e3 * cf.edge[i], 1e3 * cf.edge[i + 1], cf.slope[i], cf.stretch[i],
                cf.layers[i], cf.vars == DM_DESIGN_LAYERS ? o.voltage : cf.volts[i]);
  double cfr[NCF], cfz[NCF], me;
  const double e1 = stage_err_closed_form(a, &cf, &t, cfr, cfz, &me);
  report(r, 0, e1, me, H);

  int code = 0;
  const PetscErrorCode ierr = design_fe_stages(r, a, &mo, &t, &o, &cf, &fe);
  if (ierr)
    code = fail_quiet(cmd, dm_cli_petsc_status(ierr, "during the design"));
  else {
    st = DM_OK;
    if (!dm_cli_rank()) {
      dm_actuator *af = malloc(sizeof *af);
      if (!af)
        st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
      else {
        *af = *a;
        st = dm_design_apply(&r->best, af);
        if (!st) st = write_outputs(r, af, &mo, &t, &cf, &r->best, &o, cfr, cfz);
        free(af);
      }
    }
    /* rank 0's outcome decides every rank's exit code */
    int stw = (int)st;
    MPI_Bcast(&stw, 1, MPI_INT, 0, PETSC_COMM_WORLD);
    if (stw)
      code = fail_quiet(cmd, (dm_status)stw);
    else if (r->stop[0])
      code = fail_quiet(cmd, dm_error_set(DM_ERR_SOLVE, "%s", r->stop));
    else if (!dm_cli_rank())
      printf("results in %s/ (design.yaml, design.csv, design_profile.csv, summary.txt%s)\n",
             r->out.output_dir, r->out.plots ? ", design_profile.png, electrodes.png" : "");
  }
  if (dm_options_check_unused())
    PetscPrintf(PETSC_COMM_WORLD, "demorph design: warning: %s\n", dm_error_message());
  for (int k = 0; k < 3; k++) free(r->pr[k]), free(r->pz[k]);
  dm_target_free(&t);
  free(a), free(r);
  return code;
}

const dm_command dm_cmd_design = {"design",
                                  "inverse design: target shape -> electrode zones, layers or "
                                  "voltages (closed form, FE-refined)",
                                  NULL, design_groups, run_design};
