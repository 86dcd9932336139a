/* The sheet's stack and the gaps between radial breakpoints, shared by the
 * axisymmetric and the 3D mesh: the node levels through the thickness and
 * graded cell sizes (stack.h). */
#include "stack.h"

#include <math.h>
#include <petscsys.h>
#include <stdlib.h>
#include <string.h>

int dm_mesh_gap_cells(double a, double b, double ha, double hb, double hmax, double g, int limit,
                      double **out)
{
  const double L = b - a;
  double *left = NULL, *right = NULL;
  int nl = 0, nr = 0, cap = 0;
  double used = 0, sl = ha, sr = hb;
  *out = NULL;
  while (used < L) {
    const int side_left = sl <= sr;
    const double s = side_left ? sl : sr;
    if (s >= hmax || used + s > L) break;
    if (nl + nr >= limit) {
      free(left), free(right);
      return -2;
    }
    if (nl >= cap || nr >= cap) {
      cap = cap ? 2 * cap : 64;
      double *nlp = realloc(left, sizeof(double) * (size_t)cap);
      if (nlp) left = nlp;
      double *nrp = nlp ? realloc(right, sizeof(double) * (size_t)cap) : NULL;
      if (nrp) right = nrp;
      if (!nlp || !nrp) {
        free(left), free(right);
        return -1;
      }
    }
    if (side_left)
      left[nl++] = s, sl *= g;
    else
      right[nr++] = s, sr *= g;
    used += s;
  }
  const double rest = L - used;
  const double nmd = rest > 1e-12 * L ? ceil(rest / hmax - 1e-9) : 0;
  if (nmd + nl + nr > limit) {
    free(left), free(right);
    return -2;
  }
  const int nm = (int)nmd;
  double *o = malloc(sizeof(double) * (size_t)(nl + nm + nr + 1));
  if (!o) {
    free(left), free(right);
    return -1;
  }
  int n = 0;
  for (int i = 0; i < nl; i++) o[n++] = left[i];
  for (int i = 0; i < nm; i++) o[n++] = rest / nm;
  for (int i = nr - 1; i >= 0; i--) o[n++] = right[i];
  if (n == 0) o[n++] = L;
  double sum = 0;
  for (int i = 0; i < n; i++) sum += o[i];
  for (int i = 0; i < n; i++) o[i] *= L / sum;
  free(left), free(right);
  *out = o;
  return n;
}

int dm_mesh_stack_levels(const dm_actuator *a, const dm_meshopts *o, int per_layer, double *zl)
{
  int nz = 0;
  const double t = a->layer_thickness;
  zl[nz++] = 0;
  if (per_layer > 0) {
    for (int l = 0; l < a->layers; l++)
      for (int e = 1; e <= per_layer; e++) zl[nz++] = (l + (double)e / per_layer) * t;
  } else if (!strcmp(o->stack_layout, "layered")) {
    /* the top passive zone keeps its own element: the embedded stiffeners
     * take F from the top cell's polynomial continued above the face, which
     * must not straddle the field's jump (the strain has a kink there) */
    int hi = 0;
    for (int k = 0; k < a->n_electrodes; k++) hi = PetscMax(hi, a->electrodes[k].interface);
    if (hi <= 0 || hi > a->layers) hi = a->layers;
    for (int e = 1; e <= o->stack_elements; e++) zl[nz++] = (double)hi * e / o->stack_elements * t;
    if (hi < a->layers) zl[nz++] = a->layers * t;
  } else {
    /* the active block between the first and last electrode, passive zones
     * one element each */
    int lo = a->layers, hi = 0;
    for (int k = 0; k < a->n_electrodes; k++)
      lo = PetscMin(lo, a->electrodes[k].interface), hi = PetscMax(hi, a->electrodes[k].interface);
    if (hi <= lo) lo = 0, hi = a->layers;
    if (lo > 0) zl[nz++] = lo * t;
    for (int e = 1; e <= o->stack_elements; e++)
      zl[nz++] = (lo + (double)(hi - lo) * e / o->stack_elements) * t;
    /* the top passive zone carries the 2D rings, whose stiff corners make
     * the strain singular at the top face: np elements, each half as thick
     * as the one below (geometric grading into the corner; docs/fe_model.md) */
    const int np = o->passive_elements > 1 ? o->passive_elements : 1;
    const double g = 2.0;
    if (hi < a->layers) {
      double tot = 0, acc = 0;
      for (int e = 0; e < np; e++) tot += pow(g, np - 1 - e);
      for (int e = 0; e < np; e++) {
        acc += pow(g, np - 1 - e);
        zl[nz++] = e + 1 == np ? a->layers * t : (hi + (a->layers - hi) * acc / tot) * t;
      }
    }
  }
  return nz;
}
