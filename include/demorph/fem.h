/* Finite-element residual and Jacobian of the fully coupled electro-elastic
 * problem on DMPlex + PetscFE, from the shared pointwise models.
 *
 * Unknowns: field 0 displacement u (dim components), field 1 potential phi.
 * Weak form (total Lagrangian, electric enthalpy Omega):
 *   int P : Grad v dV = 0,   int -D . Grad psi dV = 0,
 * a symmetric saddle point. In the axisymmetric (r, z) setting dV = 2 pi R dR dZ
 * (the 2 pi is dropped) and the hoop stretch 1 + u_r / R adds P_tt v_r / R.
 * Quantities are nondimensional (length t0, stress mu, potential
 * t0 sqrt(mu/eps)); the caller scales parameters and results. */
#ifndef DEMORPH_FEM_H
#define DEMORPH_FEM_H

#include "demorph/model.h"

#include <petscdm.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { DM_FE_AXISYMMETRIC, DM_FE_PLANE_STRAIN } dm_fe_kind;

/* Create the fields (Lagrange of degree order for u and phi on quads) and
 * the kernels with one material on dm (dim 2). Axisymmetric: coordinates
 * (R, Z), R > 0 at every quadrature point; plane strain: (X, Z), the
 * out-of-plane stretch fixed to 1 (the pure-shear film, locking tests). */
PetscErrorCode DemorphFESetUp2D(DM dm, dm_fe_kind kind, PetscInt order, const dm_model *m,
                                const dm_params *p);

/* Per-cell materials: cells with value k of `label` get models[k], params[k]
 * (nondimensional), through an auxiliary P0 field read by the kernels. Call
 * after DemorphFESetUp2D (and after distribution). */
PetscErrorCode DemorphFESetMaterials(DM dm, const char *label, PetscInt nmat,
                                     const dm_model *const models[], const dm_params params[]);

/* Replace the PetscDS residual and Jacobian on dm by a fused element loop
 * over the same weak form (one model evaluation per quadrature point, element
 * matrix B^T M B, COO assembly). Call after DemorphFESetUp2D, DemorphFESetMaterials and
 * the essential boundary conditions (DMAddBoundary); their functions are then
 * evaluated at the Lagrange nodes directly on every evaluation (no
 * projection), so they may depend on a load through their context. Natural
 * (boundary-integral) conditions are not assembled by this loop. */
PetscErrorCode DemorphFESetFusedAssembly(DM dm);

/* Integral of the electric enthalpy Omega over the domain for the global
 * solution U (nondimensional; per unit 2 pi in the axisymmetric case), from
 * the PetscDS objective kernel: the potential energy whose derivative in a
 * prescribed displacement is the reaction (the plate's energy check). */
PetscErrorCode DemorphFEEnergy(DM dm, Vec U, PetscReal *energy);

/* Output fields of a local solution (with boundary values), in SI, on one DM
 * for a single VTU file: displacement (m) and potential (V) at the vertices
 * (Q1), and per cell (P0) the electric field (V/m), the Cauchy stress (rr, zz,
 * tt, rz; Pa), the principal log strains (in-plane max, min, hoop) and the
 * material (0 elastomer, 1 ring). Caller destroys odm and fields. */
PetscErrorCode DemorphFEOutputFields(DM dm, Vec localU, double length, double stress, double volts,
                                     DM *odm, Vec *fields);

#ifdef __cplusplus
}
#endif
#endif
