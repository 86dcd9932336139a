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
  /* radial cell size on both sides of a ring edge, m (0: the ring's own
   * cell size width / ring_elements); the ring's cells grow from it
   * towards the ring's centre, the gap's towards radial_size */
  double ring_edge_size;
  int passive_elements;     /* conforming stack: elements through each passive layer */
  double radial_size;       /* largest radial element, m */
  double grading;           /* largest size ratio of neighbouring elements */
  double imperfection;      /* stress-free initial bump of the centre, m */
  char support[DM_STR_MAX]; /* rim_z (bottom of the outer edge fixed in z) | clamped */
  /* 3D model (dm_model3d_options; a zeroed struct is the 2D coupled model) */
  int dimension;                   /* 2 (axisymmetric) or 3 */
  char electrostatics[DM_STR_MAX]; /* auto | coupled | prescribed */
  char symmetry[DM_STR_MAX];       /* none | half | quarter (3D) */
  double inplane_size, edge_size;  /* 3D in-plane element sizes, m */
  int stack_elements;              /* 3D prescribed: elements through the active layers */
  /* 3D prescribed: layered (default: stack_elements through the bottom
   * passive layer and the active block, cells the field jumps cross
   * integrated layer by layer, the top passive layer its own element) |
   * conforming (element faces on the passive/active interfaces) */
  char stack_layout[DM_STR_MAX];
  /* linear solver of each Newton step: direct (MUMPS) | iterative (GMRES
   * with GAMG on the displacement's rigid-body modes) */
  char solver[DM_STR_MAX];
  /* 3D geometric imperfection: the reference sheet lifted by
   * dm_meshopts_lift (stress-free), amplitude m and angular mode */
  double imperfection_amplitude;
  int imperfection_mode;
  /* set by dm_meshopts_choose_model: the 2D stack chosen by the rule (not
   * given), and the rule's reason for the model (summary.txt) */
  int stack_auto;
  char model_reason[DM_STR_MAX];
  double solver_memory;           /* bytes the solver may use (0: physical memory) */
  char solver_reason[DM_STR_MAX]; /* set by dm_meshopts_choose_solver */
} dm_meshopts;

/* Largest mesh built: past these the options are refused (an input error
 * naming them), never silently coarsened. */
#define DM_MESH_MAX_RADIAL 20000
#define DM_MESH_MAX_CELLS 500000

extern const dm_optgroup dm_mesh_options;
dm_status dm_meshopts_check(const dm_meshopts *o);
extern const dm_optgroup dm_model3d_options;
dm_status dm_meshopts_check3d(const dm_meshopts *o);
/* With -dimension 3: DM_ERR_INPUT naming the first option of the
 * axisymmetric mesh (dm_mesh_options but -support) the user gave. */
dm_status dm_meshopts_check_dimension(const dm_meshopts *o);
/* 1 quarter, 2 half, 4 whole disk */
int dm_meshopts_quadrants(const dm_meshopts *o);
/* The 3D imperfection's lift of the reference sheet at (x, y) (m, any
 * consistent unit with R the disk radius): A 4 rho^2 (1 - rho^2) cos(m theta),
 * rho = r / R; zero at the centre and on the rim (which the support holds
 * at its height), largest (A) at rho = 1 / sqrt 2. */
double dm_meshopts_lift(const dm_meshopts *o, double R, double x, double y);
/* Resolve -electrostatics auto for actuator a (a given model is kept): the
 * prescribed ideal-electrode field on the stack (2D: the conforming stack
 * with -mesh_stack_elements through the active block) when, at every
 * radius, every active layer of the block carries the same field (all
 * layers' electrodes end at the same radii: the field is dV / t in each
 * layer up to the block's edges, and the stack resolves it); else the
 * coupled potential (layers with electrodes ending at different radii:
 * the strain jumps between layers inside the stack's elements, and the
 * fringing at each staggered electrode end is part of the load). Given
 * stack options imply the prescribed field; -mesh_layer_elements keeps one
 * row per layer (2D). Sets o->electrostatics, o->stack_auto (2D),
 * o->stack_layout (2D: conforming) and o->model_reason. */
dm_status dm_meshopts_choose_model(const dm_actuator *a, dm_meshopts *o);
/* 1 when every active layer carries the same ideal field at every radius */
int dm_actuator_field_uniform(const dm_actuator *a);
/* One line naming the model of o (after dm_meshopts_choose_model). */
void dm_meshopts_print_model(FILE *f, const dm_meshopts *o);
/* Resolve -solver auto (3D): direct (MUMPS) when its memory estimate (18 kB
 * per unknown, measured) fits in dm_meshopts_memory, else iterative; a given
 * solver is kept. Sets o->solver and o->solver_reason. */
void dm_meshopts_choose_solver(const dm_actuator *a, dm_meshopts *o);
/* -solver_memory, or the machine's physical memory (bytes) */
double dm_meshopts_memory(const dm_meshopts *o);
/* 1 when the electric field is prescribed (ideal electrodes, no potential) */
int dm_meshopts_prescribed(const dm_meshopts *o);
/* 1 when the node levels through the sheet are the prescribed field's stack
 * (-mesh_stack_layout, -mesh_stack_elements): in 3D whenever the field is
 * prescribed, in 2D only when -mesh_stack_layout is given (otherwise one
 * row per layer, as for the coupled potential) */
int dm_meshopts_stacked(const dm_meshopts *o);

/* Labels on the DM:
 *   "material" (cells): 0 elastomer, 1 ring
 *   "bc" (edges, vertices): 1 axis R = 0, 2 bottom face, 3 outer bottom corner,
 *        4 outer edge R = radius,
 *        100 + k: electrode k of a->electrodes (its interface, r <= r_outer)
 *   "top" (vertices): 1 on the sheet's top face (the profile)
 *   "bottom" (vertices): 1 on the bottom face (the plate's contact face)
 * Coordinates are divided by length (nondimensional). *nr_out: radial
 * cells; the sheet top vertices are found by the "top" label. */
PetscErrorCode DemorphMeshCreateAxisym(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *o,
                                       double length, DM *dm, PetscInt *ncells);

/* 3D hexahedral mesh of the disk (x, y in plane, z through the stack from
 * the bottom face), a quarter / half / whole by o->symmetry. Labels:
 *   "bc": 1 plane x = 0 (quarter), 2 plane y = 0 (half, quarter),
 *         3 bottom rim edge, 4 outer edge, 5 bottom centre vertex,
 *         6 bottom rim vertex on +x, 100 + k electrode k (coupled meshes)
 *   "top" (vertices): 1 on the top face;  "bottom" (vertices): 1 on the
 *   bottom face;  "material" (cells): 0
 * Coordinates are divided by length. *ncells: hexahedra. */
PetscErrorCode DemorphMeshCreateDisk3D(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *o,
                                       double length, DM *dm, PetscInt *ncells);

#ifdef __cplusplus
}
#endif
#endif
