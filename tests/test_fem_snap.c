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
  Vec u;
  PetscInt faces[2] = {2, 1};
  PetscReal lo[2] = {0, 0}, hi[2] = {2, 1}, vtop = 0, reached;
  PetscBool ok;
  int fails = 0;
  const dm_params p = {1.0, 1e3, 20.0, 0, 1.0};
  const dm_model *m = dm_model_find("gent");

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  PetscCall(DemorphFESetUp2D(dm, DM_FE_AXISYMMETRIC, 2, m, &p));
  PetscCall(free_disk_bcs(dm, &vtop));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(DemorphFESetFusedAssembly(dm));
  PetscCall(fe_test_snes(dm, PETSC_TRUE, 1e-10, 1e-10, 25, &snes, &u));
  dm_continuation cont;
  dm_continuation_defaults(&cont, 0.05);
  PetscCall(DemorphContinuationRun(snes, u, &cont, 0.0, 0.75, 0, NULL, set_phi, accept, &vtop,
                                   &reached, &ok));
  /* stretch at the outer edge (R = 2, Z = 0) */
  double lfe = NAN;
  PetscCall(vertex_u(dm, u, 2, 0, 0, &lfe));
  lfe = 1 + lfe / 2;
  double lpeak = 1, l3, lstiff, a = 0;
  equibiaxial_film(m, &p, 0.75, 3.0, &lstiff, &l3);
  /* the limit point: follow the soft branch in small steps (warm start)
   * until Newton leaves it */
  for (double phi = 1e-3; phi < 0.8; phi += 1e-4) {
    double l;
    equibiaxial_film(m, &p, phi, lpeak, &l, &l3);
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
