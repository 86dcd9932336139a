/* Meshes of the actuator cross-section (axisymmetric, DMPlex quads),
 * conforming to every layer interface, electrode edge and ring edge. */
#ifndef DEMORPH_MESH_H
#define DEMORPH_MESH_H

#include "demorph/actuator.h"
#include "demorph/options.h"

#include <petscdm.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int layer_elements; /* elements through each layer */
  int ring_elements;  /* elements across a ring (>= 4) */
  int ring_height_elements;
  double radial_size;       /* largest radial element, m */
  double grading;           /* largest size ratio of neighbouring elements */
  double imperfection;      /* stress-free initial bump of the centre, m */
  char support[DM_STR_MAX]; /* rim_z (bottom of the outer edge fixed in z) | clamped */
} dm_meshopts;

/* Largest mesh built: past these the options are refused (an input error
 * naming them), never silently coarsened. */
#define DM_MESH_MAX_RADIAL 20000
#define DM_MESH_MAX_CELLS 500000

extern const dm_optgroup dm_mesh_options;
dm_status dm_meshopts_check(const dm_meshopts *o);

/* Labels on the DM:
 *   "material" (cells): 0 elastomer, 1 ring
 *   "bc" (edges, vertices): 1 axis R = 0, 2 bottom face, 3 outer bottom corner,
 *        4 outer edge R = radius,
 *        100 + k: electrode k of a->electrodes (its interface, r <= r_outer)
 *   "top" (vertices): 1 on the sheet's top face (the profile)
 * Coordinates are divided by length (nondimensional). *nr_out: radial
 * cells; the sheet top vertices are found by the "top" label. */
PetscErrorCode DemorphMeshCreateAxisym(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *o,
                                       double length, DM *dm, PetscInt *ncells);

#ifdef __cplusplus
}
#endif
#endif
