/* Height maps: resampling of scanner point clouds, levelling, curvature by
 * local quadric least squares (2D Savitzky-Golay), and cone / sphere / plane
 * fits. Lengths in mm throughout (the unit of scanner files). */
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

dm_status dm_grid_alloc(dm_grid *g, int nx, int ny, double x0, double y0, double h);
void dm_grid_free(dm_grid *g);

/* Scattered points (NaN z ignored) onto a grid of spacing h (h <= 0: from
 * the point density) covering their bounding box. Each node takes a local
 * quadric (>= 10 points) or plane (>= 3) fit of the points within 2 h, so
 * missing scanner points are bridged and curvature is not biased the way
 * inverse-distance weighting would bias it; farther nodes stay NaN. */
dm_status dm_grid_from_points(size_t n, const double *x, const double *y, const double *z, double h,
                              dm_grid *g);
/* Fill isolated NaN nodes from valid nodes within 2 h (same local fit). */
dm_status dm_grid_fill_holes(dm_grid *g);
/* Subtract the plane of the rim (valid nodes beyond 90 % of the largest
 * distance from the centroid of the valid nodes); returns the plane
 * z = c[0] + c[1] x + c[2] y in c (may be NULL). */
dm_status dm_grid_level_rim(dm_grid *g, double c[3]);

/* Curvature from a quadric z = a + b x + c y + d x^2 + e x y + f y^2 fitted
 * over a square window of side `window` (mm) around each node. Nodes whose
 * window leaves the data are NaN. Any output may be NULL. */
typedef struct {
  double *zx, *zy; /* slopes */
  double *K;       /* Gaussian curvature, 1/mm^2 */
  double *H;       /* mean curvature, 1/mm */
  double *k1, *k2; /* principal curvatures, k1 >= k2, 1/mm */
} dm_curvature_out;
dm_status dm_curvature(const dm_grid *g, double window, dm_curvature_out *out);

/* Integral of K dA over the disk of radius rad (mm) around (cx, cy) in the
 * xy plane, as the area of the Gauss image: det d(zx,zy)/d(x,y) /
 * (1 + zx^2 + zy^2)^(3/2) dx dy from the window's slopes (see curvature.c).
 * *frac = fraction of the disk's nodes that had a value. */
double dm_gauss_bonnet(const dm_grid *g, const double *zx, const double *zy, double cx, double cy,
                       double rad, double *frac);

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
 * used (evenly thinned). */
dm_status dm_fit_cone_surface(const dm_grid *g, double excl_apex, double excl_rim, size_t max_pts,
                              dm_conefit *out);

/* Signed orthogonal distance of a point from the fitted cone, mm. */
double dm_cone_distance(const dm_conefit *c, double x, double y, double z);

typedef struct {
  double centre[3], radius, rms;
  int iterations;
} dm_spherefit;
dm_status dm_fit_sphere_surface(const dm_grid *g, size_t max_pts, dm_spherefit *out);
/* Plane z = c0 + c1 x + c2 y; rms of orthogonal distances. */
dm_status dm_fit_plane_surface(const dm_grid *g, double c[3], double *rms);

#ifdef __cplusplus
}
#endif
#endif
