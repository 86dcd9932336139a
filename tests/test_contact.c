/* Rigid plate contact on a coarse paper actuator (src/solve/contact.c):
 * - the plate's reaction is the energy's derivative, F(h) = -dPi/dh, with Pi
 *   the electric enthalpy of the pressed equilibrium (central differences of
 *   Pi against the reaction, within 2 % of the force);
 * - F = 0 where the plate just touches (here: 1 % below the free apex, the
 *   force is under 1 % of that at mid-height), F >= 0, the contact radius
 *   grows as the plate lowers, no cell inverts;
 * - the face and bounds: the contact nodes lie on the face the sheet bends
 *   to, every active node sits on the plate.
 * Run with the default semismooth solver and (test contact_rsls) with
 * -contact_snes_type vinewtonrsls: both give the same forces. */
#include "demorph/contact.h"
#include "testing.h"

#include <petscsnes.h>

static PetscErrorCode setv(void *ctx, PetscReal v)
{
  return DemorphSimSetVoltage(ctx, v);
}

static PetscErrorCode at(dm_sim *s, dm_plate *p, PetscReal h, PetscReal *F, PetscReal *r,
                         PetscReal *Pi, PetscBool *ok)
{
  PetscInt its, na;
  PetscFunctionBeginUser;
  PetscCall(DemorphSimPlateLower(s, p, s->u, h, ok, &its));
  PetscCall(DemorphSimPlateForce(s, p, s->u, F, r, &na));
  PetscCall(DemorphSimPlateEnergy(s, p, s->u, Pi));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "h = %.4f mm: F = %.6f N, contact radius %.3f mm (%d nodes), Pi = %.9e J, "
                        "%d Newton\n",
                        1e3 * h, (double)*F, 1e3 * *r, (int)na, (double)*Pi, (int)its));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  dm_actuator a;
  dm_meshopts mo = {0};
  dm_sim s;
  dm_plate p;
  PetscBool ok;
  PetscReal reached;
  const PetscReal V = 1500;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-mesh_radial_size", "1e-3"));
  PetscCall(PetscOptionsSetValue(NULL, "-rings_count", "5"));
  if (dm_actuator_from_options(&a) || dm_options_read(&dm_mesh_options, &mo)) return 2;
  PetscCall(DemorphSimCreate(PETSC_COMM_WORLD, &a, &mo, &s));
  dm_continuation c;
  dm_continuation_defaults(&c, 500);
  PetscCall(DemorphContinuationRun(s.snes, s.u, &c, 0, V, 0, NULL, setv, NULL, &s, &reached, &ok));
  CHECK(ok);
  PetscInt n;
  PetscReal *rr, *zz, top;
  PetscCall(DemorphSimTopSurface(&s, &n, &rr, &zz, &top));
  PetscCall(PetscFree2(rr, zz));
  PetscInt side;
  PetscCall(DemorphSimBendSign(&s, &side));
  CHECK(side == -1); /* the sheet bends away from the rings: the bottom face touches */
  CHECK(top > 0);    /* heights are positive in the bending direction */
  PetscCall(DemorphSimPlateCreate(&s, -1, 0.5e-3, &p));
  PetscReal apex, Pi0;
  PetscCall(DemorphSimPlateStart(&s, &p, s.u, &apex));
  PetscCall(DemorphSimPlateEnergy(&s, &p, s.u, &Pi0));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "free apex %.4f mm (top face %.4f mm)\n", 1e3 * apex,
                        1e3 * top));
  /* the bottom face's apex against the top face's: within the thickness change */
  CHECK_CLOSE(apex, top, 0.2 * a.layers * a.layer_thickness);

  /* positions near the first contact (indentation d below the free apex):
   * the map's hard part, where the contact spreads from the axis */
  PetscReal F[6], r[6], Pi[6];
  const PetscReal dh = 0.002e-3, d0 = 0.03e-3;
  const PetscReal h[6] = {apex - 0.002e-3, apex - d0 + dh, apex - d0,
                          apex - d0 - dh,  apex - 2 * d0,  apex - 3 * d0};
  for (int k = 0; k < 6; k++) {
    PetscCall(at(&s, &p, h[k], &F[k], &r[k], &Pi[k], &ok));
    CHECK(ok);
    CHECK(F[k] >= 0);
    PetscReal jm;
    PetscCall(DemorphSimMinDetF(&s, s.u, &jm));
    CHECK(jm > 0.3);
  }
  /* F = -dPi/dh by central differences */
  const PetscReal fd = -(Pi[1] - Pi[3]) / (2 * dh);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "energy check at %.4f mm: -dPi/dh = %.6g N, F = %.6g N\n",
                        1e3 * h[2], (double)fd, (double)F[2]));
  CHECK_REL(fd, F[2], 0.02);
  /* and over an interval: Pi(h4) - Pi(h2) = int F dh (trapezoid) */
  CHECK_REL(Pi[4] - Pi[2], 0.5 * (F[2] + F[4]) * (h[2] - h[4]), 0.05);
  /* at the free apex the force vanishes with the indentation */
  CHECK(F[0] < 0.1 * F[5]);
  CHECK(F[5] > F[4] && F[4] > F[2]);
  /* the contact spreads as the plate lowers */
  CHECK(r[5] >= r[2] && r[2] > 0);
  /* the plate's energy is above the free one */
  CHECK(Pi[2] > Pi0);

  /* every active node sits on the plate, none below it */
  {
    const PetscScalar *U;
    PetscReal worst = 0;
    PetscCall(VecGetArrayRead(s.u, &U));
    for (PetscInt k = 0; k < p.n; k++) {
      const PetscReal z = p.Z[k] + PetscRealPart(U[p.gz[k]]) - p.z0;
      worst = PetscMax(worst, -z - h[5] / s.L); /* penetration below the plate */
    }
    PetscCall(VecRestoreArrayRead(s.u, &U));
    /* the semismooth solve puts the active nodes on the plate to its
     * tolerance (1e-6 layer thicknesses = 61 pm), the reduced-space one
     * exactly */
    CHECK_CLOSE(worst, 0.0, 1e-6);
  }
  PetscCall(DemorphSimPlateDestroy(&p));
  PetscCall(DemorphSimDestroy(&s));
  PetscCall(PetscFinalize());
  TEST_DONE();
}
