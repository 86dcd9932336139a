/* demorph cone: the closed-form cone model (stretch, apex, profiles, force). */
#include "cli.h"
#include "compare.h"
#include "demorph/actuator.h"
#include "demorph/blas.h"
#include "demorph/cone.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/summary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
  double fm_vmax, fm_dmax;
  int fm_vsteps, fm_dsteps, profile_points;
} cone_opts;

#define OFF(f) offsetof(cone_opts, f)
static const dm_optspec cone_specs[] = {
    {"forcemap_voltage_max", DM_OPT_REAL, OFF(fm_vmax), "2500", "V", NULL,
     "force map: highest voltage"},
    {"forcemap_voltage_steps", DM_OPT_INT, OFF(fm_vsteps), "50", "-", NULL,
     "force map: voltage intervals (50 V steps by default)"},
    {"forcemap_displacement_max", DM_OPT_REAL, OFF(fm_dmax), "10e-3", "m", NULL,
     "force map: largest apex displacement"},
    {"forcemap_displacement_steps", DM_OPT_INT, OFF(fm_dsteps), "100", "-", NULL,
     "force map: displacement intervals"},
    {"profile_points", DM_OPT_INT, OFF(profile_points), "101", "-", NULL,
     "points per written profile"},
};
static const dm_optgroup cone_options = {"Cone model and force map", cone_specs,
                                         sizeof cone_specs / sizeof cone_specs[0]};
static const dm_optgroup *const cone_groups[] = {&dm_actuator_options, &dm_voltage_options,
                                                 &cone_options,        &dm_compare_options,
                                                 &dm_output_options,   NULL};

static dm_status check_opts(const cone_opts *o)
{
  if (!(o->fm_vmax >= 0.0))
    return dm_error_set(DM_ERR_INPUT, "option -forcemap_voltage_max: must be >= 0 V (got %g)",
                        o->fm_vmax);
  if (!(o->fm_dmax >= 0.0))
    return dm_error_set(DM_ERR_INPUT, "option -forcemap_displacement_max: must be >= 0 m (got %g)",
                        o->fm_dmax);
  if (o->fm_vsteps < 1 || o->fm_vsteps > 10000)
    return dm_error_set(DM_ERR_INPUT, "option -forcemap_voltage_steps: %d is outside 1..10000",
                        o->fm_vsteps);
  if (o->fm_dsteps < 1 || o->fm_dsteps > 10000)
    return dm_error_set(DM_ERR_INPUT, "option -forcemap_displacement_steps: %d is outside 1..10000",
                        o->fm_dsteps);
  if (o->profile_points < 2 || o->profile_points > 1000000)
    return dm_error_set(DM_ERR_INPUT, "option -profile_points: %d is outside 2..1000000",
                        o->profile_points);
  return DM_OK;
}

typedef struct {
  dm_actuator act;
  cone_opts co;
  dm_outopts out;
  dm_cone cone;
  int nsteps, nvalid; /* rows computed / converged */
  dm_cone_state *steps;
  int nrep;
  dm_cone_state rep[DM_LIST_MAX];
  int nv, nd;
  double *fv, *fd, *fF;
  char stop_msg[1024];
  char written[DM_LIST_MAX + 8][128]; /* a profile per reported voltage, and 7 more */
  int nwritten;
  dm_compare cmp; /* measured data for the figures */
} cone_run;

static void note_written(cone_run *r, const char *name)
{
  if (r->nwritten < DM_LIST_MAX + 8)
    snprintf(r->written[r->nwritten++], sizeof r->written[0], "%s", name);
}

static dm_status write_apex(cone_run *r)
{
  dm_outfile o;
  dm_status st = dm_outfile_open(&o, r->out.output_dir, "apex.csv", 1);
  if (st) return st;
  fprintf(o.f, "voltage_V,apex_mm,stretch,E_hat,radial_strain,hoop_strain,thickness_strain\n");
  for (int k = 0; k < r->nvalid; k++) {
    const dm_cone_state *s = &r->steps[k];
    fprintf(o.f, "%.10g,%.10g,%.10g,%.10g,%.10g,0,%.10g\n", s->voltage, 1e3 * s->apex, s->stretch,
            s->ehat, log(s->stretch), 0.0 - log(s->stretch));
  }
  note_written(r, "apex.csv");
  return dm_outfile_commit(&o);
}

static void profile_name(char *buf, size_t n, const char *pre, double v, const char *ext)
{
  snprintf(buf, n, "%s_%gV.%s", pre, v, ext);
}

static dm_status write_profiles(cone_run *r)
{
  for (int k = 0; k < r->nrep; k++) {
    char name[128];
    dm_outfile o;
    profile_name(name, sizeof name, "profile", r->rep[k].voltage, "csv");
    dm_status st = dm_outfile_open(&o, r->out.output_dir, name, 1);
    if (st) return st;
    fprintf(o.f, "r_mm,z_mm\n");
    const int np = r->co.profile_points;
    for (int i = 0; i < np; i++) {
      const double rr = r->cone.R * i / (np - 1);
      fprintf(o.f, "%.10g,%.10g\n", 1e3 * rr, 1e3 * dm_cone_profile_z(&r->cone, &r->rep[k], rr));
    }
    if ((st = dm_outfile_commit(&o))) return st;
    note_written(r, name);
  }
  return DM_OK;
}

static dm_status write_forcemap(cone_run *r)
{
  dm_outfile o;
  dm_status st = dm_outfile_open(&o, r->out.output_dir, "forcemap.csv", 1);
  if (st) return st;
  fprintf(o.f, "voltage_V,displacement_mm,force_N\n");
  for (int i = 0; i < r->nv; i++)
    for (int j = 0; j < r->nd; j++)
      fprintf(o.f, "%.10g,%.10g,%.10g\n", r->fv[i], 1e3 * r->fd[j], r->fF[(size_t)i * r->nd + j]);
  note_written(r, "forcemap.csv");
  return dm_outfile_commit(&o);
}

static dm_status write_plots(cone_run *r)
{
  dm_status st;
  const int n = r->nvalid;
  double *v = malloc(sizeof(double) * (size_t)(n + 1)),
         *z = malloc(sizeof(double) * (size_t)(n + 1));
  if (!v || !z) {
    free(v), free(z);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  }
  for (int k = 0; k < n; k++) v[k] = 1e-3 * r->steps[k].voltage, z[k] = 1e3 * r->steps[k].apex;
  const dm_series s[2] = {{n, v, z, "closed-form cone", 2, DM_LINE_SOLID},
                          {r->cmp.na, r->cmp.av, r->cmp.az, "measured", 0, DM_LINE_POINTS}};
  st = dm_plot_xy(r->out.output_dir, "apex.png", "Apex displacement", "voltage (kV)", "apex (mm)",
                  DM_LEGEND_TOP_LEFT, r->cmp.na ? 2 : 1, s);
  free(v), free(z);
  if (st) return st;
  note_written(r, "apex.png");

  if (r->nrep) {
    const int np = r->co.profile_points;
    double *x = malloc(sizeof(double) * (size_t)np * (size_t)(r->nrep + 1));
    double *y = malloc(sizeof(double) * (size_t)np * (size_t)r->nrep);
    dm_series ser[DM_LIST_MAX];
    char lab[DM_LIST_MAX][32];
    if (!x || !y) {
      free(x), free(y);
      return dm_error_set(DM_ERR_SYSTEM, "out of memory");
    }
    for (int k = 0; k < r->nrep; k++) {
      for (int i = 0; i < np; i++) {
        const double rr = r->cone.R * i / (np - 1);
        x[(size_t)k * np + i] = 1e3 * rr;
        y[(size_t)k * np + i] = 1e3 * dm_cone_profile_z(&r->cone, &r->rep[k], rr);
      }
      snprintf(lab[k], sizeof lab[k], "%g kV", 1e-3 * r->rep[k].voltage);
      ser[k].n = np;
      ser[k].x = x + (size_t)k * np;
      ser[k].y = y + (size_t)k * np;
      ser[k].label = lab[k];
      ser[k].color = k % 8;
      ser[k].style = DM_LINE_SOLID;
    }
    char mlab[48];
    snprintf(mlab, sizeof mlab, "measured, %g kV", 1e-3 * r->cmp.pv);
    int nser = r->nrep;
    if (r->cmp.np && nser < DM_LIST_MAX)
      ser[nser++] = (dm_series){r->cmp.np, r->cmp.pr, r->cmp.pz, mlab, 0, DM_LINE_POINTS};
    st = dm_plot_xy(r->out.output_dir, "profiles.png", "Profiles (closed-form cone)", "r (mm)",
                    "height above the rim (mm)", DM_LEGEND_TOP_RIGHT, nser, ser);
    free(x), free(y);
    if (st) return st;
    note_written(r, "profiles.png");
  }
  /* the force a plate on the apex feels: pushing only; where the sheet would
   * have to be pulled (F < 0) the map is blank, so those forces do not set
   * the colour scale */
  double *push = malloc(sizeof(double) * (size_t)r->nv * (size_t)r->nd);
  if (!push) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  double fmax = 0;
  for (size_t i = 0; i < (size_t)r->nv * r->nd; i++)
    push[i] = r->fF[i] >= 0 ? r->fF[i] : NAN, fmax = fmax > r->fF[i] ? fmax : r->fF[i];
  const dm_mapopts mo = {0.0, fmax > 0 ? fmax : 1.0, 0, 0};
  st = dm_plot_map(r->out.output_dir, "forcemap.png",
                   "Actuation force (closed-form cone; blank: no push)", "voltage (kV)",
                   "apex displacement (mm)", "force (N)", r->nv, r->nd, 1e-3 * r->fv[0],
                   1e-3 * r->fv[r->nv - 1], 1e3 * r->fd[0], 1e3 * r->fd[r->nd - 1], push, &mo);
  free(push);
  if (!st) note_written(r, "forcemap.png");
  return st;
}

static dm_status write_summary(cone_run *r, double wall)
{
  dm_summary sm;
  dm_status st = dm_summary_begin(&sm, r->out.output_dir, "cone", "closed-form cone model");
  if (st) return st;
  FILE *f = sm.f;
  dm_actuator_print(f, &r->act);
  fprintf(f, "active_layers_between_electrodes: %d\n", r->cone.n);
  fprintf(f, "limit_voltage_V (E_hat = 1): %.6g\n", dm_cone_limit_voltage(&r->cone));
  dm_summary_section(&sm, "result");
  if (r->nvalid) {
    const dm_cone_state *last = &r->steps[r->nvalid - 1];
    fprintf(f, "last_voltage_V: %g\nE_hat: %.6f\nstretch: %.6f\napex_mm: %.6f\n", last->voltage,
            last->ehat, last->stretch, 1e3 * last->apex);
  }
  double fmax = -INFINITY, dmax = 0, vmax = 0;
  for (int i = 0; i < r->nv; i++)
    for (int j = 0; j < r->nd; j++)
      if (r->fF[(size_t)i * r->nd + j] > fmax)
        fmax = r->fF[(size_t)i * r->nd + j], vmax = r->fv[i], dmax = r->fd[j];
  fprintf(f, "forcemap_max_force_N: %.6g at %g V, %g mm\n", fmax, vmax, 1e3 * dmax);
  /* RMS differences from the measured data */
  const int n = r->nvalid, np = r->co.profile_points;
  double *av = malloc(sizeof(double) * (size_t)(n + 1)),
         *az = malloc(sizeof(double) * (size_t)(n + 1));
  double *pr = malloc(sizeof(double) * (size_t)np), *pz = malloc(sizeof(double) * (size_t)np);
  int npm = 0;
  for (int k = 0; av && az && k < n; k++)
    av[k] = 1e-3 * r->steps[k].voltage, az[k] = 1e3 * r->steps[k].apex;
  for (int k = 0; pr && pz && k < r->nrep; k++)
    if (fabs(r->rep[k].voltage - r->cmp.pv) < 1e-9 * (1 + r->cmp.pv)) {
      for (int i = 0; i < np; i++) {
        const double rr = r->cone.R * i / (np - 1);
        pr[i] = 1e3 * rr, pz[i] = 1e3 * dm_cone_profile_z(&r->cone, &r->rep[k], rr);
      }
      npm = np;
    }
  if (av && az && pr && pz) dm_compare_report(f, &r->cmp, n, av, az, npm, pr, pz);
  free(av), free(az), free(pr), free(pz);
  fprintf(f, "# steps: voltage_V iterations stretch apex_mm\n");
  for (int k = 0; k < r->nvalid; k++)
    fprintf(f, "%g %d %.8f %.6f\n", r->steps[k].voltage, r->steps[k].iterations,
            r->steps[k].stretch, 1e3 * r->steps[k].apex);
  const char *files[DM_LIST_MAX + 8];
  for (int k = 0; k < r->nwritten; k++) files[k] = r->written[k];
  return dm_summary_end(&sm, r->nwritten, files, r->stop_msg[0] != 0, r->stop_msg, wall);
}

static void free_run(cone_run *r)
{
  dm_compare_free(&r->cmp);
  free(r->steps);
  free(r->fv);
  free(r->fd);
  free(r->fF);
  free(r);
}

static int run_cone(int npos, char **pos)
{
  const double t0 = dm_cli_wtime();
  if (npos) {
    dm_error_set(DM_ERR_INPUT, "unexpected argument '%s'", pos[0]);
    return dm_cli_fail("cone", DM_ERR_INPUT);
  }
  cone_run *r = calloc(1, sizeof *r);
  if (!r) return dm_cli_fail("cone", dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  dm_status st;
  if ((st = dm_actuator_from_options(&r->act)) || (st = dm_options_read(&cone_options, &r->co)) ||
      (st = check_opts(&r->co)) || (st = dm_cli_read_output("cone", &r->out)) ||
      (st = dm_compare_read(&r->act.voltage_report, r->act.voltage_max, &r->cmp)) ||
      (st = dm_options_check_unused()) || (st = dm_cone_init(&r->cone, &r->act))) {
    free_run(r);
    return dm_cli_fail("cone", st);
  }

  /* force map first: a displacement outside the model's domain is an input error */
  r->nv = r->co.fm_vsteps + 1, r->nd = r->co.fm_dsteps + 1;
  r->fv = malloc(sizeof(double) * (size_t)r->nv);
  r->fd = malloc(sizeof(double) * (size_t)r->nd);
  r->fF = malloc(sizeof(double) * (size_t)r->nv * (size_t)r->nd);
  r->steps = malloc(sizeof(dm_cone_state) * (size_t)(r->act.voltage_steps + 1));
  if (!r->fv || !r->fd || !r->fF || !r->steps) {
    free_run(r);
    return dm_cli_fail("cone", dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  }
  for (int i = 0; i < r->nv; i++) r->fv[i] = r->co.fm_vmax * i / r->co.fm_vsteps;
  for (int j = 0; j < r->nd; j++) r->fd[j] = r->co.fm_dmax * j / r->co.fm_dsteps;
  if ((st = dm_cone_forcemap(&r->cone, r->nv, r->fv, r->nd, r->fd, r->fF))) {
    if (st == DM_ERR_DOMAIN)
      st = dm_error_prefix(DM_ERR_INPUT, "option -forcemap_displacement_max: ");
    free_run(r);
    return dm_cli_fail("cone", st);
  }

  const int rank = dm_cli_rank();
  for (int k = 0; k <= r->act.voltage_steps; k++) {
    const double v = r->act.voltage_max * k / r->act.voltage_steps;
    dm_cone_state *s = &r->steps[k];
    r->nsteps = k + 1;
    if ((st = dm_cone_solve(&r->cone, v, s))) {
      snprintf(r->stop_msg, sizeof r->stop_msg, "%s; last valid voltage %g V", dm_error_message(),
               k ? r->steps[k - 1].voltage : 0.0);
      break;
    }
    r->nvalid = k + 1;
    if (!rank)
      printf("step %3d/%d  V = %8.1f V  E_hat = %.4f  iterations %2d  apex = %.4f mm\n", k,
             r->act.voltage_steps, v, s->ehat, s->iterations, 1e3 * s->apex);
  }
  for (int k = 0; k < r->act.voltage_report.n; k++) {
    dm_cone_state s;
    if (dm_cone_solve(&r->cone, r->act.voltage_report.v[k], &s) == DM_OK) r->rep[r->nrep++] = s;
  }

  int code = 0;
  if (!rank) {
    if ((st = dm_output_mkdir(r->out.output_dir)) || (st = write_apex(r)) ||
        (st = write_profiles(r)) || (st = write_forcemap(r)) ||
        (r->out.plots && (st = write_plots(r))) || (st = write_summary(r, dm_cli_wtime() - t0))) {
      code = dm_cli_fail("cone", st);
    } else {
      const dm_cone_state *last = &r->steps[r->nvalid > 0 ? r->nvalid - 1 : 0];
      printf("cone: %d of %d voltage steps; at %g V: E_hat = %.4f, stretch = %.4f, apex = %.3f "
             "mm\n",
             r->nvalid, r->act.voltage_steps + 1, last->voltage, last->ehat, last->stretch,
             1e3 * last->apex);
      printf("results in %s/ (apex.csv, profile_*V.csv, forcemap.csv, summary.txt%s)\n",
             r->out.output_dir, r->out.plots ? ", *.png" : "");
    }
    if (!code && r->stop_msg[0]) {
      dm_error_set(DM_ERR_SOLVE, "%s", r->stop_msg);
      code = dm_cli_fail("cone", DM_ERR_SOLVE);
    }
  } else if (r->stop_msg[0])
    code = 3;
  free_run(r);
  return code;
}

const dm_command dm_cmd_cone = {"cone",
                                "closed-form cone model: stretch, apex, profiles, force map", NULL,
                                cone_groups, run_cone};
