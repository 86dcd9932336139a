/* Boundary-value functions and a load setter shared by the FE tests. */
#ifndef DEMORPH_FEM_TESTING_H
#define DEMORPH_FEM_TESTING_H
#include "demorph/model.h"

#include <math.h>
#include <petscdmplex.h>
#include <petscsnes.h>

static inline PetscErrorCode zero(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                                  PetscScalar *u, void *ctx)
{
  for (PetscInt c = 0; c < Nc; c++) u[c] = 0.0;
  return 0;
}

/* u = *(PetscReal *)ctx: an electrode at the current voltage */
static inline PetscErrorCode volt(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                                  PetscScalar *u, void *ctx)
{
  u[0] = *(PetscReal *)ctx;
  return 0;
}

static inline PetscErrorCode set_phi(void *ctx, PetscReal v)
{
  *(PetscReal *)ctx = v;
  return 0;
}
/* Homogeneous equibiaxial film of the kernels (P_rr = P_zz = 0, F = diag(l,
 * l3, l)) by Newton from the stretch l0 (the branch it starts on). */
static inline void equibiaxial_film(const dm_model *m, const dm_params *p, double phi, double l0,
                                    double *lam, double *lam3)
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

/* Displacement component comp of the solution u at the vertex nearest to the
 * point p (dim coordinates; boundary values included) and that vertex's
 * distance from p. */
static inline PetscErrorCode vertex_u_nearest(DM dm, Vec u, PetscInt dim, const PetscReal *p,
                                              PetscInt comp, double *val, double *dist)
{
  PetscSection sec, cs;
  DM cdm;
  Vec loc, X;
  const PetscScalar *U, *XX;
  PetscInt vs, ve;
  double best = INFINITY;
  PetscFunctionBeginUser;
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
  *val = NAN;
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt o, xo;
    double d = 0;
    PetscCall(PetscSectionGetOffset(cs, v, &xo));
    for (PetscInt k = 0; k < dim; k++) d += pow(XX[xo + k] - p[k], 2);
    if (d >= best) continue;
    best = d;
    PetscCall(PetscSectionGetFieldOffset(sec, v, 0, &o));
    *val = U[o + comp];
  }
  PetscCall(VecRestoreArrayRead(X, &XX));
  PetscCall(VecRestoreArrayRead(loc, &U));
  PetscCall(DMRestoreLocalVector(dm, &loc));
  *dist = sqrt(best);
  PetscFunctionReturn(0);
}

/* Displacement component comp of the solution u at the vertex (x, y)
 * (boundary values included); NAN when no vertex is there. */
static inline PetscErrorCode vertex_u(DM dm, Vec u, PetscReal x, PetscReal y, PetscInt comp,
                                      double *val)
{
  const PetscReal p[2] = {x, y};
  double d = INFINITY;
  PetscFunctionBeginUser;
  PetscCall(vertex_u_nearest(dm, u, 2, p, comp, val, &d));
  if (!(d <= 1e-9)) *val = NAN;
  PetscFunctionReturn(0);
}

/* The FE tests' solver on dm: Newton with MUMPS LU, plain Newton steps
 * (PHYSICS.md 4) when plain, else SNES's default line search; tolerances
 * atol, rtol, at most maxit iterations; *u the zero initial state. */
static inline PetscErrorCode fe_test_snes(DM dm, PetscBool plain, PetscReal atol, PetscReal rtol,
                                          PetscInt maxit, SNES *snes, Vec *u)
{
  KSP ksp;
  PC pc;
  PetscFunctionBeginUser;
  PetscCall(SNESCreate(PetscObjectComm((PetscObject)dm), snes));
  PetscCall(SNESSetDM(*snes, dm));
  PetscCall(SNESGetKSP(*snes, &ksp));
  PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCLU));
  PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  if (plain) {
    SNESLineSearch ls;
    PetscCall(SNESGetLineSearch(*snes, &ls));
    PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
  }
  PetscCall(SNESSetTolerances(*snes, atol, rtol, 0, maxit, 1000));
  PetscCall(SNESSetFromOptions(*snes));
  PetscCall(DMCreateGlobalVector(dm, u));
  PetscCall(VecSet(*u, 0));
  PetscFunctionReturn(0);
}

/* A free disk (R, Z) in [0, R] x [0, 1] with electrodes on both faces:
 * u_r = 0 on the axis, u_z = 0 and ground at Z = 0, *vtop at Z = 1. */
static inline PetscErrorCode free_disk_bcs(DM dm, PetscReal *vtop)
{
  DMLabel label;
  const PetscInt bottom = 1, top = 3, left = 4, cr = 0, cz = 1, cp = 0;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm, "Face Sets", &label));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "axis", label, 1, &left, 0, 1, &cr,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "bottom_uz", label, 1, &bottom, 0, 1, &cz,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "ground", label, 1, &bottom, 1, 1, &cp,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "hv", label, 1, &top, 1, 1, &cp,
                          (void (*)(void))volt, NULL, vtop, NULL));
  PetscFunctionReturn(0);
}
#endif
