#include "demorph/simulate.h"

#include "demorph/fem.h"

#include <petscdmplex.h>
#include <stdlib.h>

static PetscErrorCode bc_zero(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  for (PetscInt c = 0; c < Nc; c++) u[c] = 0.0;
  return 0;
}

static PetscErrorCode bc_volt(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = *(const PetscReal *)ctx;
  return 0;
}

/* Solver defaults the user can override with -snes_* / -ksp_* / -pc_*: plain
 * Newton steps (the saddle point defeats backtracking on |F|^2, PHYSICS.md),
 * a direct solver that pivots (MUMPS), and an absolute floor so a converged
 * state is not refused for round-off. */
static PetscErrorCode set_default(const char *name, const char *value)
{
  PetscBool set;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, name, &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, name, value));
  PetscFunctionReturn(0);
}

PetscErrorCode DMSimCreate(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *mo, dm_sim *s)
{
  DM dist = NULL;
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  s->act = *a;
  s->mesh = *mo;
  const dm_params pe = dm_material_params(&a->elastomer);
  s->L = a->layer_thickness;
  s->S = pe.mu;
  s->V0 = a->layer_thickness * sqrt(pe.mu / pe.eps);
  PetscCall(DMCreateActuatorMeshAxisym(comm, a, mo, s->L, &s->dm, &s->ncells));
  PetscCall(DMSetFromOptions(s->dm));
  PetscCall(DMPlexDistribute(s->dm, 0, NULL, &dist));
  if (dist) {
    PetscCall(DMDestroy(&s->dm));
    s->dm = dist;
  }
  /* nondimensional materials: 0 elastomer, 1 rings */
  const dm_params ps = dm_material_params(&a->stiffener_material);
  const dm_params p[2] = {{1.0, pe.kappa / pe.mu, pe.jlim, pe.c2 / pe.mu, 1.0},
                          {ps.mu / pe.mu, ps.kappa / pe.mu, ps.jlim, 0.0, ps.eps / pe.eps}};
  const dm_model *m[2] = {dm_model_find(a->elastomer.model), dm_model_find("neohookean")};
  PetscCall(DMFESetUp2D(s->dm, DM_FE_AXISYMMETRIC, 2, m[0], &p[0]));
  PetscCall(DMFESetMaterials(s->dm, "material", 2, m, p));
  DMLabel bc;
  PetscCall(DMGetLabel(s->dm, "bc", &bc));
  const PetscInt axis = 1, corner = 3, c0 = 0, c1 = 1;
  PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "axis", bc, 1, &axis, 0, 1, &c0,
                          (void (*)(void))bc_zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "rim_z", bc, 1, &corner, 0, 1, &c1,
                          (void (*)(void))bc_zero, NULL, NULL, NULL));
  PetscInt ng = 0, nh = 0, vg[DM_MAX_LAYERS + 1], vh[DM_MAX_LAYERS + 1];
  for (int k = 0; k < a->n_electrodes; k++) {
    if (a->channel_scale[a->electrodes[k].channel] == 0.0) vg[ng++] = 100 + k;
    else vh[nh++] = 100 + k;
  }
  if (ng)
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "ground", bc, ng, vg, 1, 0, NULL,
                            (void (*)(void))bc_zero, NULL, NULL, NULL));
  if (nh)
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "high_voltage", bc, nh, vh, 1, 0, NULL,
                            (void (*)(void))bc_volt, NULL, &s->vhat, NULL));
  PetscCall(DMPlexSetSNESLocalFEM(s->dm, NULL, NULL, NULL));
  PetscCall(set_default("-snes_linesearch_type", "basic"));
  PetscCall(set_default("-ksp_type", "preonly"));
  PetscCall(set_default("-pc_type", "lu"));
  PetscCall(set_default("-pc_factor_mat_solver_type", "mumps"));
  PetscCall(set_default("-snes_atol", "1e-9"));
  PetscCall(set_default("-snes_rtol", "1e-9"));
  PetscCall(set_default("-snes_stol", "1e-12"));
  PetscCall(set_default("-snes_max_it", "25"));
  PetscCall(SNESCreate(comm, &s->snes));
  PetscCall(SNESSetDM(s->snes, s->dm));
  PetscCall(SNESSetFromOptions(s->snes));
  PetscCall(DMCreateGlobalVector(s->dm, &s->u));
  PetscCall(PetscObjectSetName((PetscObject)s->u, "solution"));
  PetscCall(VecSet(s->u, 0.0));
  PetscCall(VecGetSize(s->u, &s->ndofs));
  PetscFunctionReturn(0);
}

PetscErrorCode DMSimDestroy(dm_sim *s)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&s->u));
  PetscCall(SNESDestroy(&s->snes));
  PetscCall(DMDestroy(&s->dm));
  PetscFunctionReturn(0);
}

PetscErrorCode DMSimSetVoltage(dm_sim *s, double volts)
{
  s->vhat = volts / s->V0;
  return 0;
}

static int cmp3(const void *a, const void *b)
{
  const PetscReal x = ((const PetscReal *)a)[0], y = ((const PetscReal *)b)[0];
  return (x > y) - (x < y);
}

PetscErrorCode DMSimTopSurface(dm_sim *s, PetscInt *n, PetscReal **r, PetscReal **z, PetscReal *apex)
{
  Vec loc, coords;
  PetscSection sec, csec;
  DM cdm;
  DMLabel top;
  const PetscScalar *U, *X;
  IS is;
  PetscMPIInt rank, size;
  MPI_Comm comm;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetComm((PetscObject)s->dm, &comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(DMGetLocalVector(s->dm, &loc));
  PetscCall(DMPlexInsertBoundaryValues(s->dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
  PetscCall(DMGlobalToLocal(s->dm, s->u, INSERT_VALUES, loc));
  PetscCall(DMGetLocalSection(s->dm, &sec));
  PetscCall(DMGetCoordinateDM(s->dm, &cdm));
  PetscCall(DMGetCoordinatesLocal(s->dm, &coords));
  PetscCall(DMGetLocalSection(cdm, &csec));
  PetscCall(DMGetLabel(s->dm, "top", &top));
  PetscCall(DMLabelGetStratumIS(top, 1, &is));
  PetscInt nl = 0;
  const PetscInt *pts = NULL;
  if (is) {
    PetscCall(ISGetLocalSize(is, &nl));
    PetscCall(ISGetIndices(is, &pts));
  }
  PetscReal *mine;
  PetscCall(PetscMalloc1(3 * nl + 1, &mine));
  PetscCall(VecGetArrayRead(loc, &U));
  PetscCall(VecGetArrayRead(coords, &X));
  for (PetscInt i = 0; i < nl; i++) {
    PetscInt uo, xo;
    PetscCall(PetscSectionGetFieldOffset(sec, pts[i], 0, &uo));
    PetscCall(PetscSectionGetOffset(csec, pts[i], &xo));
    mine[3 * i] = X[xo];
    mine[3 * i + 1] = X[xo] + U[uo];
    mine[3 * i + 2] = X[xo + 1] + U[uo + 1];
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  PetscCall(VecRestoreArrayRead(loc, &U));
  if (is) {
    PetscCall(ISRestoreIndices(is, &pts));
    PetscCall(ISDestroy(&is));
  }
  PetscCall(DMRestoreLocalVector(s->dm, &loc));
  PetscMPIInt cnt = (PetscMPIInt)(3 * nl), *counts = NULL, *displ = NULL;
  PetscReal *all = NULL;
  if (!rank) PetscCall(PetscMalloc2(size, &counts, size, &displ));
  PetscCallMPI(MPI_Gather(&cnt, 1, MPI_INT, counts, 1, MPI_INT, 0, comm));
  PetscInt tot = 0;
  if (!rank) {
    for (PetscMPIInt q = 0; q < size; q++) displ[q] = (PetscMPIInt)tot, tot += counts[q];
    PetscCall(PetscMalloc1(tot + 1, &all));
  }
  PetscCallMPI(MPI_Gatherv(mine, cnt, MPIU_REAL, all, counts, displ, MPIU_REAL, 0, comm));
  PetscCall(PetscFree(mine));
  *n = 0, *r = *z = NULL;
  PetscReal ap = 0;
  if (!rank) {
    const PetscInt np = tot / 3;
    qsort(all, (size_t)np, 3 * sizeof(PetscReal), cmp3);
    PetscCall(PetscMalloc2(np + 1, r, np + 1, z));
    PetscInt k = 0;
    for (PetscInt i = 0; i < np; i++) {
      if (k && all[3 * i] - all[3 * (i - 1)] < 1e-9) continue; /* shared vertices */
      (*r)[k] = all[3 * i + 1] * s->L, (*z)[k] = all[3 * i + 2] * s->L;
      k++;
    }
    const PetscReal zedge = k ? (*z)[k - 1] : 0;
    for (PetscInt i = 0; i < k; i++) (*z)[i] -= zedge;
    ap = k ? (*z)[0] : 0;
    *n = k;
    PetscCall(PetscFree2(counts, displ));
    PetscCall(PetscFree(all));
  }
  PetscCallMPI(MPI_Bcast(&ap, 1, MPIU_REAL, 0, comm));
  *apex = ap;
  PetscFunctionReturn(0);
}
