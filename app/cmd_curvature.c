/* demorph curvature: Gaussian/mean curvature maps, cone/sphere/plane fits and
 * the Gauss-Bonnet check of a measured or simulated height map. */
#include "cli.h"
#include "demorph/csv.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/scan.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  double spacing, window, excl_apex, excl_rim, gb_radius;
  int max_points;
  char level[DM_STR_MAX];
} cv_opts;

#define OFF(f) offsetof(cv_opts, f)
static const dm_optspec cv_specs[] = {
    {"grid_spacing", DM_OPT_REAL, OFF(spacing), "0", "m", NULL,
     "resampling grid spacing (0: the file's grid, or the point density)"},
    {"window_mm", DM_OPT_REAL, OFF(window), "2", "mm", NULL,
     "side of the square quadric-fit window (at least 2 grid spacings)"},
    {"level", DM_OPT_STRING, OFF(level), "rim", "-", "rim|none",
     "remove the plane of the rim from the height map"},
    {"fit_exclude_apex_mm", DM_OPT_REAL, OFF(excl_apex), "1", "mm", NULL,
     "cone fit: leave out this horizontal radius around the apex"},
    {"fit_exclude_rim_mm", DM_OPT_REAL, OFF(excl_rim), "0.5", "mm", NULL,
     "cone fit: leave out this band at the edge of the data"},
    {"fit_max_points", DM_OPT_INT, OFF(max_points), "200000", "-", NULL,
     "fits use at most this many nodes (evenly thinned)"},
    {"gauss_bonnet_radius_mm", DM_OPT_REAL, OFF(gb_radius), "0", "mm", NULL,
     "disk around the apex for the integral of K dA (0: 3 windows, kept inside the data)"},
};
static const dm_optgroup cv_options = {"Curvature and shape fits", cv_specs,
                                       sizeof cv_specs / sizeof cv_specs[0]};
static const dm_optgroup *const cv_groups[] = {&cv_options, &dm_output_options, NULL};

/* Build the grid from whichever format the file is: point cloud
 * (x_mm,y_mm,z_mm), axisymmetric profile (r_mm,z_mm) revolved, or gridded
 * (first row x values, first column y values). */
static dm_status load_grid(const char *path, double h, dm_grid *g, char *kind, size_t nk)
{
  dm_csv t;
  dm_status st = dm_csv_read(path, DM_CSV_ALLOW_NAN, &t);
  if (st) return st;
  int cx, cy, cz, cr;
  if ((st = dm_csv_use(&t, "x_mm", &cx)) || (st = dm_csv_use(&t, "y_mm", &cy)) ||
      (st = dm_csv_use(&t, "z_mm", &cz)) || (st = dm_csv_use(&t, "r_mm", &cr))) {
    dm_csv_free(&t);
    return st;
  }
  if (cx >= 0 && cy >= 0 && cz >= 0) {
    snprintf(kind, nk, "point cloud, %zu points", t.nrow);
    double *x = malloc(sizeof(double) * (3 * t.nrow + 1));
    if (!x)
      st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    else {
      double *y = x + t.nrow, *z = y + t.nrow;
      for (size_t i = 0; i < t.nrow; i++)
        x[i] = dm_csv_at(&t, i, cx), y[i] = dm_csv_at(&t, i, cy), z[i] = dm_csv_at(&t, i, cz);
      st = dm_grid_from_points(t.nrow, x, y, z, h, g);
      free(x);
    }
  } else if (cr >= 0 && cz >= 0) {
    /* axisymmetric profile z(r) revolved about the axis */
    double rmax = 0;
    for (size_t i = 0; i < t.nrow; i++) rmax = fmax(rmax, dm_csv_at(&t, i, cr));
    if (t.nrow < 3 || !(rmax > 0))
      st = dm_error_set(DM_ERR_INPUT, "%s: a profile needs at least 3 points with r_mm > 0", path);
    for (size_t i = 1; !st && i < t.nrow; i++)
      if (!(dm_csv_at(&t, i, cr) > dm_csv_at(&t, i - 1, cr)))
        st = dm_error_set(DM_ERR_INPUT, "%s:%zu: r_mm must increase", path, t.lines[i]);
    if (!st) {
      if (!(h > 0)) h = rmax / 200;
      const int n = 2 * (int)floor(rmax / h) + 1;
      snprintf(kind, nk, "axisymmetric profile, %zu points, revolved", t.nrow);
      st = dm_grid_alloc(g, n, n, -(n / 2) * h, -(n / 2) * h, h);
      for (int j = 0; !st && j < n; j++)
        for (int i = 0; i < n; i++) {
          const double r = hypot(g->x0 + i * h, g->y0 + j * h);
          if (r > rmax) continue;
          size_t k = 1;
          while (k < t.nrow - 1 && dm_csv_at(&t, k, cr) < r) k++;
          const double r0 = dm_csv_at(&t, k - 1, cr), r1 = dm_csv_at(&t, k, cr);
          const double s = r <= r0 ? 0 : (r - r0) / (r1 - r0);
          g->z[(size_t)j * n + i] = (1 - s) * dm_csv_at(&t, k - 1, cz) + s * dm_csv_at(&t, k, cz);
        }
    }
  } else {
    /* gridded: the header's cells after the first are x values */
    int grid = t.ncol >= 4 && t.nrow >= 3;
    double *xs = malloc(sizeof(double) * (size_t)t.ncol);
    if (!xs) st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    for (int i = 1; !st && grid && i < t.ncol; i++) grid = !dm_parse_real(t.names[i], &xs[i]);
    if (!st && !grid)
      st = dm_error_set(DM_ERR_INPUT,
                        "%s: not a height map: expected columns x_mm,y_mm,z_mm (point cloud), "
                        "r_mm,z_mm (profile), or a grid whose first row holds x values and first "
                        "column y values (mm)",
                        path);
    if (!st) {
      const int nx = t.ncol - 1, ny = (int)t.nrow;
      const double hx = (xs[nx] - xs[1]) / (nx - 1), y0 = dm_csv_at(&t, 0, 0),
                   hy = (dm_csv_at(&t, t.nrow - 1, 0) - y0) / (ny - 1);
      /* coordinates are written with few digits: uniform to 0.1 % of a spacing */
      int uniform = hx > 0 && fabs(hy - hx) <= 1e-3 * hx;
      for (int i = 1; uniform && i <= nx; i++)
        uniform = fabs(xs[i] - xs[1] - (i - 1) * hx) <= 1e-3 * hx;
      for (int j = 0; uniform && j < ny; j++)
        uniform = fabs(dm_csv_at(&t, (size_t)j, 0) - y0 - j * hy) <= 1e-3 * hx;
      if (!(hx > 0) || isnan(y0) || isnan(hy))
        st = dm_error_set(DM_ERR_INPUT, "%s: grid coordinates must increase", path);
      else if (uniform && !(h > 0)) {
        snprintf(kind, nk, "grid %d x %d", nx, ny);
        st = dm_grid_alloc(g, nx, ny, xs[1], y0, hx);
        for (int j = 0; !st && j < ny; j++)
          for (int i = 0; i < nx; i++) g->z[(size_t)j * nx + i] = dm_csv_at(&t, (size_t)j, i + 1);
        if (!st) st = dm_grid_fill_holes(g);
      } else {
        /* irregular or re-spaced grid: resample as points */
        snprintf(kind, nk, "grid %d x %d, resampled", nx, ny);
        const size_t np = (size_t)nx * ny;
        double *x = malloc(sizeof(double) * 3 * np);
        if (!x)
          st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
        else {
          double *y = x + np, *z = y + np;
          for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
              const size_t k = (size_t)j * nx + i;
              x[k] = xs[i + 1], y[k] = dm_csv_at(&t, (size_t)j, 0),
              z[k] = dm_csv_at(&t, (size_t)j, i + 1);
            }
          st = dm_grid_from_points(np, x, y, z, h, g);
          free(x);
        }
      }
    }
    free(xs);
  }
  dm_csv_free(&t);
  if (st == DM_ERR_INPUT && !strstr(dm_error_message(), path)) dm_error_prefix(st, "%s: ", path);
  return st;
}

static int cmp_d(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Transpose a grid array to the x-major order of dm_plot_map and plot it. */
static dm_status map_png(const char *dir, const char *name, const char *title, const char *zlabel,
                         const dm_grid *g, const double *v, const dm_mapopts *o)
{
  double *t = malloc(sizeof(double) * (size_t)g->nx * g->ny);
  if (!t) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  for (int j = 0; j < g->ny; j++)
    for (int i = 0; i < g->nx; i++) t[(size_t)i * g->ny + j] = v[(size_t)j * g->nx + i];
  dm_status st = dm_plot_map(dir, name, title, "x (mm)", "y (mm)", zlabel, g->nx, g->ny, g->x0,
                             g->x0 + (g->nx - 1) * g->h, g->y0, g->y0 + (g->ny - 1) * g->h, t, o);
  free(t);
  return st;
}

static int run_curvature(int npos, char **pos)
{
  const char *cmd = "curvature";
  cv_opts o;
  dm_outopts out;
  dm_status st;
  memset(&o, 0, sizeof o);
  if ((st = dm_options_read(&cv_options, &o)) || (st = dm_cli_read_output(cmd, &out)) ||
      (st = dm_options_check_unused()))
    return dm_cli_fail(cmd, st);
  if (npos != 1)
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_INPUT, "needs exactly one height-map file"));
  if (o.spacing < 0 || !(o.window > 0) || o.excl_apex < 0 || o.excl_rim < 0 || o.gb_radius < 0 ||
      o.max_points < 100)
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_INPUT,
                                         "options -grid_spacing, -fit_exclude_*_mm and "
                                         "-gauss_bonnet_radius_mm must be >= 0, -window_mm > 0, "
                                         "-fit_max_points >= 100"));
  dm_grid g = {0}, raw = {0};
  char kind[128] = "";
  if ((st = load_grid(pos[0], 1e3 * o.spacing, &g, kind, sizeof kind))) return dm_cli_fail(cmd, st);
  const size_t N = (size_t)g.nx * g.ny;
  if (o.window < 2 * g.h) {
    dm_grid_free(&g);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_INPUT,
                                         "option -window_mm: %g mm is smaller than 2 grid "
                                         "spacings (%g mm)",
                                         o.window, 2 * g.h));
  }
  /* fits on the data as given; maps on the levelled surface */
  double plane[3] = {0, 0, 0};
  raw = g;
  raw.z = malloc(sizeof(double) * N);
  double *buf = malloc(sizeof(double) * N * 7);
  if (!raw.z || !buf) {
    free(raw.z), free(buf), dm_grid_free(&g);
    return dm_cli_fail(cmd, dm_error_set(DM_ERR_SYSTEM, "out of memory"));
  }
  memcpy(raw.z, g.z, sizeof(double) * N);
  int code = 0;
  dm_conefit cf = {0};
  dm_spherefit sf = {0};
  double pc[3] = {0, 0, 0}, prms = 0;
  double *K = buf, *H = buf + N, *zx = buf + 2 * N, *zy = buf + 3 * N, *k1 = buf + 4 * N,
         *k2 = buf + 5 * N, *res = buf + 6 * N;
  dm_curvature_out co = {zx, zy, K, H, k1, k2};
  if (!strcmp(o.level, "rim")) st = dm_grid_level_rim(&g, plane);
  if (!st) st = dm_curvature(&g, o.window, &co);
  if (!st) st = dm_fit_cone_surface(&raw, o.excl_apex, o.excl_rim, (size_t)o.max_points, &cf);
  /* the sphere is a comparison only: its failure is reported, not fatal */
  char sphere_note[256] = "converged";
  if (!st && dm_fit_sphere_surface(&raw, (size_t)o.max_points, &sf)) {
    snprintf(sphere_note, sizeof sphere_note, "%s", dm_error_message());
    sf.radius = sf.rms = sf.centre[0] = sf.centre[1] = sf.centre[2] = NAN;
  }
  if (!st) st = dm_fit_plane_surface(&raw, pc, &prms);
  if (st) code = dm_cli_fail(cmd, st);
  double gb = NAN, gbx = NAN, frac = 0, rad = o.gb_radius;
  if (!code) {
    /* Gauss-Bonnet disk: inside the nodes that have a curvature */
    double dmin = INFINITY;
    for (size_t k = 0; k < N; k++)
      if (isnan(K[k]))
        dmin = fmin(dmin, hypot(g.x0 + (double)(k % g.nx) * g.h - cf.apex[0],
                                g.y0 + (double)(k / g.nx) * g.h - cf.apex[1]));
    dmin = fmin(dmin, fmin(fmin(cf.apex[0] - g.x0, g.x0 + (g.nx - 1) * g.h - cf.apex[0]),
                           fmin(cf.apex[1] - g.y0, g.y0 + (g.ny - 1) * g.h - cf.apex[1])));
    if (!(rad > 0)) rad = fmin(3 * o.window, dmin - g.h);
    gbx = 2 * M_PI * (1 - sin(cf.half_angle));
    if (rad > 0) gb = dm_gauss_bonnet(&g, zx, zy, cf.apex[0], cf.apex[1], rad, &frac);
    for (size_t k = 0; k < N; k++)
      res[k] = isnan(raw.z[k]) ? NAN
                               : dm_cone_distance(&cf, raw.x0 + (double)(k % g.nx) * g.h,
                                                  raw.y0 + (double)(k / g.nx) * g.h, raw.z[k]);
  }
  if (!code && !dm_cli_rank()) {
    dm_outfile f;
    if ((st = dm_output_mkdir(out.output_dir)) ||
        (st = dm_outfile_open(&f, out.output_dir, "curvature.csv", 1))) {
      code = dm_cli_fail(cmd, st);
    } else {
      fprintf(f.f, "x_mm,y_mm,z_mm,K_per_mm2,H_per_mm,k1_per_mm,k2_per_mm\n");
      for (size_t k = 0; k < N; k++) {
        if (isnan(g.z[k])) continue;
        fprintf(f.f, "%.6f,%.6f,%.8g,%.6g,%.6g,%.6g,%.6g\n", g.x0 + (double)(k % g.nx) * g.h,
                g.y0 + (double)(k / g.nx) * g.h, g.z[k], K[k], H[k], k1[k], k2[k]);
      }
      if ((st = dm_outfile_commit(&f))) code = dm_cli_fail(cmd, st);
    }
    if (!code && !(st = dm_outfile_open(&f, out.output_dir, "fit.txt", 1))) {
      const double deg = 180 / M_PI;
      fprintf(f.f, "input: %s\ninput_kind: %s\ngrid_nx: %d\ngrid_ny: %d\ngrid_spacing_mm: %.6g\n",
              pos[0], kind, g.nx, g.ny, g.h);
      fprintf(f.f,
              "window_mm: %g\nlevel: %s\nlevel_plane_z0_mm: %.6g\nlevel_plane_slope_x: %.6g\n"
              "level_plane_slope_y: %.6g\n",
              o.window, o.level, plane[0], plane[1], plane[2]);
      fprintf(f.f,
              "cone_half_angle_deg: %.6f\ncone_apex_x_mm: %.6f\ncone_apex_y_mm: %.6f\n"
              "cone_apex_z_mm: %.6f\ncone_axis_tilt_deg: %.6f\ncone_axis_x: %.6f\n"
              "cone_axis_y: %.6f\ncone_axis_z: %.6f\ncone_rms_mm: %.6g\ncone_points: %d\n",
              cf.half_angle * deg, cf.apex[0], cf.apex[1], cf.apex[2], cf.tilt * deg, cf.axis[0],
              cf.axis[1], cf.axis[2], cf.rms, cf.npts);
      fprintf(f.f,
              "sphere_radius_mm: %.6g\nsphere_centre_x_mm: %.6g\nsphere_centre_y_mm: %.6g\n"
              "sphere_centre_z_mm: %.6g\nsphere_rms_mm: %.6g\nplane_rms_mm: %.6g\n",
              sf.radius, sf.centre[0], sf.centre[1], sf.centre[2], sf.rms, prms);
      fprintf(f.f,
              "gauss_bonnet_radius_mm: %.6g\ngauss_bonnet_coverage: %.4f\n"
              "gauss_bonnet_integral: %.6f\ngauss_bonnet_expected: %.6f\n",
              rad, frac, gb, gbx);
      if ((st = dm_outfile_commit(&f))) code = dm_cli_fail(cmd, st);
    } else if (!code)
      code = dm_cli_fail(cmd, st);
    if (!code && out.plots) {
      /* K colour range: symmetric, the 2nd..98th percentile of |K| */
      double *s = malloc(sizeof(double) * N);
      size_t ns = 0;
      for (size_t k = 0; s && k < N; k++)
        if (!isnan(K[k])) s[ns++] = fabs(K[k]);
      double kr = 1e-6;
      if (s && ns) {
        qsort(s, ns, sizeof(double), cmp_d);
        kr = fmax(s[(size_t)(0.98 * (ns - 1))], 1e-9);
      }
      free(s);
      const dm_mapopts hz = {NAN, NAN, 1, 1}, kz = {-kr, kr, 0, 1}, rz = {NAN, NAN, 0, 1};
      if ((st = map_png(out.output_dir, "height.png", "Height (levelled) with contours", "z (mm)",
                        &g, g.z, &hz)) ||
          (st = map_png(out.output_dir, "gaussian_curvature.png", "Gaussian curvature", "K (1/mm2)",
                        &g, K, &kz)) ||
          (st = map_png(out.output_dir, "cone_residual.png", "Distance from the fitted cone",
                        "residual (mm)", &raw, res, &rz)))
        code = dm_cli_fail(cmd, st);
    }
    if (!code) {
      printf("%s (%s): %d x %d grid, spacing %.4g mm, window %g mm\n", pos[0], kind, g.nx, g.ny,
             g.h, o.window);
      printf("cone: half-angle %.4f deg, apex (%.4f, %.4f, %.4f) mm, axis tilt %.4f deg, RMS %.4g "
             "mm\n",
             cf.half_angle * 180 / M_PI, cf.apex[0], cf.apex[1], cf.apex[2], cf.tilt * 180 / M_PI,
             cf.rms);
      printf("sphere: radius %.5g mm, RMS %.4g mm; plane: RMS %.4g mm\n", sf.radius, sf.rms, prms);
      printf("Gauss-Bonnet over r < %.3g mm: %.5f (cone: 2 pi (1 - sin alpha) = %.5f)\n", rad, gb,
             gbx);
      printf("results in %s/ (curvature.csv, fit.txt%s)\n", out.output_dir,
             out.plots ? ", height.png, gaussian_curvature.png, cone_residual.png" : "");
    }
  }
  free(buf), free(raw.z);
  dm_grid_free(&g);
  return code;
}

const dm_command dm_cmd_curvature = {
    "curvature", "curvature maps, cone/sphere/plane fits and Gauss-Bonnet of a height map",
    "FILE.csv ", cv_groups, run_curvature};
