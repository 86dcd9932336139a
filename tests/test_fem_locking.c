/* Locking check behind the choice of Q2 (PHYSICS.md section 4): a thin
 * nearly incompressible bilayer strip (plane strain, 20 x 2, clamped at
 * x = 0) whose lower layer is actuated bends; its tip deflection on a coarse
 * Q1 mesh collapses (volumetric locking: -99.5 %), while Q2 on the same mesh
 * is within 3 % of Q2 on a 2x finer mesh (-2.6 % from 4x finer). */
#include "demorph/fem.h"
#include "demorph/solve.h"
#include "fem_testing.h"

#include <petscdmplex.h>
#include <petscsnes.h>

/* Tip deflection u_z at (20, 2) for a mesh of nx x nz cells of degree k. */
static PetscErrorCode tip(PetscInt nx, PetscInt nz, PetscInt k, double kappa, double *uz)
{
  DM dm;
  SNES snes;
  Vec u;
  DMLabel fs, el;
  PetscInt faces[2] = {nx, nz}, left = 4, bottom = 1, top = 3, one = 1, c0 = 0;
  PetscReal lo[2] = {0, 0}, hi[2] = {20, 2}, phi = 0, reached;
  PetscBool ok;
  const dm_params p = {1.0, kappa, 0, 0, 1.0};
  PetscFunctionBeginUser;
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  PetscCall(DemorphFESetUp2D(dm, DM_FE_PLANE_STRAIN, k, dm_model_find("neohookean"), &p));
  PetscCall(DMGetLabel(dm, "Face Sets", &fs));
  /* the electrode between the layers: interior edges at z = 1 */
  PetscCall(DMCreateLabel(dm, "electrode"));
  PetscCall(DMGetLabel(dm, "electrode", &el));
  PetscInt es, ee;
  PetscCall(DMPlexGetDepthStratum(dm, 1, &es, &ee));
  for (PetscInt e = es; e < ee; e++) {
    PetscReal vol, cen[2], nrm[2];
    PetscCall(DMPlexComputeCellGeometryFVM(dm, e, &vol, cen, nrm));
    if (PetscAbsReal(cen[1] - 1.0) < 1e-9) PetscCall(DMLabelSetValue(el, e, 1));
  }
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "clamp", fs, 1, &left, 0, 0, NULL,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "ground", fs, 1, &bottom, 1, 1, &c0,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "hv_mid", el, 1, &one, 1, 1, &c0,
                          (void (*)(void))volt, NULL, &phi, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "hv_top", fs, 1, &top, 1, 1, &c0,
                          (void (*)(void))volt, NULL, &phi, NULL));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(DemorphFESetFusedAssembly(dm));
  PetscCall(fe_test_snes(dm, PETSC_TRUE, 1e-10, 1e-10, 30, &snes, &u));
  dm_continuation cont;
  dm_continuation_defaults(&cont, 0.1);
  PetscCall(DemorphContinuationRun(snes, u, &cont, 0.0, 0.3, 0, NULL, set_phi, NULL, &phi, &reached,
                                   &ok));
  PetscCheck(ok, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "strip did not converge");
  /* u_z at the top right corner vertex */
  PetscCall(vertex_u(dm, u, 20, 2, 1, uz));
  PetscCall(VecDestroy(&u));
  PetscCall(SNESDestroy(&snes));
  PetscCall(DMDestroy(&dm));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  double ref, q2, q1;
  int fails = 0;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  const double kappa = 1e3; /* nu = 0.4995 with the paper's kappa (J-1)^2 */
  PetscCall(tip(40, 4, 2, kappa, &ref));
  PetscCall(tip(20, 2, 2, kappa, &q2));
  PetscCall(tip(20, 2, 1, kappa, &q1));
  PetscCall(
      PetscPrintf(PETSC_COMM_WORLD,
                  "tip deflection: Q2 40x4 %.5f, Q2 20x2 %.5f (%.2f %%), Q1 20x2 %.5f (%.1f %%)\n",
                  ref, q2, 100 * (q2 / ref - 1), q1, 100 * (q1 / ref - 1)));
  if (!(fabs(ref) > 0.5)) fails++;           /* it does bend */
  if (!(fabs(q2 / ref - 1) < 0.03)) fails++; /* Q2 does not lock */
  if (!(fabs(q1 / ref) < 0.8)) fails++;      /* Q1 does */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d failed\n", fails));
  PetscCall(PetscFinalize());
  return fails ? 1 : 0;
}
