/* Locking benchmarks of PHYSICS.md section 3 with dead shear loads. Cook's membrane: the tapered
 * panel (0,0), (48,44), (48,60), (0,44) in plane strain, clamped at x = 0, a uniform dead shear
 * traction on x = 48; nearly incompressible neo-Hookean (nu = 0.4999:
 * mu = 80.194, bulk K = 400889.8, i.e. kappa (J-1)^2 with kappa = K/2, in
 * N/mm^2), total load 100 N over the 16 mm edge (6.25 N/mm^2), in load
 * steps with the continuation of demorph simulate. Shear and volumetric
 * locking at once on a distorted mesh: Q1 locks, Q2 converges under
 * refinement. The traction enters as a PetscDS boundary residual. */
#include "demorph/fem.h"
#include "demorph/solve.h"
#include "fem_testing.h"

#include <petscdmplex.h>
#include <petscds.h>
#include <petscsnes.h>

static const double MU = 80.194, KBULK = 400889.8, LOAD = 100.0; /* N/mm^2, N/mm */

/* the panel being solved: Cook's trapezoid, or a slender cantilever L x H */
static struct {
  int cantilever;
  double L, H;     /* cantilever size */
  double traction; /* nondimensional (traction / shear modulus) */
  double kappa;    /* bulk penalty / shear modulus */
} panel = {0, 0, 0, LOAD / 16.0 / MU, 0.5 * KBULK / MU};

/* dead load per unit reference length, nondimensional (stress / mu) */
static void f0_traction(PetscInt dim, PetscInt Nf, PetscInt NfAux, const PetscInt uOff[],
                        const PetscInt uOff_x[], const PetscScalar u[], const PetscScalar u_t[],
                        const PetscScalar u_x[], const PetscInt aOff[], const PetscInt aOff_x[],
                        const PetscScalar a[], const PetscScalar a_t[], const PetscScalar a_x[],
                        PetscReal t, const PetscReal x[], const PetscReal n[], PetscInt nc,
                        const PetscScalar c[], PetscScalar f0[])
{
  f0[0] = 0.0;
  f0[1] = -c[nc - 1] * panel.traction; /* last constant: the load factor */
}

/* the load factor is the constant after the kernels' own */
typedef struct {
  PetscDS ds;
  PetscInt n;
  PetscScalar c[16];
} load_ctx;

static PetscErrorCode set_load(void *ctx, PetscReal f)
{
  load_ctx *lc = ctx;
  lc->c[lc->n] = f;
  return PetscDSSetConstants(lc->ds, lc->n + 1, lc->c);
}

/* tip u_y of the panel on an n x m mesh of degree k, load ramped by the
 * continuation: Cook's corner (48, 60), the cantilever's (L, H/2) */
static PetscErrorCode tip(PetscInt n, PetscInt m, PetscInt k, double *uy)
{
  DM dm;
  SNES snes;
  Vec u, X;
  DMLabel fs;
  PetscDS ds;
  PetscWeakForm wf;
  PetscInt faces[2] = {n, m}, left = 4, right = 2, bd;
  PetscReal lo[2] = {0, 0}, hi[2] = {1, 1};
  const dm_params p = {1.0, panel.kappa, 0, 0, 1.0};
  PetscFunctionBeginUser;
  PetscCall(
      DMPlexCreateBoxMesh(PETSC_COMM_WORLD, 2, PETSC_FALSE, faces, lo, hi, NULL, PETSC_TRUE, &dm));
  /* unit square -> trapezoid: x = 48 s, y = 44 s + t (44 + 16 s - 44 s) */
  {
    PetscScalar *c;
    PetscInt nc;
    PetscCall(DMGetCoordinatesLocal(dm, &X));
    PetscCall(VecGetLocalSize(X, &nc));
    PetscCall(VecGetArray(X, &c));
    for (PetscInt i = 0; i < nc; i += 2) {
      const PetscReal s = c[i], t = c[i + 1];
      if (panel.cantilever)
        c[i] = panel.L * s, c[i + 1] = panel.H * t;
      else
        c[i] = 48 * s, c[i + 1] = 44 * s + t * (44 - 28 * s);
    }
    PetscCall(VecRestoreArray(X, &c));
    PetscCall(DMSetCoordinatesLocal(dm, X));
  }
  PetscCall(DemorphFESetUp2D(dm, DM_FE_PLANE_STRAIN, k, dm_model_find("neohookean"), &p));
  PetscCall(DMGetLabel(dm, "Face Sets", &fs));
  /* purely mechanical: phi = 0 on the clamp keeps the electric block regular */
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "clamp", fs, 1, &left, 0, 0, NULL,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "ground", fs, 1, &left, 1, 0, NULL,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(
      DMAddBoundary(dm, DM_BC_NATURAL, "shear", fs, 1, &right, 0, 0, NULL, NULL, NULL, NULL, &bd));
  PetscCall(DMGetDS(dm, &ds));
  PetscCall(PetscDSGetBoundary(ds, bd, &wf, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,
                               NULL, NULL));
  PetscCall(PetscWeakFormSetIndexBdResidual(wf, fs, right, 0, 0, 0, f0_traction, 0, NULL));
  PetscCall(DMPlexSetSNESLocalFEM(dm, NULL, NULL, NULL));
  PetscCall(fe_test_snes(dm, PETSC_TRUE, 1e-10, 1e-10, 30, &snes, &u));
  load_ctx lc = {ds, 0, {0}};
  const PetscScalar *c0;
  PetscCall(PetscDSGetConstants(ds, &lc.n, &c0));
  for (PetscInt i = 0; i < lc.n; i++) lc.c[i] = c0[i];
  dm_continuation cont;
  PetscReal reached;
  PetscBool ok;
  dm_continuation_defaults(&cont, 0.1);
  PetscCall(DemorphContinuationRun(snes, u, &cont, 0.0, 1.0, 0, NULL, set_load, NULL, &lc, &reached,
                                   &ok));
  PetscCheck(ok, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "Cook n=%d k=%d: load %g", (int)n,
             (int)k, (double)reached);
  /* u_y at the tip vertex */
  const double xt = panel.cantilever ? panel.L : 48, yt = panel.cantilever ? 0.5 * panel.H : 60;
  PetscCall(vertex_u(dm, u, xt, yt, 1, uy));
  PetscCall(VecDestroy(&u));
  PetscCall(SNESDestroy(&snes));
  PetscCall(DMDestroy(&dm));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  double q1c, q2[3], q1f;
  int fails = 0;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(tip(4, 4, 1, &q1c));
  PetscCall(tip(16, 16, 1, &q1f));
  PetscCall(tip(4, 4, 2, &q2[0]));
  PetscCall(tip(8, 8, 2, &q2[1]));
  PetscCall(tip(16, 16, 2, &q2[2]));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "Cook tip u_y (mm): Q1 4x4 %.4f, Q1 16x16 %.4f; Q2 4x4 %.4f, 8x8 %.4f, "
                        "16x16 %.4f\n",
                        q1c, q1f, q2[0], q2[1], q2[2]));
  /* Q2 converges from below towards the mixed/F-bar value ~6.9 (32x32: see
   * docs/models.md); Q1 stays locked (volumetric and shear) */
  if (!(q2[0] < q2[1] && q2[1] < q2[2] && q2[2] / q2[1] - 1 < 0.04)) fails++;
  if (!(q2[2] > 6.6 && q2[2] < 7.1)) fails++;
  if (!(q1c < 0.4 * q2[2] && q1f < 0.5 * q2[2])) fails++;
  /* slender cantilever, L/H = 20, nearly incompressible (kappa/mu = 1e4),
   * tip load P per unit depth with delta/L ~ 1e-3 (linear range): beam
   * theory delta = P L^3 / (3 E' I) with E' = 4 mu (plane strain, nu = 1/2),
   * I = H^3/12, plus the shear term P L / (5/6 mu H) (+0.3 %) */
  panel.cantilever = 1, panel.L = 20, panel.H = 1, panel.kappa = 1e4;
  const double P = 2.5e-6, inertia = 1.0 / 12;
  panel.traction = P / panel.H;
  const double beam =
      P * pow(panel.L, 3) / (3 * 4.0 * inertia) + P * panel.L / (5.0 / 6.0 * panel.H);
  double c2, c1;
  PetscCall(tip(20, 2, 2, &c2));
  PetscCall(tip(20, 2, 1, &c1));
  double c4;
  PetscCall(tip(40, 4, 2, &c4));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "cantilever tip: beam theory %.6e, Q2 20x2 %.6e (%+.2f %%), 40x4 %+.2f "
                        "%%, Q1 20x2 %.6e (%.1f %%)\n",
                        beam, c2, 100 * (c2 / beam - 1), 100 * (c4 / beam - 1), c1,
                        100 * (c1 / beam - 1)));
  /* Q2 converges to the beam from below (80x8: -1.4 %, by hand), Q1 locks */
  if (!(fabs(c2 / beam - 1) < 0.06 && fabs(c4 / beam - 1) < 0.03 && c4 > c2)) fails++;
  if (!(c1 / beam < 0.2)) fails++;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d failed\n", fails));
  PetscCall(PetscFinalize());
  return fails ? 1 : 0;
}
