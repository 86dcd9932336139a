/* The solver of a dm_sim: PETSc option defaults, the direct (MUMPS) and the
 * iterative (GMRES + GAMG) paths, the near-null space, and the MUMPS
 * workspace retry. */
#include "demorph/simulate.h"

#include "solve_internal.h"

#include <petscdmplex.h>
#include <string.h>

/* Solver defaults the user can override with -snes_* / -ksp_* / -pc_*: plain
 * Newton steps (the saddle point defeats backtracking on |F|^2, PHYSICS.md),
 * a direct solver that pivots (MUMPS), and an absolute floor so a converged
 * state is not refused for round-off. */
PetscErrorCode DemorphOptionsSetDefault(const char *name, const char *value)
{
  PetscBool set;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, name, &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, name, value));
  PetscFunctionReturn(0);
}

/* -solver iterative: GMRES preconditioned by smoothed-aggregation AMG
 * (GAMG) that knows the displacement's rigid-body modes (its near-null
 * space: the thin sheet's soft bending modes are close to them, and without
 * them aggregation coarsens those modes badly). With the coupled potential
 * the saddle point is split by fields: an upper Schur factorisation, GAMG on
 * the displacement block and on the potential's Schur complement (the
 * potential's own block as its preconditioner). The Krylov tolerance is
 * below the Newton tolerances, so Newton still converges quadratically up
 * to the floor. */
static PetscErrorCode rigid_body(DM dm, PetscInt origf, PetscInt f, MatNullSpace *nsp)
{
  return DMPlexCreateRigidBody(dm, f, nsp);
}

static PetscErrorCode sim_iterative(dm_sim *s)
{
  PetscObject ufe;
  MatNullSpace nns;
  PetscInt nf;
  DM sub;
  PetscFunctionBeginUser;
  PetscCall(DemorphOptionsSetDefault("-ksp_type", "gmres"));
  PetscCall(DemorphOptionsSetDefault("-ksp_gmres_restart", "200"));
  /* column-blocked 3D: GAMG's residual stalls for a while near 1e-8 (the
   * sheet's soft modes); Newton still converges in the direct solver's
   * iterations */
  PetscCall(DemorphOptionsSetDefault("-ksp_rtol", s->colbs > 0 ? "1e-8" : "1e-10"));
  /* the continuation's Newton steps solve only as accurately as each
   * iteration needs, between 1e-8 and this (newton_forcing in
   * src/solve/continuation.c): 2.5-3x fewer GMRES iterations, the same
   * Newton iterations and apex (docs/performance.md) */
  if (s->colbs > 0) PetscCall(DemorphOptionsSetDefault("-demorph_ksp_rtol_max", "1e-4"));
  PetscCall(DemorphOptionsSetDefault("-ksp_atol", "1e-14"));
  PetscCall(DemorphOptionsSetDefault("-ksp_max_it", "1000"));
  PetscCall(DMGetNumFields(s->dm, &nf));
  if (nf == 1) {
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-pc_type", &set));
    PetscCall(DemorphOptionsSetDefault("-pc_type", "gamg"));
    if (s->colbs > 0 && !set) {
      /* 3D: the matrix's blocks are the node columns through the thickness
       * (DemorphFEOrderColumns), so point-block Jacobi solves each column
       * exactly (the thin, flat elements' stiff coupling through the
       * thickness, which point smoothers cannot damp: stalled at 1e-3) and
       * aggregation sees the in-plane graph of the columns (not squared: it
       * already couples each column to its 24 Q2 neighbours). Four
       * smoothing steps and a small drop threshold halved the iterations
       * (docs/performance.md). */
      PetscCall(DemorphOptionsSetDefault("-mg_levels_pc_type", "pbjacobi"));
      PetscCall(DemorphOptionsSetDefault("-mg_levels_ksp_max_it", "4"));
      PetscCall(DemorphOptionsSetDefault("-pc_gamg_square_graph", "0"));
      PetscCall(DemorphOptionsSetDefault("-pc_gamg_threshold", "0.02"));
    }
    /* the aggregates and prolongators of the first Newton step serve the
     * later ones (only the Galerkin products are redone); with column
     * blocks they follow the deformed rigid-body modes of every Newton step
     * (current_modes: 8 % fewer GMRES iterations and CPU over the sweep) */
    if (!set)
      PetscCall(DemorphOptionsSetDefault("-pc_gamg_reuse_interpolation",
                                         s->colbs > 0 ? "false" : "true"));
  } else {
    PetscCall(DemorphOptionsSetDefault("-pc_type", "fieldsplit"));
    PetscCall(DemorphOptionsSetDefault("-pc_fieldsplit_type", "schur"));
    PetscCall(DemorphOptionsSetDefault("-pc_fieldsplit_schur_factorization_type", "upper"));
    PetscCall(DemorphOptionsSetDefault("-pc_fieldsplit_schur_precondition", "selfp"));
    PetscCall(DemorphOptionsSetDefault("-fieldsplit_0_ksp_type", "preonly"));
    PetscCall(DemorphOptionsSetDefault("-fieldsplit_0_pc_type", "gamg"));
    PetscCall(DemorphOptionsSetDefault("-fieldsplit_1_ksp_type", "preonly"));
    PetscCall(DemorphOptionsSetDefault("-fieldsplit_1_pc_type", "gamg"));
  }
  /* the whole matrix's near-null space (DMCreateMatrix attaches it: GAMG
   * without it coarsened blind and stalled at 1e-4), and the displacement
   * block's for the field split */
  PetscCall(DMSetNearNullSpaceConstructor(s->dm, 0, rigid_body));
  const PetscInt f0 = 0;
  PetscCall(DMCreateSubDM(s->dm, 1, &f0, NULL, &sub));
  PetscCall(DMPlexCreateRigidBody(sub, 0, &nns));
  PetscCall(DMGetField(s->dm, 0, NULL, &ufe));
  PetscCall(PetscObjectCompose(ufe, "nearnullspace", (PetscObject)nns));
  PetscCall(MatNullSpaceDestroy(&nns));
  PetscCall(DMDestroy(&sub));
  PetscFunctionReturn(0);
}

/* The near-null space of the tangent at the current state: translations
 * and the rotations about the deformed configuration x = X + u (at a cone
 * 30 degrees steep the reference rotations are far from the sheet's soft
 * modes, and GMRES took 230 iterations per Newton step instead of 90).
 * Called at the start of every Newton iteration (SNESSetUpdate), before
 * the Jacobian and the preconditioner are rebuilt. */
static PetscErrorCode node_x(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt nc,
                             PetscScalar *u, void *ctx)
{
  for (PetscInt d = 0; d < nc; d++) u[d] = x[d];
  return 0;
}

static PetscErrorCode current_modes(SNES snes, PetscInt step)
{
  DM dm;
  Vec X, U, xc;
  Mat J;
  MatNullSpace nns;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(SNESGetDM(snes, &dm));
  PetscCall(PetscObjectQuery((PetscObject)snes, "demorph_nodes", (PetscObject *)&X));
  if (!X) {
    PetscErrorCode (*f[1])(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar *,
                           void *) = {node_x};
    PetscCall(DMCreateGlobalVector(dm, &X));
    PetscCall(DMProjectFunction(dm, 0.0, f, NULL, INSERT_ALL_VALUES, X));
    PetscCall(PetscObjectCompose((PetscObject)snes, "demorph_nodes", (PetscObject)X));
    PetscCall(VecDestroy(&X));
    PetscCall(PetscObjectQuery((PetscObject)snes, "demorph_nodes", (PetscObject *)&X));
  }
  PetscCall(SNESGetSolution(snes, &U));
  PetscCall(VecGetLocalSize(U, &n));
  PetscCall(VecCreateMPI(PetscObjectComm((PetscObject)U), n, PETSC_DETERMINE, &xc));
  PetscCall(VecSetBlockSize(xc, 3));
  PetscCall(VecWAXPY(xc, 1.0, U, X));
  PetscCall(MatNullSpaceCreateRigidBody(xc, &nns));
  PetscCall(SNESGetJacobian(snes, &J, NULL, NULL, NULL));
  PetscCall(MatSetNearNullSpace(J, nns));
  PetscCall(MatNullSpaceDestroy(&nns));
  PetscCall(VecDestroy(&xc));
  PetscFunctionReturn(0);
}

/* After a failed linear solve with MUMPS: when its workspace was too small
 * (INFOG(1) = -8, -9: the analysis's estimate, relaxed by ICNTL(14) %, fell
 * short in the numerical phase) the relaxation is doubled, so that the
 * next factorisation (the continuation retries the step) gets the room.
 * The reception buffer (INFOG(1) = -20) is sized in the analysis, which
 * runs once per sweep, so a larger ICNTL(14) only helps from the start: the
 * run stops with that advice (doubling it three times did not help).
 * On 2 ranks the full disk with -petscpartitioner_type simple ran out at
 * the default 20 % in every factorisation (-9), as did the block low-rank
 * factorisation (-mat_mumps_icntl_35 2) with the default partition (-20),
 * and the run failed as if the sheet had no equilibrium
 * (docs/performance.md). */
static PetscErrorCode mumps_workspace(KSP ksp, Vec b, Vec x, void *ctx)
{
  PC pc;
  Mat F = NULL;
  MatSolverType st = NULL;
  PetscBool fact;
  PetscInt info = 0, relax;
  PetscFunctionBeginUser;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompareAny((PetscObject)pc, &fact, PCCHOLESKY, PCLU, ""));
  if (!fact) PetscFunctionReturn(0);
  PetscCall(PCFactorGetMatSolverType(pc, &st));
  if (!st || strcmp(st, MATSOLVERMUMPS)) PetscFunctionReturn(0);
  PetscCall(PCFactorGetMatrix(pc, &F));
  if (!F) PetscFunctionReturn(0);
  MatFactorError err = MAT_FACTOR_NOERROR;
  PetscCall(MatFactorGetError(F, &err));
  if (err == MAT_FACTOR_NOERROR) PetscFunctionReturn(0);
  PetscCall(MatMumpsGetInfog(F, 1, &info)); /* the same on every rank */
  if (info != -8 && info != -9 && info != -20) PetscFunctionReturn(0);
  PetscCall(MatMumpsGetIcntl(F, 14, &relax));
  PetscCheck(
      info != -20, PetscObjectComm((PetscObject)ksp), PETSC_ERR_MEM,
      "MUMPS reception buffer too small (INFOG(1) = -20) with -mat_mumps_icntl_14 %d: "
      "MUMPS sizes it in the analysis, so give a larger -mat_mumps_icntl_14 from the "
      "start (40 was enough in most runs of the block low-rank full disk on 2 ranks, 100 in all)",
      (int)relax);
  PetscCheck(relax < 160, PetscObjectComm((PetscObject)ksp), PETSC_ERR_MEM,
             "MUMPS workspace too small (INFOG(1) = %d) with -mat_mumps_icntl_14 %d", (int)info,
             (int)relax);
  PetscCall(MatMumpsSetIcntl(F, 14, 2 * PetscMax(relax, 10)));
  PetscCall(PetscInfo(ksp, "MUMPS INFOG(1) = %d: workspace relaxation ICNTL(14) %d -> %d %%\n",
                      (int)info, (int)relax, (int)(2 * PetscMax(relax, 10))));
  PetscFunctionReturn(0);
}

/* Solver defaults and the SNES, shared by 2D and 3D */
PetscErrorCode DemorphSimSolverSetUp(MPI_Comm comm, dm_sim *s)
{
  PetscFunctionBeginUser;
  PetscCall(DemorphOptionsSetDefault("-snes_linesearch_type", "basic"));
  if (!strcmp(s->mesh.solver, "iterative"))
    PetscCall(sim_iterative(s));
  else {
    PetscCall(DemorphOptionsSetDefault("-ksp_type", "preonly"));
    PetscCall(DemorphOptionsSetDefault("-pc_type",
                                       "cholesky")); /* LDL^T: half the flops, and the inertia */
    PetscCall(DemorphOptionsSetDefault("-pc_factor_mat_solver_type", "mumps"));
    /* no ScaLAPACK on the root front: MUMPS leaves the root's negative
     * pivots out of INFOG(12) when ScaLAPACK factors it (on 2 ranks a
     * coupled 3D state's inertia came out 5154 instead of 5316, flagging a
     * stable state unstable); the root is then a 1D-parallel front, no
     * slower on 2 ranks (docs/performance.md). No effect on one rank. */
    char pct[64] = "", st[64] = "";
    PetscCall(PetscOptionsGetString(NULL, NULL, "-pc_type", pct, sizeof pct, NULL));
    PetscCall(PetscOptionsGetString(NULL, NULL, "-pc_factor_mat_solver_type", st, sizeof st, NULL));
    if ((!strcmp(pct, "cholesky") || !strcmp(pct, "lu")) && !strcmp(st, "mumps"))
      PetscCall(DemorphOptionsSetDefault("-mat_mumps_icntl_13", "1"));
  }
  PetscCall(DemorphOptionsSetDefault("-snes_atol", "1e-9"));
  PetscCall(DemorphOptionsSetDefault("-snes_rtol", "1e-9"));
  PetscCall(DemorphOptionsSetDefault("-snes_stol", "1e-12"));
  PetscCall(DemorphOptionsSetDefault("-snes_max_it", "25"));
  PetscCall(SNESCreate(comm, &s->snes));
  PetscCall(SNESSetDM(s->snes, s->dm));
  PetscCall(SNESSetFromOptions(s->snes));
  {
    /* read by the continuation's solves (src/solve/continuation.c), after
     * the check for unknown options */
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-demorph_ksp_rtol_max", &set));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-demorph_predictor_rtol", &set));
  }
  if (s->colbs > 0) {
    /* the Jacobian with the node columns as its blocks */
    Mat J;
    MatNullSpace nns;
    PetscSection gs;
    PetscInt nloc;
    PetscCall(DMGetGlobalSection(s->dm, &gs));
    PetscCall(PetscSectionGetConstrainedStorageSize(gs, &nloc));
    PetscCall(MatCreate(comm, &J));
    PetscCall(MatSetSizes(J, nloc, nloc, PETSC_DETERMINE, PETSC_DETERMINE));
    PetscCall(MatSetBlockSize(J, s->colbs));
    PetscCall(MatSetType(J, MATAIJ));
    PetscCall(MatSetOptionsPrefix(J, "demorph_"));
    PetscCall(MatSetFromOptions(J));
    PetscCall(DMPlexCreateRigidBody(s->dm, 0, &nns));
    PetscCall(MatSetNearNullSpace(J, nns));
    PetscCall(MatNullSpaceDestroy(&nns));
    PetscCall(SNESSetJacobian(s->snes, J, J, NULL, NULL));
    PetscCall(MatDestroy(&J));
    PetscBool cur = PETSC_TRUE;
    PetscCall(PetscOptionsGetBool(NULL, NULL, "-demorph_current_modes", &cur, NULL));
    if (cur) PetscCall(SNESSetUpdate(s->snes, current_modes));
  }
  {
    KSP ksp;
    PetscCall(SNESGetKSP(s->snes, &ksp));
    PetscCall(KSPSetPostSolve(ksp, mumps_workspace, NULL));
  }
  PetscCall(DMCreateGlobalVector(s->dm, &s->u));
  PetscCall(PetscObjectSetName((PetscObject)s->u, "solution"));
  PetscCall(VecSet(s->u, 0.0));
  PetscCall(VecGetSize(s->u, &s->ndofs));
  PetscFunctionReturn(0);
}
