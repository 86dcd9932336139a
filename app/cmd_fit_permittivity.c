/* demorph fit-permittivity: the relative permittivity (or shear modulus) that
 * makes the model's apex match measured apex-voltage data. */
#include "cli.h"
#include "demorph/actuator.h"
#include "demorph/cone.h"
#include "demorph/csv.h"
#include "demorph/fit.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/simulate.h"
#include "demorph/summary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  char param[DM_STR_MAX], backend[DM_STR_MAX], weighting[DM_STR_MAX];
  double fe_scale_max;
  int fe_steps;
} fp_opts;

#define OFF(f) offsetof(fp_opts, f)
static const dm_optspec fp_specs[] = {
    {"fit_parameter", DM_OPT_STRING, OFF(param), "permittivity", "-", "permittivity|shear_modulus",
     "what to fit (the cone depends on their ratio only; the other is fixed by its option)"},
    {"fit_weighting", DM_OPT_STRING, OFF(weighting), "absolute", "-", "absolute|relative",
     "apex residuals in mm (constant noise) or relative to the data"},
    {"fit_backend", DM_OPT_STRING, OFF(backend), "cone", "-", "cone|fe",
     "model behind the fit: closed-form cone, or the FE solver (one sweep, then exact rescaling)"},
    {"fit_fe_scale_max", DM_OPT_REAL, OFF(fe_scale_max), "1.5", "-", NULL,
     "fe: the sweep runs to this times the largest measured voltage (fits eps up to its square "
     "times -elastomer_permittivity)"},
    {"fit_fe_steps", DM_OPT_INT, OFF(fe_steps), "45", "-", NULL, "fe: voltage steps of that sweep"},
};
static const dm_optgroup fp_options = {"Permittivity fit", fp_specs,
                                       sizeof fp_specs / sizeof fp_specs[0]};
static const dm_optgroup *const fp_groups[] = {&fp_options, &dm_actuator_options, &dm_mesh_options,
                                               &dm_output_options, NULL};

/* The FE backend: one sweep at the given permittivity, then the voltage
 * scale fit (exact for an ideal dielectric, see dm_fit_voltage_scale).
 * On success *vc, *zc hold the curve rescaled to the fitted permittivity. */
static dm_status fit_fe(dm_actuator *a, const dm_meshopts *mo, const fp_opts *o, int n,
                        const double *v, const double *z, int relative, dm_fitp_result *r, int *nc,
                        double **vc, double **zc)
{
  double vmax = 0;
  for (int i = 0; i < n; i++) vmax = fmax(vmax, v[i]);
  if (!(vmax > 0)) return dm_error_set(DM_ERR_INPUT, "no data point with voltage > 0");
  const double vtop = o->fe_scale_max * vmax, eps_ref = a->elastomer.permittivity;
  dm_continuation cont;
  dm_continuation_defaults(&cont, vtop / o->fe_steps);
  cont.min_step = 0.5;
  PetscInt np = 0;
  double *cv = NULL, *cz = NULL;
  PetscReal reached = 0;
  /* formatted here: PETSc's printf appends a dot to integral %g values */
  char line[160];
  snprintf(line, sizeof line, "fit-permittivity: FE sweep 0..%g V at eps_r = %g\n", vtop, eps_ref);
  PetscPrintf(PETSC_COMM_WORLD, "%s", line);
  const PetscErrorCode ierr = DemorphSimApexCurve(PETSC_COMM_WORLD, a, mo, &cont, vtop, PETSC_TRUE,
                                                  &np, &cv, &cz, &reached);
  /* a PETSc error is not a convergence failure: bad solver options or a
   * mesh the options cannot build are input errors naming the option */
  if (ierr) return dm_cli_petsc_status(ierr, "in the FE sweep");
  if (reached < vtop) {
    snprintf(line, sizeof line,
             "fit-permittivity: the sweep stopped at %g V (no equilibrium beyond); fitting on the "
             "part computed\n",
             (double)reached);
    PetscPrintf(PETSC_COMM_WORLD, "%s", line);
  }
  dm_status st = np < 4 ? dm_error_set(DM_ERR_SOLVE,
                                       "the FE sweep converged only up to %g V (%d states): "
                                       "nothing to fit on",
                                       (double)reached, (int)np)
                        : dm_fit_voltage_scale((int)np, cv, cz, n, v, z, relative, r);
  if (!st) {
    const double s = r->value;
    r->value = eps_ref * s * s, r->se = 2 * eps_ref * s * r->se;
    for (PetscInt k = 0; k < np; k++) cv[k] /= s; /* the curve at the fitted eps */
    *nc = (int)np, *vc = cv, *zc = cz;
  } else {
    PetscFree(cv);
    PetscFree(cz);
  }
  return st;
}

/* linear interpolation in an increasing table (plots only) */
static double interp(int n, const double *x, const double *y, double t)
{
  if (t <= x[0]) return y[0];
  for (int k = 1; k < n; k++)
    if (t <= x[k]) return y[k - 1] + (y[k] - y[k - 1]) * (t - x[k - 1]) / (x[k] - x[k - 1]);
  return y[n - 1];
}

static int run_fit_permittivity(int npos, char **pos)
{
  const char *cmd = "fit-permittivity";
  fp_opts o;
  dm_outopts out;
  dm_actuator *a = calloc(1, sizeof *a);
  dm_status st;
  if (!a) return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  memset(&o, 0, sizeof o);
  /* the voltage program is not used here, but its defaults keep validation whole */
  dm_meshopts mo = {0};
  if ((st = dm_options_read(&fp_options, &o)) || (st = dm_options_read(&dm_actuator_options, a)) ||
      (st = dm_options_defaults(&dm_voltage_options, a)) || (st = dm_actuator_build(a)) ||
      (st = dm_actuator_validate(a)) || (st = dm_options_read(&dm_mesh_options, &mo)) ||
      (st = dm_meshopts_check(&mo)) || (st = dm_cli_read_output(cmd, &out))) {
    free(a);
    return dm_cli_fail(cmd, st);
  }
  const int fe = !strcmp(o.backend, "fe");
  /* with the FE backend, PETSc solver options are read by the solver later */
  if (!st && (st = dm_options_check_unused_ex(fe)))
    ;
  else if (fe && strcmp(o.param, "permittivity"))
    st = dm_error_set(DM_ERR_INPUT,
                      "option -fit_parameter %s: the fe backend fits the "
                      "permittivity only (the rings' stiffness ratio would change "
                      "with the shear modulus); use -fit_backend cone",
                      o.param);
  else if (fe && !(o.fe_scale_max > 1 && o.fe_scale_max <= 10))
    st = dm_error_set(DM_ERR_INPUT, "option -fit_fe_scale_max: must be in (1, 10] (got %g)",
                      o.fe_scale_max);
  else if (fe && !(o.fe_steps >= 5 && o.fe_steps <= 10000))
    st = dm_error_set(DM_ERR_INPUT, "option -fit_fe_steps: must be 5..10000 (got %d)", o.fe_steps);
  if (st) {
    free(a);
    return dm_cli_fail(cmd, st);
  }
  if (npos != 1) {
    free(a);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_INPUT, "needs exactly one CSV file with columns "
                                                       "voltage_V,apex_mm"));
  }
  dm_csv t;
  if ((st = dm_csv_read(pos[0], 0, &t))) {
    free(a);
    return dm_cli_fail(cmd, st);
  }
  int cv, ca;
  if ((st = dm_csv_use(&t, "voltage_V", &cv)) || (st = dm_csv_use(&t, "apex_mm", &ca))) {
    dm_csv_free(&t);
    free(a);
    return dm_cli_fail(cmd, st);
  }
  if (cv < 0 || ca < 0) {
    dm_csv_free(&t);
    free(a);
    return dm_cli_fail(
        cmd, dm_error_set(DM_ERR_INPUT, "%s: needs columns voltage_V and apex_mm", pos[0]));
  }
  const int n = (int)t.nrow;
  double *v = malloc(sizeof(double) * (size_t)(n + 1)),
         *z = malloc(sizeof(double) * (size_t)(n + 1));
  for (int i = 0; v && z && i < n; i++) {
    v[i] = dm_csv_at(&t, (size_t)i, cv), z[i] = 1e-3 * dm_csv_at(&t, (size_t)i, ca);
    if (!(v[i] >= 0) && !st)
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: voltage_V must be >= 0 (got %g)", pos[0], t.lines[i],
                        v[i]);
    /* data no actuator can produce are bad input, not a fit that fails */
    if (!st && !(v[i] <= 1e6))
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: voltage_V %g is outside 0..1e6 V", pos[0],
                        t.lines[i], v[i]);
    if (!st && !(fabs(z[i]) <= a->radius))
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: apex_mm %g is larger than the disk radius (%g mm)",
                        pos[0], t.lines[i], 1e3 * z[i], 1e3 * a->radius);
  }
  dm_csv_free(&t);
  /* heights are positive in the direction the sheet bends: data measured
   * the other way round would fit nothing */
  double zext = 0;
  for (int i = 0; v && z && i < n; i++)
    if (fabs(z[i]) > fabs(zext)) zext = z[i];
  if (!st && v && z && zext < 0)
    st = dm_error_set(DM_ERR_INPUT,
                      "%s: apex_mm is negative (largest |apex| %g mm): heights are positive in "
                      "the direction the sheet bends; flip the sign of the column",
                      pos[0], 1e3 * zext);
  const dm_fit_param what =
      !strcmp(o.param, "permittivity") ? DM_FIT_PERMITTIVITY : DM_FIT_SHEAR_MODULUS;
  dm_fitp_result r = {0};
  int code = 0;
  if (!v || !z) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  int nfe = 0;
  double *vfe = NULL, *zfe = NULL; /* FE curve at the fitted permittivity */
  const double t0 = dm_cli_wtime();
  if (!st)
    PetscPrintf(PETSC_COMM_WORLD, "fit-permittivity: %d points from %s, %s backend  %.1f s\n", n,
                pos[0], fe ? "FE" : "cone", dm_cli_wtime() - t0);
  if (!st) {
    const int rel = !strcmp(o.weighting, "relative");
    st = fe ? fit_fe(a, &mo, &o, n, v, z, rel, &r, &nfe, &vfe, &zfe)
            : dm_fit_cone_apex(a, what, n, v, z, rel, &r);
    if (st == DM_ERR_INPUT) st = dm_error_prefix(st, "%s: ", pos[0]);
  }
  if (!st)
    PetscPrintf(PETSC_COMM_WORLD, "fit-permittivity: fitted in %d iterations  %.1f s\n",
                r.iterations, dm_cli_wtime() - t0);
  if (st) code = dm_cli_fail(cmd, st);
  if (!code && !dm_cli_rank()) {
    if (what == DM_FIT_PERMITTIVITY)
      a->elastomer.permittivity = r.value;
    else
      a->elastomer.shear_modulus = r.value;
    dm_cone c;
    dm_cone_init(&c, a);
    /* residuals (m) in voltage order, and whether they are systematic: a
     * Wald-Wolfowitz runs test on their signs (too few runs: the model's
     * shape differs from the data's, not noise) */
    double *res = malloc(sizeof(double) * (size_t)(n + 1));
    int runs = 0, npos_ = 0, nneg = 0, last = 0;
    if (res && !fe && dm_cone_apex_many(&c, n, v, res))
      for (int i = 0; i < n; i++) res[i] = NAN;
    for (int i = 0; res && i < n; i++) res[i] = z[i] - (fe ? interp(nfe, vfe, zfe, v[i]) : res[i]);
    for (int i = 0; res && i < n; i++) {
      /* at 0 V both are 0: no information */
      if (!(v[i] > 0) || !isfinite(res[i]) || res[i] == 0) continue;
      const int sg = res[i] > 0 ? 1 : -1;
      sg > 0 ? npos_++ : nneg++;
      runs += sg != last, last = sg;
    }
    const int nr = npos_ + nneg;
    const double mr = nr ? 1.0 + 2.0 * npos_ * nneg / nr : 0,
                 vr = nr > 1 ? (mr - 1) * (mr - 2) / (nr - 1) : 0;
    const double zruns = vr > 0 ? (runs - mr) / sqrt(vr) : 0;
    double zmax = 0;
    for (int i = 0; i < n; i++) zmax = fmax(zmax, fabs(z[i]));
    /* (residuals at round-off of exact data are no evidence either way) */
    const int systematic = nr >= 8 && zruns < -3.0 && r.rms > 1e-4 * zmax;
    dm_outfile f;
    char yaml[256];
    if (what == DM_FIT_PERMITTIVITY)
      snprintf(yaml, sizeof yaml, "elastomer:\n  permittivity: %.6g\n", r.value);
    else
      snprintf(yaml, sizeof yaml, "elastomer:\n  shear_modulus: %.6g\n", r.value);
    if ((st = dm_output_mkdir(out.output_dir)) ||
        (st = dm_outfile_open(&f, out.output_dir, "permittivity.txt", 1))) {
      code = dm_cli_fail(cmd, st);
    } else {
      if (what == DM_FIT_PERMITTIVITY)
        fprintf(f.f, "permittivity: %.8g\npermittivity_stderr: %.6g\n", r.value, r.se);
      else
        fprintf(f.f, "permittivity: %.8g\nshear_modulus_Pa: %.8g\nshear_modulus_stderr_Pa: %.6g\n",
                a->elastomer.permittivity, r.value, r.se);
      fprintf(f.f,
              "backend: %s\nmodel: %s\nr2: %.8f\nrms_mm: %.6g\npoints: %d\niterations: %d\n"
              "file: %s\n",
              fe ? "fe" : "cone", c.model->name, r.r2, 1e3 * r.rms, r.npts, r.iterations, pos[0]);
      fprintf(f.f, "residual_sign_runs: %d\nresidual_runs_z: %.3f\nresiduals: %s\n", runs, zruns,
              systematic ? "systematic" : "random");
      if ((st = dm_outfile_commit(&f))) code = dm_cli_fail(cmd, st);
    }
    if (!code && out.plots) {
      /* data and fitted curve; residuals */
      double vmax = 0;
      for (int i = 0; i < n; i++) vmax = fmax(vmax, v[i]);
      enum { NC = 200 };
      double cv_[NC], cz[NC], *vk = malloc(sizeof(double) * (size_t)(n + 1)),
                              *zk = malloc(sizeof(double) * (size_t)(n + 1)),
                              *rum = malloc(sizeof(double) * (size_t)(n + 1));
      int nc = 0;
      for (int k = 0; k < NC; k++) {
        const double vv = vmax * k / (NC - 1);
        dm_cone_state s;
        if (fe) {
          if (vv > vfe[nfe - 1]) break;
          cv_[nc] = 1e-3 * vv, cz[nc++] = 1e3 * interp(nfe, vfe, zfe, vv);
        } else {
          if (dm_cone_solve(&c, vv, &s)) break;
          cv_[nc] = 1e-3 * s.voltage, cz[nc++] = 1e3 * s.apex;
        }
      }
      /* residuals in um, or in mm once they reach 1 mm */
      double rmax = 0;
      for (int i = 0; res && i < n; i++)
        if (isfinite(res[i])) rmax = fmax(rmax, fabs(res[i]));
      const double rs = rmax < 1e-3 ? 1e6 : 1e3;
      for (int i = 0; vk && zk && rum && res && i < n; i++)
        vk[i] = 1e-3 * v[i], zk[i] = 1e3 * z[i], rum[i] = rs * res[i];
      if (vk && zk && rum && res) {
        char lab[64];
        snprintf(lab, sizeof lab, "%s fit (%s = %.4g)", fe ? "FE" : "cone", what ? "mu" : "eps_r",
                 r.value);
        const dm_series s2[2] = {{n, vk, zk, "measured", 0, DM_LINE_POINTS},
                                 {nc, cv_, cz, lab, 2, DM_LINE_SOLID}};
        const dm_series s1 = {n, vk, rum, "measured - fit", 1, DM_LINE_POINTS};
        if ((st = dm_plot_xy(out.output_dir, "fit_apex.png", "Apex versus voltage", "voltage (kV)",
                             "apex (mm)", DM_LEGEND_TOP_LEFT, 2, s2)) ||
            (st = dm_plot_xy(out.output_dir, "fit_residual.png", "Apex residual", "voltage (kV)",
                             rs > 1e3 ? "residual (um)" : "residual (mm)", DM_LEGEND_TOP_LEFT, 1,
                             &s1)))
          code = dm_cli_fail(cmd, st);
      }
      free(vk), free(zk), free(rum);
    }
    if (!code) {
      printf("%s = %.6g +- %.3g (R^2 = %.6f, RMS %.4g mm, %d points)\n",
             what == DM_FIT_PERMITTIVITY ? "permittivity" : "shear_modulus_Pa", r.value, r.se, r.r2,
             1e3 * r.rms, r.npts);
      if (systematic && !fe)
        printf("note: the residuals are systematic (%d sign runs in %d points, z = %.1f): the "
               "closed-form cone does not follow the shape of these data (an FE or measured curve "
               "that is flat at first, say), so the fitted value is biased; fit with "
               "-fit_backend fe\n",
               runs, nr, zruns);
      else if (systematic)
        printf("note: the residuals are systematic (%d sign runs in %d points, z = %.1f): the FE "
               "model with these options does not follow the data's shape\n",
               runs, nr, zruns);
      dm_summary sm;
      if (!(st = dm_summary_begin(&sm, out.output_dir, "fit-permittivity",
                                  "apex-voltage fit of the permittivity or shear modulus"))) {
        fprintf(sm.f, "file: %s\nbackend: %s\nfitted: %s\nweighting: %s\n", pos[0],
                fe ? "fe" : "cone", o.param, o.weighting);
        dm_actuator_print(sm.f, a);
        dm_summary_section(&sm, "result");
        fprintf(sm.f,
                "%s: %.8g\n%s_stderr: %.6g\nr2: %.8f\nrms_mm: %.6g\npoints: %d\n"
                "residuals: %s\n",
                what == DM_FIT_PERMITTIVITY ? "permittivity" : "shear_modulus_Pa", r.value,
                what == DM_FIT_PERMITTIVITY ? "permittivity" : "shear_modulus_Pa", r.se, r.r2,
                1e3 * r.rms, r.npts, systematic ? "systematic" : "random");
        const char *files[3] = {"permittivity.txt", "fit_apex.png", "fit_residual.png"};
        st = dm_summary_end(&sm, out.plots ? 3 : 1, files, 0, NULL, dm_cli_wtime() - t0);
      }
      if (st) code = dm_cli_fail(cmd, st);
      printf("\nYAML for the solvers:\n%s", yaml);
      printf("results in %s/ (permittivity.txt%s, summary.txt)\n", out.output_dir,
             out.plots ? ", fit_apex.png, fit_residual.png" : "");
    }
    free(res);
  }
  /* solver options nobody read */
  if (fe && !code && dm_options_check_unused())
    PetscPrintf(PETSC_COMM_WORLD, "demorph fit-permittivity: warning: %s\n", dm_error_message());
  PetscFree(vfe);
  PetscFree(zfe);
  free(v), free(z), free(a);
  return code;
}

const dm_command dm_cmd_fit_permittivity = {
    "fit-permittivity", "fit the permittivity (or shear modulus) to measured apex-voltage data",
    "FILE.csv ", fp_groups, run_fit_permittivity};
