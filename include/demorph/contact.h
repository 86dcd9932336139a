/* Frictionless contact of the sheet with a rigid flat plate parallel to the
 * base (the force measurement of the paper's Fig. 5), on the simulation's DM
 * whatever its dimension.
 *
 * The plate sits at height h above the contact face's reference level at the
 * rim, on the side the sheet bends to (sign = +1: towards +z, the top face
 * touches; -1: towards -z, the bottom face). Every node of that face keeps
 *     sign (Z + u_z - z_rim) <= h,
 * exact at the vertices, at the Q2 mid-side nodes a discrete approximation
 * that converges with the mesh. The bounds act on the nodal z displacement
 * through PETSc's semismooth Newton (SNESVINEWTONSSLS; -contact_snes_type
 * vinewtonrsls: the reduced-space active-set one); every
 * other unknown is unbounded. The force on the plate is the sum of the
 * constraint reactions (the residual at the active nodes), the contact
 * radius the largest distance of an active node (deformed) from the centre
 * of pressure: the outermost active radius when the contact is centred on
 * the axis (always in 2D and with -symmetry quarter), the reach of the patch
 * around its centre when a pattern moves it off the axis. h = 0 presses the
 * sheet flat.
 *
 * Faces come from the mesh labels: "top" = 1 and "bottom" = 1 (the vertices
 * of the two faces); a mid-side node belongs to the face when all the
 * vertices of its edge (face) do. The 2D (r, z) mesh is axisymmetric:
 * forces and energies carry its 2 pi. A 3D half or quarter model carries
 * the factor 2 or 4 of its mirror images. */
#ifndef DEMORPH_CONTACT_H
#define DEMORPH_CONTACT_H

#include "demorph/simulate.h"

#ifdef __cplusplus
extern "C" {
#endif

/* predictor of a plate sub-step (-contact_predictor) */
typedef enum {
  DM_PLATE_PREDICT_SECANT,
  DM_PLATE_PREDICT_TANGENT,
  DM_PLATE_PREDICT_NONE
} dm_plate_predictor;

typedef struct {
  SNES snes;       /* SNESVI (semismooth) on the simulation's DM, prefix contact_ */
  Vec lo, hi;      /* variable bounds */
  Vec uprev, ubak; /* previous converged plate state (secant predictor), backup */
  Vec ubak2;       /* state before a predictor that may be rejected */
  Vec w, fw;       /* trial state and its residual (domain-safe steps) */
  Mat J;           /* tangent predictor: Jacobian and its LU */
  KSP ksp;
  PetscInt sign;      /* side the sheet bends to */
  PetscInt dim;       /* coordinate dimension; z is component dim - 1 */
  PetscInt quadrants; /* 3D: quarters of the disk meshed (1, 2, 4); 0 in 2D */
  PetscInt n;         /* contact nodes with an owned, unconstrained z dof */
  PetscInt *gz;       /* their z dofs (index into the owned part of a global vector) */
  PetscInt *loff;     /* field-0 offset of the node in the local vector */
  PetscReal *Z;       /* reference z of the node (nondimensional) */
  PetscReal *Xp;      /* reference in-plane coordinates (dim - 1 per node, stride 2) */
  PetscReal z0;       /* reference z of the contact face at the rim */
  PetscReal h;        /* plate height of the state last accepted (nondimensional) */
  PetscReal hprev;    /* plate height of uprev */
  PetscBool have_prev;
  PetscReal max_step, min_step; /* plate steps (nondimensional) */
  PetscReal step;               /* current sub-step, kept between plate positions */
  PetscInt target_its; /* Newton iterations a sub-step aims at (-contact_target_iterations) */
  /* a solve whose residual is above fail_factor times its first one from
   * iteration fail_its on is given up (-contact_divergence_iterations,
   * -contact_divergence_factor; 0: only max_it ends it) */
  PetscInt fail_its;
  PetscReal fail_factor, f0;
  PetscBool early;              /* the test applies (plain solves, not the damped ones) */
  dm_plate_predictor predictor; /* -contact_predictor secant|tangent|none */
  PetscInt max_pseudo;          /* damped solves when the step fell below min_step */
  /* FGMRES iterations on the kept LU before it is refactored
   * (-contact_lu_refresh_iterations), and the refactorisations in the middle
   * of a linear solve so far */
  PetscInt refresh_its, refreshes;
  PetscBool refresh_start;     /* refactor at the first iteration of a solve */
  PetscReal force_scale;       /* N per unit nondimensional reaction */
  PetscReal energy_scale;      /* J per unit nondimensional enthalpy */
  PetscInt solves, iterations; /* contact SNES solves and their Newton iterations */
  PetscLogEvent ev;            /* DemorphContact: time in contact solves */
  PetscReal centre[2];         /* centre of pressure (m, deformed x, y) of the last
                                  DemorphSimPlateForce; (0, 0) in 2D */
} dm_plate;

/* Set up the plate on s (sign: side the sheet bends to, +1 or -1). The
 * contact SNES reads -contact_snes_*, -contact_ksp_*, -contact_pc_* (default:
 * basic steps, MUMPS LU, the free solver's tolerances). max_step: largest
 * plate step (m) of DemorphSimPlateMove. */
PetscErrorCode DemorphSimPlateCreate(dm_sim *s, PetscInt sign, PetscReal max_step, dm_plate *p);
PetscErrorCode DemorphSimPlateDestroy(dm_plate *p);
/* Bounds for the plate at height h (m) above the rim level. */
PetscErrorCode DemorphSimSetPlate(dm_sim *s, dm_plate *p, PetscReal h);
/* Height (m) at which the plate just touches the state u: the largest
 * sign (z - z_rim) over the contact face. */
PetscErrorCode DemorphSimPlateApex(dm_sim *s, dm_plate *p, Vec u, PetscReal *apex);
/* Start a descent from the free state u: the plate touches it (h = its
 * apex); the predictor history is cleared. */
PetscErrorCode DemorphSimPlateStart(dm_sim *s, dm_plate *p, Vec u, PetscReal *apex);
/* Move the plate from the state u (converged at p->h) to h (m), down (a
 * descent) or up (raising it from a pressed state): sub-steps
 * of at most max_step, each started from a predictor (after a free state the
 * tangent: one Newton step with the pressed nodes prescribed on the plate;
 * then by default the secant in h through the last two converged states),
 * the sub-step adapted to the Newton iterations of the last one (kept from
 * one call to the next), halved on a failed solve down to min_step, then
 * pseudo-transient damping. Only undamped converged solutions are
 * accepted. *ok: reached h (u is that state); otherwise u is the last
 * converged state, at p->h. *its: Newton iterations of the accepted steps. */
PetscErrorCode DemorphSimPlateMove(dm_sim *s, dm_plate *p, Vec u, PetscReal h, PetscBool *ok,
                                   PetscInt *its);
/* Solve the contact problem from u with the plate held at p->h (after a
 * change of the load, e.g. the voltage): *ok converged (u is the state;
 * otherwise u is left as the solver left it), *its Newton iterations; the
 * predictor history is cleared. */
PetscErrorCode DemorphSimPlateSolve(dm_sim *s, dm_plate *p, Vec u, PetscBool *ok, PetscInt *its);
/* Force on the plate (N, >= 0), contact radius (m, deformed; 0 without
 * contact) and number of active nodes of the state u under the current
 * bounds. */
PetscErrorCode DemorphSimPlateForce(dm_sim *s, dm_plate *p, Vec u, PetscReal *force,
                                    PetscReal *radius, PetscInt *nactive);
/* Electric enthalpy of u (J): the potential whose -d/dh is the plate force. */
PetscErrorCode DemorphSimPlateEnergy(dm_sim *s, dm_plate *p, Vec u, PetscReal *energy);
/* Smallest Jacobian determinant det F of u over the cells' quadrature
 * points (> 0: no element inverted). */
PetscErrorCode DemorphSimMinDetF(dm_sim *s, Vec u, PetscReal *jmin);
/* Smallest thickness stretch |F e_z| of u over the cells' quadrature points
 * (the reference sheet is flat: e_z its normal) and the reference distance
 * from the axis (m) of the cell where it is smallest: against the
 * homogeneous pull-in stretch of a voltage-driven layer (neo-Hookean:
 * 4^(-1/3) = 0.630). */
PetscErrorCode DemorphSimMinThicknessStretch(dm_sim *s, Vec u, PetscReal *l3min, PetscReal *r);
/* Stability of the pressed equilibrium u (plate at p->h): the Jacobian with
 * the active nodes' z rows and columns eliminated (the Hessian of the
 * enthalpy on the inactive set, a saddle point in the potential) factorised
 * by MUMPS LDL^T. *unstable: its negative eigenvalues beyond the potential
 * unknowns' (0: a local minimum in the displacement under the plate
 * constraint, Haynsworth inertia; -1: unknown). *lmin: the eigenvalue of
 * smallest magnitude of the displacement Schur complement (the potential
 * eliminated), by inverse iteration with the same factorisation (its sign is
 * the sign of the mode's curvature; nondimensional, it goes to 0 at a fold
 * of the plate path). its: inverse iterations (0: no eigenvalue). shift:
 * subtracted from the displacement diagonal first (0: the state itself;
 * otherwise *unstable counts the eigenvalues of the Schur complement below
 * the shift, *lmin is then that of S - shift). */
PetscErrorCode DemorphSimPlateStability(dm_sim *s, dm_plate *p, Vec u, PetscReal shift,
                                        PetscInt its, PetscInt *unstable, PetscReal *lmin);

#ifdef __cplusplus
}
#endif
#endif
