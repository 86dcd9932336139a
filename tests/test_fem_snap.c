/* Snap-through passed by the continuation's pseudo-transient damping
 * (PHYSICS.md section 3): a free Gent disk (J_lim = 20) with electrodes on
 * both faces. Its homogeneous equibiaxial voltage-stretch curve rises to a
 * limit point (Phi ~ 0.70, stretch ~ 1.27), falls, and rises again as the
 * chains lock (stretch ~ 3); past the peak, voltage control must jump to
 * the stiff branch. The test ramps Phi to 0.75: the continuation cuts its
 * step at the peak, passes it with damping, and the accepted (undamped)
 * state must be the stiff-branch solution of the same kernels. */
#include "demorph/fem.h"
#include "demorph/solve.h"
#include "fem_testing.h"

#include <petscdmplex.h>
#include <petscsnes.h>

/* Homogeneous equibiaxial film (P_rr = P_zz = 0) by Newton from l0. */
static void homogeneous(const dm_model *m, const dm_params *p, double phi, double l0, double *lam,
                        double *lam3)
{
  double l = l0, l3 = 1 / (l0 * l0);
  for (int it = 0; it < 200; it++) {
    const double F[9] = {l, 0, 0, 0, l3, 0, 0, 0, l}, G[3] = {0, phi, 0};
    dm_eval3 e;
    dm_model_eval3(m, p, F, G, DM_EVAL_STRESS | DM_EVAL_TANGENT, &e);
    const double r0 = e.P[0], r1 = e.P[4];
    const double J00 = e.A[0] + e.A[8], J01 = e.A[4], J10 = e.A[9 * 4 + 0] + e.A[9 * 4 + 8],
                 J11 = e.A[9 * 4 + 4], det = J00 * J11 - J01 * J10;
    l -= (J11 * r0 - J01 * r1) / det;
    l3 -= (-J10 * r0 + J00 * r1) / det;
    if (fabs(r0) + fabs(r1) < 1e-13) break;
  }
  *lam = l, *lam3 = l3;
}

static PetscInt naccept;
static PetscReal last_step_load[64];
static PetscErrorCode accept(void *ctx, PetscReal load, PetscInt its, Vec u)
{
  if (naccept < 64) last_step_load[naccept] = load;
  naccept++;
  return 0;
}

int main(int argc, char **argv)
{
  DM dm;
  SNES snes;
  Vec u, loc, X;
  DMLabel label;
  PetscInt faces[2] = {2, 1}, bottom = 1, top = 3, left = 4, cr = 0, cz = 1, cp = 0;
  PetscReal lo[2] = {0, 0}, hi[2] = {2, 1}, vtop = 0, reached;
  PetscBool ok;
  int fails = 0;
  const dm_params p = {1.0, 1e3, 20.0, 0, 1.0};
  const dm_model *m = dm_model_find("gent");

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  PetscCall(DMFESetUp2D(dm, DM_FE_AXISYMMETRIC, 2, m, &p));
  PetscCall(DMGetLabel(dm, "Face Sets", &label));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "axis", label, 1, &left, 0, 1, &cr,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "bottom_uz", label, 1, &bottom, 0, 1, &cz,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "ground", label, 1, &bottom, 1, 1, &cp,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "hv", label, 1, &top, 1, 1, &cp,
                          (void (*)(void))volt, NULL, &vtop, NULL));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(DMFESetFusedAssembly(dm));
  PetscCall(SNESCreate(PETSC_COMM_WORLD, &snes));
  PetscCall(SNESSetDM(snes, dm));
  {
    KSP ksp;
    PC pc;
    SNESLineSearch ls;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCSetType(pc, PCLU));
    PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
  }
  PetscCall(SNESSetTolerances(snes, 1e-10, 1e-10, 0, 25, 1000));
  PetscCall(SNESSetFromOptions(snes));
  PetscCall(DMCreateGlobalVector(dm, &u));
  PetscCall(VecSet(u, 0));
  dm_continuation cont;
  dm_continuation_defaults(&cont, 0.05);
  PetscCall(
      DMContinuationRun(snes, u, &cont, 0.0, 0.75, 0, NULL, set_phi, accept, &vtop, &reached, &ok));
  /* stretch at the outer edge (R = 2, Z = 0) */
  double lfe = NAN;
  {
    PetscSection sec, cs;
    DM cdm;
    const PetscScalar *U, *XX;
    PetscInt vs, ve;
    PetscCall(DMGetLocalVector(dm, &loc));
    PetscCall(DMPlexInsertBoundaryValues(dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
    PetscCall(DMGlobalToLocal(dm, u, INSERT_VALUES, loc));
    PetscCall(DMGetLocalSection(dm, &sec));
    PetscCall(DMGetCoordinateDM(dm, &cdm));
    PetscCall(DMGetCoordinatesLocal(dm, &X));
    PetscCall(DMGetLocalSection(cdm, &cs));
    PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
    PetscCall(VecGetArrayRead(loc, &U));
    PetscCall(VecGetArrayRead(X, &XX));
    for (PetscInt v = vs; v < ve; v++) {
      PetscInt o, xo;
      PetscCall(PetscSectionGetOffset(cs, v, &xo));
      if (PetscAbsReal(XX[xo] - 2) > 1e-9 || PetscAbsReal(XX[xo + 1]) > 1e-9) continue;
      PetscCall(PetscSectionGetFieldOffset(sec, v, 0, &o));
      lfe = 1 + U[o] / 2;
    }
    PetscCall(VecRestoreArrayRead(X, &XX));
    PetscCall(VecRestoreArrayRead(loc, &U));
    PetscCall(DMRestoreLocalVector(dm, &loc));
  }
  double lpeak = 1, l3, lstiff, a = 0;
  homogeneous(m, &p, 0.75, 3.0, &lstiff, &l3);
  /* the limit point: follow the soft branch in small steps (warm start)
   * until Newton leaves it */
  for (double phi = 1e-3; phi < 0.8; phi += 1e-4) {
    double l;
    homogeneous(m, &p, phi, lpeak, &l, &l3);
    if (!(isfinite(l) && l < 1.6 && l >= lpeak)) break;
    lpeak = l, a = phi;
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "limit point Phi = %.4f at stretch %.4f; reached Phi = %.4f (%s), %d "
                        "accepted steps\n"
                        "stretch at Phi = 0.75: FE %.6f, stiff branch %.6f (rel. error %.1e)\n",
                        a, lpeak, (double)reached, ok ? "ok" : "stopped", (int)naccept, lfe, lstiff,
                        fabs(lfe / lstiff - 1)));
  if (!ok || fabs(reached - 0.75) > 1e-12) fails++;
  if (!(a > 0.65 && a < 0.75 && lpeak < 1.6)) fails++; /* the curve has a peak below 0.75 */
  if (!(lstiff > 2.5)) fails++;                        /* and a distant stiff branch */
  if (!(fabs(lfe / lstiff - 1) < 1e-6)) fails++;       /* the FE state is on it */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d failed\n", fails));
  PetscCall(VecDestroy(&u));
  PetscCall(SNESDestroy(&snes));
  PetscCall(DMDestroy(&dm));
  PetscCall(PetscFinalize());
  return fails ? 1 : 0;
}
