/* Height maps: resampling of scanner point clouds, levelling, curvature by
 * local quadric least squares (2D Savitzky-Golay), Gauss-Bonnet with its
 * boundary term, height extrema, and cone / sphere / plane fits. Lengths in
 * mm throughout: `demorph curvature` converts its SI options and the units
 * the file's columns name. */
#ifndef DEMORPH_SCAN_H
#define DEMORPH_SCAN_H

#include "demorph/error.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Regular grid: node (i, j) at x = x0 + i h, y = y0 + j h, z[j nx + i]
 * (NaN where there is no surface). */
typedef struct {
  int nx, ny;
  double x0, y0, h;
  double *z;
} dm_grid;

/* Memory the whole analysis (grid, maps, fits, figures) takes per node: the
 * size check below refuses a grid before anything large is allocated. */
#define DM_GRID_BYTES_PER_NODE 256.0
/* DM_ERR_INPUT unless an nx x ny grid (given as doubles, so that overflowing
 * sizes are caught) has at least 3 nodes each way, fits an int and needs
 * at most half of the machine's physical memory. h (mm) is for the message. */
dm_status dm_grid_check_size(double nx, double ny, double h);
dm_status dm_grid_alloc(dm_grid *g, int nx, int ny, double x0, double y0, double h);
void dm_grid_free(dm_grid *g);

/* Scattered points (NaN z ignored) onto a grid of spacing h (h <= 0: from
 * the point density) covering their bounding box. Points that lie on a
 * square lattice (a gridded x,y,z file, 1e-3 of a spacing tolerance, each
 * node once) whose spacing is h or h <= 0 are taken as they are
 * (*resampled = 0; may be NULL). Otherwise each node takes a local quadric
 * (>= 10 points) or plane (>= 3) fit of the points within 2 h, so missing
 * scanner points are bridged and curvature is not biased the way
 * inverse-distance weighting would bias it; farther nodes stay NaN. */
dm_status dm_grid_from_points(size_t n, const double *x, const double *y, const double *z, double h,
                              dm_grid *g, int *resampled);
/* Bilinear interpolation of a node field f of g at (x, y) mm; NaN outside
 * the grid or next to a node without a value. */
double dm_grid_interp(const dm_grid *g, const double *f, double x, double y);
/* Fill isolated NaN nodes from valid nodes within 2 h (same local fit). */
dm_status dm_grid_fill_holes(dm_grid *g);
/* Subtract the plane of the rim: over the rim band (valid nodes beyond 90 %
 * of the largest distance rho_max from the centroid of the valid nodes) fit
 * z = plane(x, y) + s (rho - rho_max). The radial term takes the slope of
 * the surface across the band, so a cone's (or dome's) fall towards the
 * edge does not bias the plane: the edge itself ends at z = 0. Returns the
 * plane z = c[0] + c[1] x + c[2] y in c (may be NULL). */
dm_status dm_grid_level_rim(dm_grid *g, double c[3]);

/* Curvature from a quadric z = a + b x + c y + d x^2 + e x y + f y^2 fitted
 * over a square window of side `window` (mm) around each node. Nodes whose
 * window leaves the data are NaN. Any output may be NULL. */
typedef struct {
  double *zx, *zy; /* slopes */
  double *K;       /* Gaussian curvature, 1/mm^2 */
  double *H;       /* mean curvature, 1/mm */
  double *k1, *k2; /* principal curvatures, k1 >= k2, 1/mm */
  double *zs;      /* the quadric's height at the node (smoothed z), mm */
} dm_curvature_out;
dm_status dm_curvature(const dm_grid *g, double window, dm_curvature_out *out);

/* Integral of K dA over the disk of radius rad (mm) around (cx, cy) in the
 * xy plane, as the area of the Gauss image: det d(zx,zy)/d(x,y) /
 * (1 + zx^2 + zy^2)^(3/2) dx dy from the window's slopes (see curvature.c).
 * *frac = fraction of the disk's nodes that had a value. */
double dm_gauss_bonnet(const dm_grid *g, const double *zx, const double *zy, double cx, double cy,
                       double rad, double *frac);

/* Gauss-Bonnet on the surface over a disk: int K dA + int k_g ds = 2 pi for
 * any (smooth, disk-like) surface, the second term the geodesic curvature
 * of the disk's edge. The boundary term needs the slopes on the edge only,
 * so the total curvature 2 pi - int k_g ds holds whatever happens inside
 * (a cone's apex, a hole in the scan); the area term (dm_gauss_bonnet)
 * computed independently checks it. */
typedef struct {
  double cx, cy, radius; /* the disk, mm */
  double area_term;      /* int K dA, Gauss-image area over the disk's nodes */
  double coverage;       /* fraction of the disk's nodes with slopes */
  double boundary_term;  /* int k_g ds along the edge (NaN if the edge leaves the slopes) */
  double total;          /* 2 pi - boundary_term: the total curvature of the disk */
  double check;          /* area_term + boundary_term - 2 pi (0 up to discretisation) */
} dm_gauss_bonnet_out;
dm_status dm_gauss_bonnet_disk(const dm_grid *g, const double *zx, const double *zy, double cx,
                               double cy, double rad, dm_gauss_bonnet_out *out);

/* Local extrema of a (smoothed) height map: a node whose value is above
 * (max) or below (min) every other node within `radius` (mm), all of them
 * valid, and by more than `prominence` (mm) against the mean of that disk's
 * edge. Positions refined to a fraction of a spacing by parabolas through
 * the neighbours. Up to cap are stored in out (sorted by x, then y); the
 * counts are the totals. */
typedef struct {
  double x, y, z;
  int kind; /* +1 maximum, -1 minimum */
} dm_extremum;
dm_status dm_height_extrema(const dm_grid *g, const double *zs, double radius, double prominence,
                            int cap, dm_extremum *out, int *nmax, int *nmin);
/* The same along the circle of radius rad around (cx, cy): extrema of the
 * height f as a function of the angle, each the highest (lowest) within
 * +-arc mm along the circle and standing out from the two ends of that arc
 * by more than prominence: the lobes of a wavy rim. Stored in order of
 * angle from +x; DM_OK with no extrema if the circle leaves the data. */
dm_status dm_circle_extrema(const dm_grid *g, const double *f, double cx, double cy, double rad,
                            double arc, double prominence, int cap, dm_extremum *out, int *nmax,
                            int *nmin);

typedef struct {
  double apex[3];    /* mm */
  double axis[3];    /* unit, from the apex into the cone's opening */
  double half_angle; /* rad, between axis and generators */
  double tilt;       /* rad, axis from the z axis (up or down) */
  double rms;        /* orthogonal distance RMS, mm */
  int npts, iterations;
} dm_conefit;

/* Cone fit (nonlinear least squares, orthogonal distances) to the valid
 * nodes, leaving out those within excl_apex (mm, horizontal) of the apex
 * guess and beyond the data radius minus excl_rim. At most max_pts nodes are
 * used (evenly thinned). DM_ERR_SOLVE if it does not converge: out then
 * holds the best parameters met and their rms (npts > 0), so the failure
 * can be reported with its residual. */
dm_status dm_fit_cone_surface(const dm_grid *g, double excl_apex, double excl_rim, size_t max_pts,
                              dm_conefit *out);

/* Signed orthogonal distance of a point from the fitted cone, mm. */
double dm_cone_distance(const dm_conefit *c, double x, double y, double z);

typedef struct {
  double centre[3], radius, rms;
  int iterations;
} dm_spherefit;
/* Sphere fit; like the cone fit, out holds the best point met on DM_ERR_SOLVE. */
dm_status dm_fit_sphere_surface(const dm_grid *g, size_t max_pts, dm_spherefit *out);
/* Plane z = c0 + c1 x + c2 y; rms of orthogonal distances. */
dm_status dm_fit_plane_surface(const dm_grid *g, double c[3], double *rms);

/* Waves of a height map on a circle: z(theta) on the circle of radius rad
 * (mm) around (cx, cy), sampled at half a spacing (bilinear), as
 * mean + sum_m c_m cos(m theta) + s_m sin(m theta), theta from +x. The
 * buckled states of a disk are told apart by these (a two-fold saddle has
 * m = 2, the waves of a held rim m = 4); m = 1 of a sheet held at its
 * centre is a tilt (a rigid rotation where nothing else holds it), so the
 * dominant wave is the largest m >= 2. valid = 0 when the circle leaves
 * the map (then nothing else is set). */
#define DM_WAVES_MMAX 16
typedef struct {
  int valid;
  double cx, cy, radius; /* mm */
  int mmax;
  double mean;                     /* mm */
  double c[DM_WAVES_MMAX + 1];     /* cos(m theta) coefficients, mm (c[0] unused) */
  double s[DM_WAVES_MMAX + 1];     /* sin(m theta) */
  double amp[DM_WAVES_MMAX + 1];   /* sqrt(c^2 + s^2), mm */
  double phase[DM_WAVES_MMAX + 1]; /* crest of wave m nearest +x, degrees in [0, 360/m) */
  int m_dominant;                  /* m >= 2 of the largest amplitude (0: all below 1 um) */
  double half_range;               /* half of max - min on the circle, mm */
  double hoop_excess;              /* length of the height curve / (2 pi rad) - 1 */
} dm_circle_waves;
dm_status dm_circle_waves_compute(const dm_grid *g, const double *f, double cx, double cy,
                                  double rad, int mmax, dm_circle_waves *w);

/* The shape of a buckled sheet from points of its top face (mm; z positive
 * where the sheet bends): the points on a grid of spacing h, its
 * footprint's centre (the mean of the valid nodes), the waves on each of
 * the nr circles radii[] about it (mmax <= DM_WAVES_MMAX), and the total
 * curvature (Gauss-Bonnet, 2 pi - int k_g ds, slopes from a quadric over a
 * `window` mm square) of the disk r < total_radius. g (may be NULL) gets
 * the grid (free with dm_grid_free). */
typedef struct {
  double cx, cy;       /* footprint centre, mm */
  double range;        /* height range, mm */
  double total_radius; /* mm */
  double total;        /* total curvature of that disk (NaN if its edge leaves the map) */
} dm_sheet_shape;
dm_status dm_sheet_waves(size_t n, const double *x, const double *y, const double *z, double h,
                         double window, int nr, const double *radii, int mmax,
                         dm_circle_waves *waves, double total_radius, dm_sheet_shape *shape,
                         dm_grid *g);

#ifdef __cplusplus
}
#endif
#endif
