/* Axisymmetric coupled FE (PETSc, Q2): a free disk with electrodes on both
 * faces expands equibiaxially and homogeneously; the FE field must equal the
 * homogeneous solution of the same kernels, and the assembled Jacobian must
 * match central differences of the residual. */
#include "demorph/fem.h"
#include "fem_testing.h"

#include <petscdmplex.h>
#include <petscsnes.h>

static double lam, lam3, Phi; /* homogeneous state: F = diag(lam, lam3, lam) */

static PetscErrorCode exact_u(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = (lam - 1) * x[0], u[1] = (lam3 - 1) * x[1];
  return 0;
}
static PetscErrorCode exact_p(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = Phi * x[1];
  return 0;
}

int main(int argc, char **argv)
{
  DM dm;
  SNES snes;
  Vec u, r, v, up, um, rp, rm, Jv;
  Mat J;
  PetscInt faces[2] = {4, 2};
  PetscReal lo[2] = {0, 0}, hi[2] = {4, 1}, vtop = 0, err[2];
  int fails = 0;
  const dm_params p = {1.0, 1e2, 0, 0, 1.0};
  const dm_model *m = dm_model_find("neohookean");

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  PetscCall(DemorphFESetUp2D(dm, DM_FE_AXISYMMETRIC, 2, m, &p));
  PetscCall(free_disk_bcs(dm, &vtop));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(fe_test_snes(dm, PETSC_FALSE, 1e-12, 1e-10, 50, &snes, &u));
  /* continuation to Phi = 0.5 (equibiaxial pull-in at 0.687) */
  for (int k = 1; k <= 5; k++) {
    SNESConvergedReason reason;
    vtop = 0.1 * k;
    PetscCall(SNESSolve(snes, NULL, u));
    PetscCall(SNESGetConvergedReason(snes, &reason));
    if (reason <= 0) {
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "step %d: SNES diverged (%d)\n", k, (int)reason));
      fails++;
    }
  }
  Phi = vtop;
  equibiaxial_film(m, &p, Phi, 1.0, &lam, &lam3);
  PetscErrorCode (*fu[2])(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar *,
                          void *) = {exact_u, exact_p};
  PetscCall(DMComputeL2FieldDiff(dm, 0.0, fu, NULL, u, err));
  /* incompressible reference Phi^2 = l^-2 - l^-8 differs by O(mu/kappa) */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "Phi = %g: homogeneous stretch %.8f (thickness %.8f); incompressible "
                        "Phi^2 - (l^-2 - l^-8) = %.2e; FE L2 error u %.2e phi %.2e\n",
                        Phi, lam, lam3, Phi * Phi - (pow(lam, -2) - pow(lam, -8)), err[0], err[1]));
  if (!(err[0] < 1e-8 && err[1] < 1e-8)) fails++;
  if (!(lam > 1.05 && lam < 1.2)) fails++;

  /* Jacobian against central differences at a perturbed state */
  PetscCall(VecDuplicate(u, &r));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &up));
  PetscCall(VecDuplicate(u, &um));
  PetscCall(VecDuplicate(u, &rp));
  PetscCall(VecDuplicate(u, &rm));
  PetscCall(VecDuplicate(u, &Jv));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(PetscRandomSetInterval(rnd, -1, 1));
  PetscCall(VecSetRandom(v, rnd));
  PetscCall(VecAXPY(u, 0.02, v)); /* a non-homogeneous state */
  PetscCall(VecSetRandom(v, rnd));
  PetscCall(DMCreateMatrix(dm, &J));
  PetscCall(SNESComputeJacobian(snes, u, J, J));
  PetscCall(MatMult(J, v, Jv));
  const PetscReal h = 1e-6;
  PetscCall(VecWAXPY(up, h, v, u));
  PetscCall(VecWAXPY(um, -h, v, u));
  PetscCall(SNESComputeFunction(snes, up, rp));
  PetscCall(SNESComputeFunction(snes, um, rm));
  PetscCall(VecAXPY(rp, -1, rm));
  PetscCall(VecScale(rp, 1 / (2 * h)));
  PetscReal nJv, nd;
  PetscCall(VecNorm(Jv, NORM_2, &nJv));
  PetscCall(VecAXPY(rp, -1, Jv));
  PetscCall(VecNorm(rp, NORM_2, &nd));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Jacobian: |J v - FD| / |J v| = %.2e\n", nd / nJv));
  if (!(nd / nJv < 1e-6)) fails++;
  /* symmetry of the saddle-point tangent */
  PetscBool sym;
  PetscCall(MatIsSymmetric(J, 1e-8, &sym));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Jacobian symmetric: %s\n", sym ? "yes" : "no"));
  if (!sym) fails++;

  /* the fused element loop against the PetscDS kernels at the same state,
   * with one material (constants) and then two (the aux field) */
  for (int pass = 0; pass < 2; pass++) {
    Mat J2;
    Vec r2;
    PetscReal nr, ndr, nj, ndj;
    if (pass == 1) {
      /* cells right of R = 2 get a stiffer, more compressible Gent material */
      DMLabel mat;
      PetscInt cs, ce;
      PetscCall(DMCreateLabel(dm, "material"));
      PetscCall(DMGetLabel(dm, "material", &mat));
      PetscCall(DMPlexGetHeightStratum(dm, 0, &cs, &ce));
      for (PetscInt c = cs; c < ce; c++) {
        PetscReal vol, cen[2];
        PetscCall(DMPlexComputeCellGeometryFVM(dm, c, &vol, cen, NULL));
        PetscCall(DMLabelSetValue(mat, c, cen[0] > 2 ? 1 : 0));
      }
      const dm_params p2[2] = {p, {3.0, 50.0, 30.0, 0, 2.0}};
      const dm_model *m2[2] = {m, dm_model_find("gent")};
      PetscCall(DemorphFESetMaterials(dm, "material", 2, m2, p2));
      PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
    }
    PetscCall(SNESComputeFunction(snes, u, r));
    PetscCall(SNESComputeJacobian(snes, u, J, J));
    PetscCall(DemorphFESetFusedAssembly(dm));
    PetscCall(VecDuplicate(u, &r2));
    PetscCall(MatDuplicate(J, MAT_DO_NOT_COPY_VALUES, &J2));
    PetscCall(SNESComputeFunction(snes, u, r2));
    PetscCall(SNESComputeJacobian(snes, u, J2, J2));
    PetscCall(VecNorm(r, NORM_2, &nr));
    PetscCall(VecAXPY(r2, -1, r));
    PetscCall(VecNorm(r2, NORM_2, &ndr));
    PetscCall(MatNorm(J, NORM_FROBENIUS, &nj));
    PetscCall(MatAXPY(J2, -1, J, SAME_NONZERO_PATTERN));
    PetscCall(MatNorm(J2, NORM_FROBENIUS, &ndj));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "fused vs PetscDS (%s): residual %.2e (|r| %.2e), Jacobian %.2e\n",
                          pass ? "two materials" : "one material", ndr / nr, nr, ndj / nj));
    if (!(ndr / nr < 1e-11 && ndj / nj < 1e-11 && nr > 1e-6)) fails++;
    PetscCall(VecDestroy(&r2));
    PetscCall(MatDestroy(&J2));
  }

  PetscCall(PetscRandomDestroy(&rnd));
  PetscCall(MatDestroy(&J));
  PetscCall(VecDestroy(&u));
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&v));
  PetscCall(VecDestroy(&up));
  PetscCall(VecDestroy(&um));
  PetscCall(VecDestroy(&rp));
  PetscCall(VecDestroy(&rm));
  PetscCall(VecDestroy(&Jv));
  PetscCall(SNESDestroy(&snes));
  PetscCall(DMDestroy(&dm));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d failed\n", fails));
  PetscCall(PetscFinalize());
  return fails ? 1 : 0;
}
