/* Plane-strain coupled FE (Q2): the pure-shear film of PHYSICS.md section 3.
 * A strip with electrodes on both faces, free at one end: lambda =
 * (1 - Phi^2)^(-1/4) (neo-Hookean) within 1e-3 at kappa/mu = 1e4; Gent
 * J_lim = 20 reaches lambda = 2 at Phi = 1.0278 (continuation with cutback). The FE field must
 * equal the homogeneous state of the same kernels. */
#include "demorph/fem.h"
#include "demorph/solve.h"
#include "fem_testing.h"

#include <petscdmplex.h>
#include <petscsnes.h>

static double l1, l3, Phi;

static PetscErrorCode exact_u(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = (l1 - 1) * x[0], u[1] = (l3 - 1) * x[1];
  return 0;
}
static PetscErrorCode exact_p(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = Phi * x[1];
  return 0;
}

/* P_11 = P_33 = 0 for F = diag(l1, l3, 1) in (x, z, y) order. */
static void homogeneous(const dm_model *m, const dm_params *p, double phi)
{
  for (int it = 0; it < 100; it++) {
    const double F[9] = {l1, 0, 0, 0, l3, 0, 0, 0, 1}, G[3] = {0, phi, 0};
    dm_eval3 e;
    dm_model_eval3(m, p, F, G, DM_EVAL_STRESS | DM_EVAL_TANGENT, &e);
    const double r0 = e.P[0], r1 = e.P[4], J00 = e.A[0], J01 = e.A[4], J10 = e.A[36], J11 = e.A[40],
                 det = J00 * J11 - J01 * J10;
    l1 -= (J11 * r0 - J01 * r1) / det;
    l3 -= (-J10 * r0 + J00 * r1) / det;
    if (fabs(r0) + fabs(r1) < 1e-13) break;
  }
}

static int run(const char *model, dm_params p, double step, const double *targets, int nt,
               const double *want, double tol)
{
  DM dm;
  SNES snes;
  Vec u;
  DMLabel label;
  PetscInt faces[2] = {4, 2}, bottom = 1, top = 3, left = 4, c0 = 0, c1 = 1;
  PetscReal lo[2] = {0, 0}, hi[2] = {4, 1}, vtop = 0, err[2];
  int fails = 0;
  const dm_model *m = dm_model_find(model);
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  PetscCall(DemorphFESetUp2D(dm, DM_FE_PLANE_STRAIN, 2, m, &p));
  PetscCall(DMGetLabel(dm, "Face Sets", &label));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "sym", label, 1, &left, 0, 1, &c0,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "bottom_uz", label, 1, &bottom, 0, 1, &c1,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "ground", label, 1, &bottom, 1, 1, &c0,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "hv", label, 1, &top, 1, 1, &c0,
                          (void (*)(void))volt, NULL, &vtop, NULL));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(fe_test_snes(dm, PETSC_FALSE, 1e-11, 1e-10, 50, &snes, &u));
  double phi = 0;
  l1 = l3 = 1;
  dm_continuation cont;
  dm_continuation_defaults(&cont, step);
  for (int t = 0; t < nt; t++) {
    PetscBool ok;
    PetscReal reached;
    PetscCall(DemorphContinuationRun(snes, u, &cont, phi, targets[t], 0, NULL, set_phi, NULL, &vtop,
                                     &reached, &ok));
    if (!ok) {
      PetscCall(
          PetscPrintf(PETSC_COMM_WORLD, "%s: continuation stopped at Phi = %g\n", model, reached));
      fails++;
    }
    phi = reached;
    Phi = phi;
    homogeneous(m, &p, Phi);
    PetscErrorCode (*fu[2])(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar *,
                            void *) = {exact_u, exact_p};
    PetscCall(DMComputeL2FieldDiff(dm, 0.0, fu, NULL, u, err));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "%s pure shear: Phi = %.4f lambda = %.6f (closed form %.6f, off %.1e); "
                          "FE - homogeneous L2 %.1e %.1e\n",
                          model, Phi, l1, want[t], fabs(l1 - want[t]), err[0], err[1]));
    if (!(fabs(l1 - want[t]) < tol && err[0] < 1e-8 && err[1] < 1e-8)) fails++;
  }
  PetscCall(VecDestroy(&u));
  PetscCall(SNESDestroy(&snes));
  PetscCall(DMDestroy(&dm));
  return fails;
}

int main(int argc, char **argv)
{
  int fails = 0;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  const double tn[3] = {0.5, 0.7, 0.9}, wn[3] = {1.07457, 1.18333, 1.51465};
  fails += run("neohookean", (dm_params){1.0, 1e4, 0, 0, 1.0}, 0.09, tn, 3, wn, 1e-3);
  /* lambda = 3 (Phi = 1.238) is checked on the kernels in test_models. Near
   * Phi = 0.976 the nearly incompressible strip has a singular tangent
   * (steps that land on it fail even after cutback); steps of 0.062 pass it. */
  const double tg[1] = {1.0278}, wg[1] = {2.0};
  fails += run("gent", (dm_params){1.0, 1e4, 20.0, 0, 1.0}, 0.0619, tg, 1, wg, 2e-3);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d failed\n", fails));
  PetscCall(PetscFinalize());
  return fails ? 1 : 0;
}
