/* demorph design -dimension 3: a target surface z = f(x, y) (height map or
 * named shape) -> contour-line stiffeners, electrode zones (level sets of
 * the stretch) and the fabrication files (src/design/design3d.c). */
#include "cli.h"
#include "demorph/csv.h"
#include "demorph/design3d.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/register.h"
#include "demorph/summary.h"

#include <math.h>
#include <petscsys.h>
#include <petsctao.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  char heightmap[DM_STR_MAX], fe[DM_STR_MAX];
  double width_y, saddle, ring_spacing, grid_spacing, filament, accept;
  int channels, annular, fe_steps;
  dm_reallist center, bump_centers, bump_heights, gcode_origin;
} d3_opts;

#define OFF(f) offsetof(d3_opts, f)
static const dm_optspec d3_specs[] = {
    {"target_heightmap", DM_OPT_STRING, OFF(heightmap), "", "-", NULL,
     "-dimension 3: target surface FILE.csv (x_mm,y_mm,z_mm points, regular or scattered, or any "
     "layout `demorph curvature` reads), heights towards the top face, covering the electrode"},
    {"target_width_y", DM_OPT_REAL, OFF(width_y), "0", "m", NULL,
     "elliptic_cone: semi-axis along y (0: -target_width)"},
    {"target_center", DM_OPT_REALLIST, OFF(center), "0,0", "m", NULL,
     "elliptic_cone, cap, saddle: centre x,y of the shape"},
    {"target_saddle", DM_OPT_REAL, OFF(saddle), "0", "1/m", NULL,
     "saddle: z = a (x^2 - y^2), this a"},
    {"target_bump_centers", DM_OPT_REALLIST, OFF(bump_centers), "", "m", NULL,
     "bumps: x1,y1,x2,y2,... of the Gaussian bumps (-target_width: their standard deviation)"},
    {"target_bump_heights", DM_OPT_REALLIST, OFF(bump_heights), "", "m", NULL,
     "bumps: their heights h1,h2,... (a negative one is a dip)"},
    {"design_channels", DM_OPT_INT, OFF(channels), "4", "-", NULL,
     "-dimension 3 voltages: voltage channels (zones are level sets of the stretch)"},
    {"design_ring_spacing", DM_OPT_REAL, OFF(ring_spacing), "1e-3", "m", NULL,
     "-dimension 3: mean in-plane distance of neighbouring contour-line stiffeners"},
    {"design_grid_spacing", DM_OPT_REAL, OFF(grid_spacing), "0", "m", NULL,
     "-dimension 3: spacing of the design grid (0: named shapes a tenth of the ring spacing, "
     "height maps their own)"},
    {"design_annular_zones", DM_OPT_INT, OFF(annular), "8", "-", NULL,
     "-dimension 3: annular zones of design.yaml (the electrodes the 3D solver takes)"},
    {"design_gcode_origin", DM_OPT_REALLIST, OFF(gcode_origin), "0.1,0.1", "m", NULL,
     "printer position of the disk centre in stiffeners.gcode"},
    {"design_filament_diameter", DM_OPT_REAL, OFF(filament), "1.75e-3", "m", NULL,
     "filament diameter for the E values of stiffeners.gcode"},
    {"design_fe", DM_OPT_STRING, OFF(fe), "refine", "-", "none|verify|refine",
     "-dimension 3: FE of the design (3D solver, polygon zones, rim free): none, the closed "
     "form verified, or refined by TAO over the zone voltages and re-verified from 0 V"},
    {"design_fe_steps", DM_OPT_INT, OFF(fe_steps), "10", "-", NULL,
     "-dimension 3: voltage steps of an FE ramp from 0 V"},
    {"design_accept", DM_OPT_REAL, OFF(accept), "0.05", "-", NULL,
     "-dimension 3: FE RMS error (fraction of the target's height range) at which the "
     "refinement stops: the design is accepted"},
};
const dm_optgroup dm_design3d_options = {"Design in 3D (-dimension 3)", d3_specs,
                                         sizeof d3_specs / sizeof d3_specs[0]};

static dm_status map_png(const char *dir, const char *name, const char *title, const char *zl,
                         const dm_grid *g, const double *v, const dm_mapopts *o)
{
  double *t = malloc(sizeof(double) * (size_t)g->nx * g->ny);
  if (!t) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) t[(size_t)i * g->ny + j] = v[(size_t)j * g->nx + i];
  dm_status st = dm_plot_map(dir, name, title, "x (mm)", "y (mm)", zl, g->nx, g->ny, g->x0,
                             g->x0 + (g->nx - 1) * g->h, g->y0, g->y0 + (g->ny - 1) * g->h, t, o);
  free(t);
  return st;
}

/* The stiffeners (top face blue, bottom red) with the electrode outline. */
static dm_status pattern_png(const char *dir, const dm_design3d *d, const dm_actuator *a)
{
  const dm_pattern *p = &d->pattern;
  dm_series *s = calloc((size_t)p->n + 1, sizeof *s);
  double **buf = calloc((size_t)p->n + 1, sizeof *buf);
  dm_status st = DM_OK;
  if (!s || !buf) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
  int top = 0, bot = 0;
  for (int i = 0; !st && i < p->n; i++) {
    const dm_curve *c = &p->curves[i];
    const int n = c->npts + c->closed;
    buf[i] = malloc(sizeof(double) * 2 * (size_t)n);
    if (!buf[i]) {
      st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
      break;
    }
    for (int k = 0; k < n; k++)
      buf[i][k] = 1e3 * c->pts[2 * (k % c->npts)],
      buf[i][n + k] = 1e3 * c->pts[2 * (k % c->npts) + 1];
    const int isbot = c->face == DM_FACE_BOTTOM;
    s[i] = (dm_series){n,
                       buf[i],
                       buf[i] + n,
                       isbot ? (bot++ ? NULL : "bottom-face stiffener")
                             : (top++ ? NULL : "top-face stiffener"),
                       isbot ? 2 : 1,
                       DM_LINE_SOLID};
  }
  enum { NC = 181 };
  double cx[NC], cy[NC];
  for (int k = 0; k < NC; k++)
    cx[k] = 1e3 * a->electrode_radius * cos(2 * M_PI * k / (NC - 1)),
    cy[k] = 1e3 * a->electrode_radius * sin(2 * M_PI * k / (NC - 1));
  if (!st) {
    s[p->n] = (dm_series){NC, cx, cy, "electrode edge", 0, DM_LINE_DASHED};
    char title[128];
    snprintf(title, sizeof title, "Stiffeners: %d contour lines (%d top, %d bottom face)", p->n,
             top, bot);
    st = dm_plot_xy_equal(dir, "pattern.png", title, "x (mm)", "y (mm)", DM_LEGEND_TOP_LEFT,
                          p->n + 1, s);
  }
  for (int i = 0; buf && i < p->n; i++) free(buf[i]);
  free(buf), free(s);
  return st;
}

static double pattern_length(const dm_pattern *p)
{
  double L = 0;
  for (int i = 0; i < p->n; i++) {
    const dm_curve *c = &p->curves[i];
    dm_polyline l = {c->npts, c->pts, c->closed};
    L += dm_polyline_length(&l);
  }
  return L;
}

typedef struct {
  double t_target, t_closed, t_files, t_fe;
  double yaml_len_err, gcode_len_err, gcode_pt_err;
  int yaml_n, gcode_n;
  /* polygon zones: design zone z is mask zone map[z] (0: none) */
  int map[DM_LIST_MAX + 1], nmask;
  double volts[DM_LIST_MAX], volts_cf[DM_LIST_MAX], vmax[DM_LIST_MAX]; /* per mask zone, V */
  char mask_path[DM_STR_MAX];
  /* FE: closed form and final (vertex RMS, max; m), the registered height
   * map's RMS/max (mm) and transform, counters */
  int fe_done, refined, tao_reason, fe_ok, nsolves, nnewton, ngrad, nvert;
  double rms_cf, max_cf, rms_fe, max_fe, reg_rms, reg_max, reg_pct, reg_angle, reg_t[3];
  double t_solve, t_grad, t_factor;
  int fe_input;    /* the FE stage refused its input (exit 2) */
  int branch;      /* the re-verification from 0 V found another state */
  double rms_best; /* m: TAO's best, when branch */
  char fe_msg[512];
} d3_stats;

static double zone_volts(const dm_design3d *d, int z)
{
  return d->vars == DM_DESIGN_LAYERS ? (d->layers[z] > 0 ? d->voltage : 0.0) : d->volts[z];
}

/* design.yaml: the actuator with the stiffeners and the polygon zones, one
 * channel per zone at s->volts (the closed form's or the refined ones) */
static dm_status write_yaml(const char *dir, const dm_actuator *a, const dm_meshopts *mo,
                            const dm_design3d *d, const d3_opts *o, const d3_stats *s)
{
  dm_outfile f;
  dm_status st;
  dm_actuator *b = malloc(sizeof *b);
  if (!b) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  *b = *a;
  b->voltage_max = d->voltage, b->voltage_report.n = 1, b->voltage_report.v[0] = d->voltage;
  b->zone_radii.n = 0, b->zone_layers.n = 0, b->zone_scale.n = s->nmask;
  b->rings_count = 0, b->rings_radii.n = 0;
  for (int z = 1; z <= d->nz; z++)
    if (s->map[z]) {
      const int m = s->map[z] - 1;
      b->zone_scale.v[m] = s->volts[m] / d->voltage;
      if (d->vars == DM_DESIGN_LAYERS)
        b->zone_layers.v[m] = d->layers[z], b->zone_layers.n = s->nmask;
    }
  snprintf(b->zone_masks, sizeof b->zone_masks, "%s/electrode_zones.csv", dir);
  if ((st = dm_outfile_open(&f, dir, "design.yaml", 1))) {
    free(b);
    return st;
  }
  fprintf(f.f,
          "# demorph %s 3D design (%s, %d zones, %d stiffeners): run it with\n"
          "#   demorph simulate -options_file design.yaml\n"
          "# from the folder demorph design ran in (stiffeners_file and electrodes_zone_masks\n"
          "# are relative to it). The electrode zones are the polygons of electrode_zones.csv\n"
          "# (the masks of electrodes_<k>.svg), one voltage channel per zone%s.\n",
          DEMORPH_VERSION, d->vars == DM_DESIGN_LAYERS ? "layers" : "voltages", s->nmask,
          d->pattern.n,
          s->refined ? " at the FE-refined voltages" : " at the closed form's voltages");
  dm_options_write_yaml(f.f, &dm_actuator_options, b, NULL);
  dm_options_write_yaml(f.f, &dm_voltage_options, b, NULL);
  fprintf(f.f, "dimension: 3\nsymmetry: %s\nsupport: centre\nstiffeners_file: %s/stiffeners.yaml\n",
          mo->symmetry, dir);
  if (mo->inplane_size > 0) fprintf(f.f, "mesh_inplane_size: %.17g\n", mo->inplane_size);
  free(b);
  return dm_outfile_commit(&f);
}

/* Read both pattern files back with demorph's readers: the same curves. */
static dm_status readback(const char *yaml, const char *gcode, const dm_actuator *a,
                          const dm_design3d *d, const double origin[2], d3_stats *s)
{
  dm_pattern p1, p2;
  dm_status st = dm_pattern_read_yaml(yaml, a, &p1);
  if (st) return dm_error_prefix(st, "reading back stiffeners.yaml: ");
  st = dm_pattern_read_gcode(gcode, origin, 1.0, a, &p2);
  if (st) {
    dm_pattern_free(&p1);
    return dm_error_prefix(st, "reading back stiffeners.gcode: ");
  }
  const double L = pattern_length(&d->pattern);
  s->yaml_n = p1.n, s->gcode_n = p2.n;
  s->yaml_len_err = fabs(pattern_length(&p1) - L) / L;
  s->gcode_len_err = fabs(pattern_length(&p2) - L) / L;
  s->gcode_pt_err = p2.n == d->pattern.n ? 0 : INFINITY;
  for (int i = 0; i < p2.n && i < d->pattern.n; i++) {
    const dm_curve *c = &p2.curves[i], *o = &d->pattern.curves[i];
    if (c->npts != o->npts || c->closed != o->closed) {
      s->gcode_pt_err = INFINITY;
      break;
    }
    for (int k = 0; k < 2 * c->npts; k++)
      s->gcode_pt_err = fmax(s->gcode_pt_err, fabs(c->pts[k] - o->pts[k]));
  }
  dm_pattern_free(&p1), dm_pattern_free(&p2);
  return DM_OK;
}

static dm_status write_files(const char *dir, const dm_actuator *a, const dm_meshopts *mo,
                             const dm_design3d *d, const d3_opts *o, int plots, d3_stats *s,
                             const char **files, int *nf, char names[][32])
{
  dm_outfile f;
  dm_status st;
  const dm_grid *g = &d->g;
  const size_t N = (size_t)g->nx * g->ny;
  double t0 = dm_cli_wtime();
  /* design.csv: one row per zone */
  if ((st = dm_outfile_open(&f, dir, "design.csv", 1))) return st;
  fprintf(f.f, "zone,channel,active_layers,voltage_V,area_mm2,stretch_min,stretch_max,"
               "stretch_zone\n");
  for (int z = 1; z <= d->nz; z++)
    if (d->area[z] > 0)
      fprintf(f.f, "%d,%d,%d,%.6g,%.6g,%.6f,%.6f,%.6f\n", z, d->vars == DM_DESIGN_VOLTAGES ? z : 1,
              d->layers[z], d->volts[z], d->area[z], d->lam_lo[z], d->lam_hi[z], d->lam_zone[z]);
  if ((st = dm_outfile_commit(&f))) return st;
  files[(*nf)++] = "design.csv";
  /* the target and the design's fields on the grid */
  if ((st = dm_outfile_open(&f, dir, "design_map.csv", 1))) return st;
  fprintf(f.f, "x_mm,y_mm,z_mm,stretch,field_V2,zone\n");
  for (size_t k = 0; k < N; k++)
    if (d->zone[k] >= 0)
      fprintf(f.f, "%.6f,%.6f,%.8g,%.8f,%.6g,%d\n", g->x0 + (double)(k % g->nx) * g->h,
              g->y0 + (double)(k / g->nx) * g->h, g->z[k], d->lam[k], d->fv2[k], d->zone[k]);
  if ((st = dm_outfile_commit(&f))) return st;
  files[(*nf)++] = "design_map.csv";
  /* the pattern, twice */
  char ypath[PATH_MAX], gpath[PATH_MAX];
  if ((st = dm_outfile_open(&f, dir, "stiffeners.yaml", 1))) return st;
  dm_pattern_write_yaml(f.f, &d->pattern);
  if ((st = dm_outfile_commit(&f))) return st;
  snprintf(ypath, sizeof ypath, "%s", f.path);
  files[(*nf)++] = "stiffeners.yaml";
  const double origin[2] = {o->gcode_origin.v[0], o->gcode_origin.v[1]};
  if ((st = dm_outfile_open(&f, dir, "stiffeners.gcode", 1))) return st;
  if ((st = dm_pattern_write_gcode(f.f, &d->pattern, origin, o->filament))) {
    dm_outfile_abort(&f);
    return st;
  }
  if ((st = dm_outfile_commit(&f))) return st;
  snprintf(gpath, sizeof gpath, "%s", f.path);
  files[(*nf)++] = "stiffeners.gcode";
  if ((st = readback(ypath, gpath, a, d, origin, s))) return st;
  /* electrode masks: every interface of the active stack that carries one */
  const int pb = a->passive_bottom >= 0 ? a->passive_bottom : (a->layers - a->active_layers) / 2;
  for (int k = 0; k <= a->active_layers; k++) {
    int any = 0;
    const int need =
        d->vars == DM_DESIGN_LAYERS ? dm_design3d_interface_min_layers(a->active_layers, k) : 1;
    for (int z = 1; z <= d->nz; z++) any |= d->area[z] > 0 && d->layers[z] >= need;
    if (!any) continue;
    snprintf(names[*nf], 32, "electrodes_%d.svg", pb + k);
    if ((st = dm_outfile_open(&f, dir, names[*nf], 1))) return st;
    dm_design3d_write_svg(f.f, d, a, k);
    if ((st = dm_outfile_commit(&f))) return st;
    files[*nf] = names[*nf];
    (*nf)++;
  }
  /* the zones as polygons (design.yaml's electrodes) */
  if ((st = dm_outfile_open(&f, dir, "electrode_zones.csv", 1))) return st;
  dm_design3d_write_masks(f.f, d, s->map, &s->nmask);
  if ((st = dm_outfile_commit(&f))) return st;
  if (strlen(f.path) >= sizeof s->mask_path)
    return dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: the path of electrode_zones.csv is "
                        "longer than %d characters",
                        (int)sizeof s->mask_path - 1);
  snprintf(s->mask_path, sizeof s->mask_path, "%.255s", f.path);
  files[(*nf)++] = "electrode_zones.csv";
  for (int z = 1; z <= d->nz; z++)
    if (s->map[z]) s->volts[s->map[z] - 1] = zone_volts(d, z);
  if ((st = write_yaml(dir, a, mo, d, o, s))) return st;
  files[(*nf)++] = "design.yaml";
  if (plots) {
    double *zf = malloc(sizeof(double) * N), *zl = malloc(sizeof(double) * N);
    if (!zf || !zl) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    for (size_t k = 0; !st && k < N; k++)
      zf[k] = d->zone[k] >= 0 ? g->z[k] : NAN, zl[k] = d->zone[k] >= 0 ? d->zone[k] : NAN;
    const dm_mapopts hz = {NAN, NAN, 1, 1}, zz = {-0.5, d->nz + 0.5, 0, 1};
    if (!st && !(st = map_png(dir, "target.png", "Target height over the electrode", "z (mm)", g,
                              zf, &hz)))
      files[(*nf)++] = "target.png";
    char title[128];
    snprintf(title, sizeof title, "Electrode zones (level sets of the stretch), %s",
             d->vars == DM_DESIGN_LAYERS ? "active layers" : "voltage channels");
    if (!st &&
        !(st = map_png(dir, "zones.png", title,
                       d->vars == DM_DESIGN_LAYERS ? "active layers" : "channel", g, zl, &zz)))
      files[(*nf)++] = "zones.png";
    if (!st && !(st = pattern_png(dir, d, a))) files[(*nf)++] = "pattern.png";
    free(zf), free(zl);
  }
  s->t_files = dm_cli_wtime() - t0;
  return st;
}

/* the FE height map on a 0.25 mm grid (mm), nodes beyond the deformed
 * outline empty */
static dm_status fe_grid(PetscInt n, const PetscReal *xyz, dm_grid *g)
{
  double *x = calloc((size_t)(3 * (n + 1)), sizeof(double));
  if (!x) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  double *y = x + n, *z = y + n, rmax = 0;
  for (PetscInt i = 0; i < n; i++)
    x[i] = 1e3 * xyz[3 * i], y[i] = 1e3 * xyz[3 * i + 1],
    z[i] = DM_DESIGN3D_UP * 1e3 * xyz[3 * i + 2], /* the design's heights */
        rmax = fmax(rmax, hypot(x[i], y[i]));
  dm_status st = dm_grid_from_points((size_t)n, x, y, z, 0.25, g, NULL);
  free(x);
  for (int j = 0; !st && j < g->ny; j++)
    for (int i = 0; i < g->nx; i++)
      if (hypot(g->x0 + i * g->h, g->y0 + j * g->h) > rmax) g->z[j * g->nx + i] = NAN;
  return st;
}

static dm_status grid_csv(const char *dir, const char *name, const char *col, const dm_grid *g,
                          const double *v)
{
  dm_outfile f;
  dm_status st = dm_outfile_open(&f, dir, name, 1);
  if (st) return st;
  fprintf(f.f, "x_mm,y_mm,%s\n", col);
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++)
      if (isfinite(v[j * g->nx + i]))
        fprintf(f.f, "%.6f,%.6f,%.6f\n", g->x0 + i * g->h, g->y0 + j * g->h, v[j * g->nx + i]);
  return dm_outfile_commit(&f);
}

/* Stage 2 and 3: the 3D solver on the design (polygon zones at the
 * closed form's voltages, the rim free), TAO over the zone voltages, the
 * result re-solved from 0 V; design_heightmap.csv, error.csv, figures. */
static PetscErrorCode fe_stage(const dm_actuator *a, const dm_meshopts *mo, const dm_design3d *d,
                               const d3_opts *o, const dm_design3d_common *c, const char *dir,
                               int plots, d3_stats *s, const char **files, int *nf)
{
  dm_actuator *b;
  dm_meshopts m = *mo;
  dm_status st;
  int nseg = 0;
  dm_segment *seg = NULL;
  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(1, &b));
  *b = *a;
  b->voltage_max = d->voltage, b->rings_count = 0, b->rings_radii.n = 0;
  b->zone_radii.n = 0, b->zone_layers.n = 0, b->zone_scale.n = s->nmask;
  for (int z = 1; z <= d->nz; z++)
    if (s->map[z]) {
      const int k = s->map[z] - 1;
      b->zone_scale.v[k] = s->volts[k] / d->voltage;
      if (d->vars == DM_DESIGN_LAYERS)
        b->zone_layers.v[k] = d->layers[z], b->zone_layers.n = s->nmask;
    }
  snprintf(b->zone_masks, sizeof b->zone_masks, "%s", s->mask_path);
  snprintf(m.support, sizeof m.support, "centre");
  /* the design's pattern, checked against the symmetry asked for */
  st = dm_actuator_build(b);
  if (!st) st = dm_meshopts_choose_model(b, &m);
  if (!st) st = dm_pattern_check_symmetry(&d->pattern, m.symmetry, 1e-6 * a->radius);
  if (!st) st = dm_pattern_segments(&d->pattern, 0.25 * m.inplane_size, &nseg, &seg);
  if (st) {
    s->fe_input = 1;
    snprintf(s->fe_msg, sizeof s->fe_msg, "%s", dm_error_message());
    PetscCall(PetscFree(b));
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", s->fe_msg);
  }
  dm_design3d_fe F;
  const double H = 1e-3 * d->height;
  PetscCall(DemorphDesign3DFECreate(b, &m, nseg, seg, &d->g, H, s->nmask, o->fe_steps, &F));
  free(seg);
  F.fe.progress = 1, F.fe.t0 = dm_cli_wtime();
  F.J_accept = o->accept * o->accept;
  double p[DM_LIST_MAX], lo[DM_LIST_MAX], hi[DM_LIST_MAX], J;
  PetscBool ok;
  for (int k = 0; k < s->nmask; k++) p[k] = s->volts_cf[k] = s->volts[k];
  /* stage 2: the closed form from 0 V */
  PetscCall(DemorphDesignFESolve(&F.fe, p, &ok));
  PetscCheck(ok, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED,
             "the closed-form design has no FE equilibrium");
  PetscCall(DemorphDesign3DFEObjective(&F, &J, NULL));
  s->rms_cf = F.rms, s->max_cf = F.maxerr, s->fe_done = 1, s->fe_ok = 1;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "FE of the closed form: RMS %.4f mm (%.2f %% of H)\n",
                        1e3 * F.rms, 100 * F.rms / H));
  if (!strcmp(o->fe, "refine") && F.rms > o->accept * H) {
    /* stage 3: bounds 0..the design voltage, tightened by the breakdown
     * limit of each zone's closed-form stretch */
    for (int z = 1; z <= d->nz; z++)
      if (s->map[z]) {
        const int k = s->map[z] - 1;
        lo[k] = 0, hi[k] = c->voltage;
        if (c->bd->Eb > 0) hi[k] = fmin(hi[k], dm_design3d_zone_vmax(a, d, z, c->bd, c->bmargin));
        s->vmax[k] = hi[k];
      }
    PetscCall(DemorphDesign3DFEOptimise(&F, p, lo, hi, c->max_it, &ok));
    s->tao_reason = F.fe.tao_reason, s->fe_ok = ok, s->refined = 1;
    for (int k = 0; k < s->nmask; k++) s->volts[k] = p[k];
    /* re-verified from 0 V */
    F.fe.sigma = 0;
    PetscCall(DemorphDesignFESolve(&F.fe, p, &ok));
    PetscCheck(ok, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED,
               "the refined design has no FE equilibrium from 0 V");
  }
  PetscCall(DemorphDesign3DFEObjective(&F, &J, NULL));
  s->rms_fe = F.rms, s->max_fe = F.maxerr, s->nvert = F.npts;
  /* the ramp from 0 V may reach another equilibrium than the one TAO
   * walked to (the oblique round trip: 2.6 % there, 25 % from 0 V): not
   * a refined design, a stop (exit 3) */
  if (s->refined && F.rms > 1.5 * F.fe.best_rms && F.rms > o->accept * H)
    s->fe_ok = 0, s->branch = 1, s->rms_best = F.fe.best_rms;
  s->nsolves = F.fe.nsolves, s->nnewton = F.fe.nnewton, s->ngrad = F.fe.ngrad;
  s->t_solve = F.fe.t_solve, s->t_grad = F.fe.t_grad;
  PetscInt n;
  PetscReal *xyz, apex[3];
  PetscCall(DemorphSimTopPoints(&F.fe.sim, &n, &xyz, apex));
  if (!dm_cli_rank()) {
    dm_grid g = {0}, t = {0};
    dm_register_out r = {0};
    st = fe_grid(n, xyz, &g);
    /* the target over the electrode, and the FE map registered onto it */
    if (!st) st = dm_grid_alloc(&t, d->g.nx, d->g.ny, d->g.x0, d->g.y0, d->g.h);
    for (size_t k = 0; !st && k < (size_t)t.nx * t.ny; k++)
      t.z[k] = d->zone[k] >= 0 ? d->g.z[k] : NAN;
    if (!st) st = dm_grid_register(&t, &g, 1, &r);
    if (!st) {
      s->reg_rms = r.rms, s->reg_max = r.max, s->reg_pct = 100 * r.rms / d->height;
      s->reg_angle = r.angle_deg;
      for (int i = 0; i < 3; i++) s->reg_t[i] = r.t[i];
    }
    if (!st && !(st = grid_csv(dir, "design_heightmap.csv", "z_mm", &g, g.z)))
      files[(*nf)++] = "design_heightmap.csv";
    if (!st && !(st = grid_csv(dir, "error.csv", "error_mm", &t, r.diff)))
      files[(*nf)++] = "error.csv";
    if (!st && (st = write_yaml(dir, a, mo, d, o, s)) == DM_OK) {
    }
    if (!st && plots) {
      const dm_mapopts hz = {NAN, NAN, 1, 1}, ez = {NAN, NAN, 0, 1};
      char title[160];
      snprintf(title, sizeof title, "FE of the %s design (rim free): height",
               s->refined ? "refined" : "closed-form");
      if (!(st = map_png(dir, "design_heightmap.png", title, "z (mm)", &g, g.z, &hz)))
        files[(*nf)++] = "design_heightmap.png";
      snprintf(title, sizeof title,
               "FE - target after rigid alignment: RMS %.3f mm (%.1f %% of %.2f mm)", r.rms,
               s->reg_pct, d->height);
      if (!st && !(st = map_png(dir, "error.png", title, "error (mm)", &t, r.diff, &ez)))
        files[(*nf)++] = "error.png";
    }
    dm_register_free(&r);
    dm_grid_free(&g), dm_grid_free(&t);
  }
  PetscCall(PetscFree(xyz));
  PetscCall(DemorphDesign3DFEDestroy(&F));
  PetscCall(PetscFree(b));
  {
    int e = st != DM_OK;
    MPI_Bcast(&e, 1, MPI_INT, 0, PETSC_COMM_WORLD);
    PetscCheck(!e, PETSC_COMM_WORLD, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
  }
  PetscFunctionReturn(0);
}

static void fe_summary(FILE *f, const dm_design3d *d, const d3_opts *o, const dm_design3d_common *c,
                       const d3_stats *s)
{
  if (!s->fe_done) {
    fprintf(
        f,
        "stage_2_fe_verification: not done (-design_fe none)\nstage_3_fe_refinement: not done\n");
    return;
  }
  const double H = d->height;
  fprintf(
      f,
      "stage_2_fe_verification: done (3D solver, polygon zones of electrode_zones.csv, "
      "support centre: rim free)\nfe_closed_form_rms_mm: %.6g\nfe_closed_form_rms_percent: %.4g\n"
      "fe_closed_form_max_mm: %.6g\n",
      1e3 * s->rms_cf, 100e3 * s->rms_cf / H, 1e3 * s->max_cf);
  fprintf(f, "stage_3_fe_refinement: %s\n",
          s->refined ? (s->fe_ok ? "done (TAO BLMVM over the zone voltages, adjoint gradients)"
                                 : "STOPPED (TAO did not converge; the best design evaluated)")
          : !strcmp(o->fe, "refine") ? "not needed (the closed form meets -design_accept)"
                                     : "not done (-design_fe verify)");
  fprintf(f, "design_accept: %g\naccepted: %s\n", o->accept,
          s->reg_pct <= 100 * o->accept ? "yes (registered RMS within -design_accept)"
                                        : "no (registered RMS above -design_accept)");
  if (s->branch)
    fprintf(f,
            "reverification: the ramp from 0 V reached another equilibrium (%.4g %% of the "
            "height, against %.4g %% where TAO stopped): the refined voltages' state depends on "
            "the path\n",
            100e3 * s->rms_fe / H, 100e3 * s->rms_best / H);
  if (s->refined) {
    fprintf(f, "tao_reason: %d (%s)\n", s->tao_reason,
            TaoConvergedReasons ? TaoConvergedReasons[s->tao_reason] : "?");
    for (int z = 1; z <= d->nz; z++)
      if (s->map[z])
        fprintf(f, "zone_%d_voltage_V: closed_form %.6g refined %.6g bound %.6g\n", z,
                s->volts_cf[s->map[z] - 1], s->volts[s->map[z] - 1], s->vmax[s->map[z] - 1]);
  }
  if (c->bd->Eb > 0) {
    fprintf(f, "breakdown_limit: %g x Eb, Eb = %g V/m (exponent %g)\n", c->bmargin, c->bd->Eb,
            c->bd->exponent);
    int at = 0;
    for (int k = 0; k < s->nmask; k++) at += s->refined && s->volts[k] >= s->vmax[k] * (1 - 1e-6);
    fprintf(f, "breakdown_zones_at_bound: %d\n", at);
  }
  fprintf(
      f,
      "fe_final_from_0V_rms_mm: %.6g\nfe_final_from_0V_rms_percent: %.4g\nfe_final_max_mm: %.6g\n"
      "fe_top_vertices: %d\n"
      "registered_rms_mm: %.6g\nregistered_rms_percent_of_height: %.4g\nregistered_max_mm: %.6g\n"
      "registered_rotation_deg: %.4g\nregistered_translation_mm: %.4g %.4g %.4g\n"
      "fe_solves: %d\nfe_newton_iterations: %d\nfe_gradients: %d\ntime_fe_solves_s: %.3f\n"
      "time_fe_gradients_s: %.3f\ntime_per_gradient_s: %.3f\n",
      1e3 * s->rms_fe, 100e3 * s->rms_fe / H, 1e3 * s->max_fe, s->nvert, s->reg_rms, s->reg_pct,
      s->reg_max, s->reg_angle, s->reg_t[0], s->reg_t[1], s->reg_t[2], s->nsolves, s->nnewton,
      s->ngrad, s->t_solve, s->t_grad, s->ngrad ? s->t_grad / s->ngrad : 0.0);
}

int dm_cli_design3d(dm_actuator *a, const dm_meshopts *mo, const dm_design3d_common *c,
                    const dm_outopts *out, double t0)
{
  const char *cmd = "design";
  d3_opts o;
  dm_status st = dm_options_read(&dm_design3d_options, &o);
  if (!st) st = dm_options_check_unused();
  const int shape = c->shape[0] != 0;
  if (!st && c->profile[0])
    st =
        dm_error_set(DM_ERR_INPUT, "option -target_profile is the axisymmetric target (r_mm,z_mm); "
                                   "with -dimension 3 give -target_heightmap FILE.csv "
                                   "(x_mm,y_mm,z_mm) or -target_shape");
  if (!st && shape == !!o.heightmap[0])
    st = dm_error_set(DM_ERR_INPUT, "give one of -target_heightmap FILE.csv or -target_shape "
                                    "elliptic_cone|cap|saddle|bumps");
  if (!st && !(c->voltage > 0 && isfinite(c->voltage)))
    st = dm_error_set(DM_ERR_INPUT, "option -design_voltage: must be > 0 V (got %g)", c->voltage);
  if (!st && (o.channels < 1 || o.channels > DM_LIST_MAX))
    st = dm_error_set(DM_ERR_INPUT, "option -design_channels: %d is outside 1..%d", o.channels,
                      DM_LIST_MAX);
  if (!st && !(o.ring_spacing >= 2 * a->rings_width && o.ring_spacing < a->electrode_radius))
    st = dm_error_set(DM_ERR_INPUT,
                      "option -design_ring_spacing: %g m must be at least two line widths "
                      "(-rings_width %g m) and less than the electrode radius",
                      o.ring_spacing, a->rings_width);
  if (!st && !(o.grid_spacing >= 0))
    st = dm_error_set(DM_ERR_INPUT, "option -design_grid_spacing: must be >= 0 m");
  if (!st && (o.center.n != 2 || o.gcode_origin.n != 2))
    st = dm_error_set(DM_ERR_INPUT, "options -target_center and -design_gcode_origin: two values "
                                    "x,y (m)");
  if (!st && !(o.filament > 0))
    st = dm_error_set(DM_ERR_INPUT, "option -design_filament_diameter: must be > 0 m");
  if (!st && (o.annular < 1 || o.annular > DM_LIST_MAX))
    st = dm_error_set(DM_ERR_INPUT, "option -design_annular_zones: 1..%d", DM_LIST_MAX);
  if (st) return dm_cli_fail(cmd, st);
  d3_stats s = {0};
  dm_grid g = {0};
  char kind[160] = "named shape";
  double tt = dm_cli_wtime();
  if (shape) {
    dm_shape3d sh;
    memset(&sh, 0, sizeof sh);
    snprintf(sh.shape, sizeof sh.shape, "%s", c->shape);
    sh.height = c->height, sh.width = c->width, sh.width_y = o.width_y, sh.saddle = o.saddle;
    sh.center[0] = o.center.v[0], sh.center[1] = o.center.v[1];
    sh.bump_centers = o.bump_centers, sh.bump_heights = o.bump_heights;
    const double h = o.grid_spacing > 0 ? 1e3 * o.grid_spacing : 0.1e3 * o.ring_spacing;
    st = dm_target3d_shape(&sh, a->radius, a->electrode_radius, h, &g);
  } else {
    st = dm_cli_load_heightmap(o.heightmap, 1e3 * o.grid_spacing, &g, kind, sizeof kind);
    if (st && !strstr(dm_error_message(), "target"))
      dm_error_prefix(st, "option -target_heightmap: ");
  }
  if (!st) st = dm_target3d_check(&g, a, o.ring_spacing);
  if (st) {
    dm_grid_free(&g);
    if (!shape && !strstr(dm_error_message(), o.heightmap))
      dm_error_prefix(st, "option -target_heightmap %s: ", o.heightmap);
    return dm_cli_fail(cmd, st);
  }
  s.t_target = dm_cli_wtime() - tt;
  tt = dm_cli_wtime();
  const dm_design3d_opts dopt = {!strcmp(c->vars, "layers") ? DM_DESIGN_LAYERS : DM_DESIGN_VOLTAGES,
                                 o.channels, c->voltage, o.ring_spacing};
  dm_design3d *d = calloc(1, sizeof *d);
  if (!d) {
    dm_grid_free(&g);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  }
  st = dm_design3d_closed_form(a, &g, &dopt, d);
  dm_grid_free(&g);
  if (st) {
    free(d);
    return dm_cli_fail(cmd, st);
  }
  s.t_closed = dm_cli_wtime() - tt;
  int code = 0;
  /* breakdown: every zone's closed-form true field below margin x Eb, else
   * exit 2 before any file or FE solve */
  st = dm_design3d_breakdown_check(a, d, c->bd, c->bmargin);
  if (st) {
    dm_design3d_free(d);
    free(d);
    return dm_cli_fail(cmd, st);
  }
  const char *files[DM_LIST_MAX + 40];
  static char names[DM_LIST_MAX + 40][32];
  int nf = 0;
  const char *dir = out->output_dir;
  if (!dm_cli_rank()) {
    if ((st = dm_output_mkdir(dir)) ||
        (st = write_files(dir, a, mo, d, &o, out->plots, &s, files, &nf, names)))
      code = dm_cli_fail(cmd, st);
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  MPI_Bcast(&s, (int)sizeof s, MPI_BYTE, 0, PETSC_COMM_WORLD);
  if (code) {
    dm_design3d_free(d);
    free(d);
    return code;
  }
  /* FE: verification of the closed form, refinement, re-verification */
  if (strcmp(o.fe, "none")) {
    tt = dm_cli_wtime();
    const PetscErrorCode ierr = fe_stage(a, mo, d, &o, c, dir, out->plots, &s, files, &nf);
    s.t_fe = dm_cli_wtime() - tt;
    if (ierr) {
      dm_design3d_free(d);
      free(d);
      return dm_cli_fail(cmd, dm_error_set(s.fe_input ? DM_ERR_INPUT : DM_ERR_SYSTEM,
                                           "FE stage: %s", s.fe_input ? s.fe_msg : "PETSc error"));
    }
  }
  if (!dm_cli_rank()) {
    dm_summary sm;
    if ((st = dm_summary_begin(&sm, dir, cmd,
                               "3D metric design: contour-line stiffeners, "
                               "electrode zones as level sets of the stretch")))
      code = dm_cli_fail(cmd, st);
    if (!code) {
      fprintf(sm.f, "dimension: 3\ntarget: %s\ntarget_kind: %s\n", shape ? c->shape : o.heightmap,
              kind);
      if (shape)
        fprintf(sm.f,
                "target_height_m: %g\ntarget_width_m: %g\ntarget_width_y_m: %g\n"
                "target_center_m: %g %g\ntarget_saddle_per_m: %g\n",
                c->height, c->width, o.width_y, o.center.v[0], o.center.v[1], o.saddle);
      fprintf(sm.f,
              "design_variables: %s\ndesign_voltage_V: %g\ndesign_channels: %d\n"
              "design_ring_spacing_m: %g\ngrid_spacing_mm: %.6g\ngrid: %d x %d\n",
              c->vars, c->voltage, d->nz, o.ring_spacing, d->g.h, d->g.nx, d->g.ny);
      dm_actuator_print(sm.f, a);
      dm_summary_section(&sm, "result");
      fprintf(sm.f,
              "stage_1_closed_form: done\ntarget_height_range_mm: %.6g\n"
              "stretch_max_target: %.6f\nstretch_max_reachable: %.6f\n"
              "stretch_quantisation_rms: %.6g\nstretch_quantisation_max: %.6g\n",
              d->height, d->lam_max_target, d->lam_max_reach, d->lam_rms_err, d->lam_max_err);
      int nzu = 0;
      for (int z = 1; z <= d->nz; z++) nzu += d->area[z] > 0;
      fprintf(sm.f, "zones_used: %d\nzone_0_area_mm2: %.6g\n", nzu, d->area[0]);
      for (int z = 1; z <= d->nz; z++)
        if (d->area[z] > 0)
          fprintf(sm.f,
                  "zone_%d: layers %d voltage_V %.6g area_mm2 %.6g stretch %.5f..%.5f "
                  "(zone %.5f) loops %d\n",
                  z, d->layers[z], d->volts[z], d->area[z], d->lam_lo[z], d->lam_hi[z],
                  d->lam_zone[z], d->zone_loops[z].n);
      int top = 0;
      for (int i = 0; i < d->pattern.n; i++) top += d->pattern.curves[i].face == DM_FACE_TOP;
      fprintf(sm.f,
              "contour_levels: %d\nstiffeners: %d\nstiffeners_top: %d\nstiffeners_bottom: %d\n"
              "stiffener_length_mm: %.6f\nloops_or_pieces_dropped: %d\nlines_cut_at_saddles: %d\n",
              d->nlevels, d->pattern.n, top, d->pattern.n - top, 1e3 * pattern_length(&d->pattern),
              d->dropped_small, d->cut_saddle);
      fprintf(sm.f, "critical_points: %d\n", d->ncrit);
      for (int i = 0; i < d->ncrit; i++)
        fprintf(sm.f, "critical_%d: %s at %.3f %.3f mm\n", i + 1,
                d->crit[i].kind > 0   ? "maximum"
                : d->crit[i].kind < 0 ? "minimum"
                                      : "saddle",
                d->crit[i].x, d->crit[i].y);
      fprintf(sm.f,
              "readback_yaml_curves: %d\nreadback_yaml_length_rel_err: %.3g\n"
              "readback_gcode_curves: %d\nreadback_gcode_length_rel_err: %.3g\n"
              "readback_gcode_max_point_err_m: %.3g\n",
              s.yaml_n, s.yaml_len_err, s.gcode_n, s.gcode_len_err, s.gcode_pt_err);
      fe_summary(sm.f, d, &o, c, &s);
      fprintf(
          sm.f,
          "time_target_s: %.3f\ntime_closed_form_s: %.3f\ntime_files_s: %.3f\ntime_fe_s: %.3f\n",
          s.t_target, s.t_closed, s.t_files, s.t_fe);
      st = dm_summary_end(&sm, nf, files, s.fe_done && !s.fe_ok ? 3 : 0,
                          s.fe_done && !s.fe_ok ? "FE refinement did not converge" : NULL,
                          dm_cli_wtime() - t0);
      if (st) code = dm_cli_fail(cmd, st);
    }
    if (!code && s.fe_done && !s.fe_ok)
      code = dm_cli_fail(cmd, dm_error_set(DM_ERR_SOLVE,
                                           "FE refinement: %s (the best design is written, "
                                           "flagged in summary.txt)",
                                           s.branch ? "the refined design's state is not reached "
                                                      "from 0 V (another equilibrium)"
                                                    : "TAO stopped without converging"));
    if (!code || (s.fe_done && !s.fe_ok)) {
      if (s.fe_done)
        printf("FE (3D solver, polygon zones, rim free): closed form RMS %.4f mm, %s RMS %.4f "
               "mm = %.2f %% of the height after rigid alignment (max %.4f mm)\n",
               1e3 * s.rms_cf, s.refined ? "refined" : "verified", s.reg_rms, s.reg_pct, s.reg_max);
      printf("3D closed-form design: target height %.4g mm, largest stretch %.4f (reachable "
             "%.4f at %g V)\n",
             d->height, d->lam_max_target, d->lam_max_reach, c->voltage);
      for (int z = 1; z <= d->nz; z++)
        if (d->area[z] > 0)
          printf("  zone %d: %d layers, %.1f V, %.2f mm^2, stretch %.4f..%.4f\n", z, d->layers[z],
                 d->volts[z], d->area[z], d->lam_lo[z], d->lam_hi[z]);
      printf("stiffeners: %d contour lines, %.1f mm; stretch quantisation RMS %.2g; G-code "
             "read back to %.2g relative length\n",
             d->pattern.n, 1e3 * pattern_length(&d->pattern), d->lam_rms_err, s.gcode_len_err);
      dm_cli_print_results(dir, nf, files);
    }
  }
  dm_design3d_free(d);
  free(d);
  return code;
}
