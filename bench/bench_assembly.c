/* FE assembly against factorisation on the paper actuator (or the one given
 * by -options_file): the fused element loop and PETSc's PetscDS integration,
 * residual and Jacobian, against one numerical factorisation of the same
 * Jacobian, at a converged state at 2 kV. Best of 10 wall times each: the
 * ratios are what docs/performance.md reports. */
#include "demorph/fem.h"
#include "demorph/simulate.h"

#include <petscdmplex.h>

static PetscErrorCode best_of(SNES snes, Vec u, Vec r, Mat J, int what, PC pc, double *best)
{
  PetscFunctionBeginUser;
  *best = 1e30;
  for (int k = 0; k < 10; k++) {
    if (what == 2) PetscCall(SNESComputeJacobian(snes, u, J, J)); /* new values */
    const double t0 = MPI_Wtime();
    if (what == 0)
      PetscCall(SNESComputeFunction(snes, u, r));
    else if (what == 1)
      PetscCall(SNESComputeJacobian(snes, u, J, J));
    else {
      PetscCall(PCSetOperators(pc, J, J));
      PetscCall(PCSetUp(pc)); /* numerical factorisation */
    }
    const double t = MPI_Wtime() - t0;
    if (t < *best) *best = t;
  }
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  dm_actuator a;
  dm_meshopts mo = {0};
  dm_sim s;
  Vec r;
  Mat J;
  KSP ksp;
  PC pc;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  if (dm_actuator_from_options(&a) || dm_options_read(&dm_mesh_options, &mo) ||
      dm_meshopts_check(&mo)) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "bad actuator options\n"));
    PetscCall(PetscFinalize());
    return 2;
  }
  PetscInt nsteps = 20;
  PetscBool fused_only = PETSC_FALSE;
  /* for instruction counts under callgrind: fewer steps, no PetscDS part */
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-bench_steps", &nsteps, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-bench_fused_only", &fused_only, NULL));
  PetscCall(DemorphSimCreate(PETSC_COMM_WORLD, &a, &mo, &s));
  for (int k = 1; k <= nsteps; k++) {
    PetscCall(DemorphSimSetVoltage(&s, 100.0 * k));
    PetscCall(SNESSolve(s.snes, NULL, s.u));
    SNESConvergedReason why;
    PetscCall(SNESGetConvergedReason(s.snes, &why));
    PetscCheck(why > 0, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "no equilibrium at %d V",
               100 * k);
  }
  PetscCall(VecDuplicate(s.u, &r));
  PetscCall(DMCreateMatrix(s.dm, &J));
  PetscCall(SNESGetKSP(s.snes, &ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  double rf, jf, lu, rp, jp;
  PetscCall(SNESSetUp(s.snes));
  PetscCall(best_of(s.snes, s.u, r, J, 0, pc, &rf));
  PetscCall(best_of(s.snes, s.u, r, J, 1, pc, &jf));
  if (fused_only) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fused: residual %.2f ms, Jacobian %.2f ms\n", 1e3 * rf,
                          1e3 * jf));
    PetscCall(VecDestroy(&r));
    PetscCall(MatDestroy(&J));
    PetscCall(DemorphSimDestroy(&s));
    PetscCall(PetscFinalize());
    return 0;
  }
  PetscCall(best_of(s.snes, s.u, r, J, 2, pc, &lu));
  double tbc = 1e30;
  {
    Vec loc;
    PetscCall(DMGetLocalVector(s.dm, &loc));
    for (int k = 0; k < 5; k++) {
      const double t0 = MPI_Wtime();
      PetscCall(DMPlexInsertBoundaryValues(s.dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
      tbc = PetscMin(tbc, MPI_Wtime() - t0);
    }
    PetscCall(DMRestoreLocalVector(s.dm, &loc));
  }
  PetscCall(DMPlexSetSNESLocalFEM(s.dm, NULL, NULL, NULL));
  PetscCall(best_of(s.snes, s.u, r, J, 0, pc, &rp));
  PetscCall(best_of(s.snes, s.u, r, J, 1, pc, &jp));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "%d unknowns, %d radial cells: factorisation %.1f ms\n"
                        "  fused:   residual %.2f ms, Jacobian %.2f ms  (assembly/factorisation "
                        "%.2f)\n"
                        "  PetscDS: residual %.2f ms, Jacobian %.2f ms  (fused is %.1fx faster)\n"
                        "  boundary-value projection (once per voltage): %.2f ms\n",
                        (int)s.ndofs, (int)s.ncells, 1e3 * lu, 1e3 * rf, 1e3 * jf, (rf + jf) / lu,
                        1e3 * rp, 1e3 * jp, (rp + jp) / (rf + jf), 1e3 * tbc));
  PetscCall(VecDestroy(&r));
  PetscCall(MatDestroy(&J));
  PetscCall(DemorphSimDestroy(&s));
  PetscCall(PetscFinalize());
  return 0;
}
