/* The true electric field of a solved state and the elastomer's breakdown
 * margin.
 *
 * The true (spatial) field E = -grad phi = -F^-T Grad phi is evaluated at
 * the quadrature points of the fused element loop through the model
 * kernels (dm_model_true_field), so it is the field the solved state
 * stores energy in: with the potential as an unknown (coupled) from its
 * gradient, with the prescribed ideal-electrode field from G = V / t_l
 * across an active layer, which makes |E| = V / (t_l lambda_3) exactly,
 * lambda_3 = 1 / |F^-T N| the layer's current thickness per reference
 * thickness.
 *
 * At an electrode's edge inside the sheet (an inner or outer radius of an
 * electrode short of the axis or the rim, the boundary between two zones)
 * the coupled field is singular: its value at the nearest quadrature point
 * grows as the mesh is refined. The reported maximum is therefore the
 * largest |E| at points at least -field_edge_distance from every such edge
 * (a number that converges with the mesh); the raw largest value is
 * reported apart as the edge peak, flagged as mesh-dependent.
 *
 * Breakdown: Eb(lambda_area) = Eb lambda_area^a with lambda_area = J |F^-T N|
 * the current area per reference area of the layer's plane (Nanson); the
 * margin is min over the points of Eb(lambda_area) / |E|. */
#ifndef DEMORPH_FIELD_H
#define DEMORPH_FIELD_H

#include "demorph/actuator.h"
#include "demorph/options.h"
#include "demorph/simulate.h"

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double Eb;            /* breakdown field at lambda_area = 1, V/m (0: none given) */
  double exponent;      /* a of Eb lambda_area^a */
  double edge_distance; /* m; 0: half a layer thickness */
} dm_breakdown_opts;

extern const dm_optgroup dm_breakdown_options;
/* DM_ERR_INPUT naming the option for a negative field, an exponent outside
 * [-2, 4] or a negative distance. */
dm_status dm_breakdown_check(const dm_breakdown_opts *o);
/* Eb lambda_area^a (V/m); 0 when no Eb is given. */
double dm_breakdown_field(const dm_breakdown_opts *o, double area);

/* The field of one state. Positions in m: reference (X; (r, z) in 2D,
 * (x, y, z) in 3D, z from the bottom face of the flat sheet) and current
 * (x). Layers count from the bottom, 0-based. */
typedef struct {
  double volts;
  int dim, coupled;
  double edge_distance; /* m, the exclusion around electrode edges (coupled) */
  /* the largest |E| (V/m) outside the edge zones, its place and state */
  double Emax, X[3], x[3], lambda3, area, nominal; /* nominal: the layer's V / t_l */
  int layer;
  /* the raw largest |E| over every point (mesh-dependent at an edge) */
  double Epeak, Xpeak[3], peak_edge_dist;
  int peak_layer;
  /* coupled: near the electrode edges (within 8 t_l), the largest |E| at
   * least DM_FIELD_EDGE_D[k] from every edge, and its ratio to the local
   * V / (t_l lambda_3) there (the fringing); 0 where no point qualifies */
  double edgeE[4], edgeRatio[4], edgeX[4][3];
  /* breakdown (Eb > 0): smallest Eb(lambda_area) / |E| and where */
  double margin, Xmargin[3];
  int margin_layer;
  /* per layer: the largest |E| outside the edge zones, lambda_3 there and
   * the layer's nominal field V / t_l (0 for a layer without one) */
  int nlayers, loaded_layer;
  double layer_E[DM_MAX_LAYERS], layer_l3[DM_MAX_LAYERS], layer_nominal[DM_MAX_LAYERS];
} dm_field_report;

/* The first voltage where the field exceeds the breakdown field and the
 * smallest margin over the states seen (dm_breakdown_track_add). */
/* the distances (m) of dm_field_report.edgeE */
static const double DM_FIELD_EDGE_D[4] = {7.5e-6, 15e-6, 30e-6, 60e-6};

typedef struct {
  int exceeded, nstates;
  double first_V, first_X[3], first_E;
  int first_layer, dim;
  double min_margin, min_margin_V, Emax, Emax_V;
} dm_breakdown_track;

void dm_breakdown_track_init(dm_breakdown_track *t);
/* Returns 1 when this state is the first to exceed the breakdown field. */
int dm_breakdown_track_add(dm_breakdown_track *t, const dm_field_report *f);
/* summary.txt lines of one state's field (the last reported one, say). */
void dm_field_report_print(FILE *f, const dm_field_report *r, const dm_breakdown_opts *o);
/* summary.txt lines over a run: breakdown_margin_min, and
 * `breakdown: exceeded at V V, where` or `breakdown: not exceeded`
 * (nothing without Eb but the largest field). */
void dm_breakdown_track_print(FILE *f, const dm_breakdown_track *t, const dm_breakdown_opts *o);
/* "r = 7.12 mm, z = 0.41 mm, layer 3" (2D) or "x = .., y = .., z = .." */
void dm_field_where(char *buf, size_t n, int dim, const double X[3], int layer);

/* The field of the state U of s (NULL: s->u) at the voltage set on s
 * (collective; the report on every rank). */
PetscErrorCode DemorphSimField(dm_sim *s, Vec U, const dm_breakdown_opts *o, dm_field_report *r);
/* Columns of a field row: the point of largest |E| of one cell in one layer */
enum {
  DM_FIELD_X = 0,        /* reference position (3, m; z from the flat sheet's bottom face) */
  DM_FIELD_x = 3,        /* current position (3, m) */
  DM_FIELD_LAYER = 6,    /* layer, 0-based */
  DM_FIELD_E = 7,        /* |E|, V/m */
  DM_FIELD_L3 = 8,       /* lambda_3 = 1 / |F^-T N| */
  DM_FIELD_AREA = 9,     /* area stretch J |F^-T N| */
  DM_FIELD_NOMINAL = 10, /* the layer's nominal field V / t_l there, V/m */
  DM_FIELD_EDGE = 11,    /* distance from the nearest electrode edge, m (inf: none) */
  DM_FIELD_MARGIN = 12,  /* Eb(lambda_area) / |E| (inf without Eb) */
  DM_FIELD_MEAN = 13,    /* the cell's mean |E| in the layer (quadrature weights), V/m */
  DM_FIELD_NCOL = 14
};
/* The report (every rank) and the rows of the state (rank 0: *nrows rows of
 * DM_FIELD_NCOL doubles, caller frees *rows with free(); NULL elsewhere).
 * Collective. */
PetscErrorCode DemorphSimFieldRows(dm_sim *s, const dm_breakdown_opts *o, dm_field_report *r,
                                   size_t *nrows, double **rows);
/* Per annular zone i (reference radius in [edge[i], edge[i+1]), m): the
 * largest |E| (V/m) in its electroded layers away from the electrode edges
 * and the area stretch there, for the state U (NULL: s->u). Collective. */
PetscErrorCode DemorphSimFieldZones(dm_sim *s, Vec U, const dm_breakdown_opts *o, int nz,
                                    const double *edge, double *E, double *area);
/* Per local cell of s->dm (height-0 stratum order): the largest true field
 * |E| (V/m) over the cell's elastomer points, lambda_3 there and the
 * smallest breakdown margin (-1 where there is none: no Eb, a ring, no
 * field). o may be NULL (no breakdown field). Collective. */
PetscErrorCode DemorphSimFieldCells(dm_sim *s, const dm_breakdown_opts *o, PetscReal *E,
                                    PetscReal *l3, PetscReal *margin);
/* DemorphSimWriteVTU with the margin of the breakdown field o in the true
 * field's cell arrays (true_field_V_per_m, lambda_3, breakdown_margin). */
PetscErrorCode DemorphSimWriteVTUField(dm_sim *s, const dm_breakdown_opts *o, const char *dir,
                                       const char *name, double volts);
/* The field's outputs at a reported voltage (collective, files on rank 0):
 * field_<V>V.csv (the rows of DemorphSimFieldRows), field_<V>V.vtu (the same
 * rows as a point cloud at their current positions) and, with plots,
 * field_<V>V.png (2D: the map of |E| over the cross-section and of |E| over
 * the nominal V / t_l; 3D: |E| over the most loaded layer). The file names
 * go to names[*nnames..] (up to 3, 128 characters each). */
PetscErrorCode DemorphSimFieldWrite(dm_sim *s, const dm_breakdown_opts *o, const char *dir,
                                    int plots, char names[][128], int *nnames);
#ifdef __cplusplus
}
#endif
#endif
