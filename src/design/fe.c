/* FE objective of the inverse design, its adjoint gradient and the TAO
 * refinement, on the axisymmetric coupled solver (simulate.h). On any
 * number of ranks: each sums the top-face vertices it owns, the sums are
 * reduced, and TAO's few parameters live on rank 0. */
#include "demorph/design.h"
#include "demorph/solve.h"

#include <math.h>
#include <petscdmplex.h>
#include <petsctao.h>
#include <stdlib.h>
#include <string.h>

static int cmp_d(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* rows of (R, Z, offset): by R */
static int cmp_row(const void *a, const void *b)
{
  return cmp_d(a, b);
}

PetscErrorCode DemorphDesignFECreate(const dm_actuator *a, const dm_meshopts *mo,
                                     const dm_target *t, int np, const int *chan, int steps,
                                     dm_design_fe *fe)
{
  MPI_Comm comm = PETSC_COMM_WORLD;
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMemzero(fe, sizeof *fe));
  {
    /* a bad solver option fails here: free what was built */
    const PetscErrorCode ierr = DemorphSimCreate(comm, a, mo, &fe->sim);
    if (ierr) {
      (void)DemorphSimDestroy(&fe->sim);
      PetscCall(ierr);
    }
  }
  fe->t = t, fe->np = np, fe->sigma = 0, fe->steps = steps > 0 ? steps : 30;
  fe->pscale = a->voltage_max > 0 ? a->voltage_max : 1.0;
  fe->best_J = PETSC_INFINITY;
  for (int j = 0; j < np; j++) fe->chan[j] = chan[j];
  /* the top-face vertices this rank owns, by reference radius, with their
   * local u offsets: every vertex counts once over the ranks */
  DM dm = fe->sim.dm, cdm;
  DMLabel top;
  PetscSection ls, gs, cs;
  Vec coords;
  const PetscScalar *X;
  PetscInt vs, ve, n = 0;
  PetscCall(DMGetLabel(dm, "top", &top));
  PetscCall(DMGetLocalSection(dm, &ls));
  PetscCall(DMGetGlobalSection(dm, &gs));
  PetscCall(DMGetCoordinateDM(dm, &cdm));
  PetscCall(DMGetLocalSection(cdm, &cs));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
  double *rows;
  PetscCall(PetscMalloc1(3 * (ve - vs) + 3, &rows));
  PetscCall(VecGetArrayRead(coords, &X));
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt val, off, xo, goff;
    PetscCall(DMLabelGetValue(top, v, &val));
    if (val != 1) continue;
    PetscCall(PetscSectionGetOffset(gs, v, &goff));
    if (goff < 0) continue; /* a ghost: another rank owns it */
    PetscCall(PetscSectionGetFieldOffset(ls, v, 0, &off));
    PetscCall(PetscSectionGetOffset(cs, v, &xo));
    rows[3 * n] = X[xo], rows[3 * n + 1] = X[xo + 1], rows[3 * n + 2] = (double)off;
    n++;
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  qsort(rows, (size_t)n, 3 * sizeof(double), cmp_row);
  /* every rank's reference radii: the trapezoid weights need the neighbours
   * along the whole top face, and the rim vertex its owner */
  PetscMPIInt nloc = (PetscMPIInt)n, *cnt, *dsp;
  PetscCall(PetscMalloc2(size, &cnt, size + 1, &dsp));
  PetscCallMPI(MPI_Allgather(&nloc, 1, MPI_INT, cnt, 1, MPI_INT, comm));
  dsp[0] = 0;
  for (PetscMPIInt k = 0; k < size; k++) dsp[k + 1] = dsp[k] + cnt[k];
  const PetscInt nall = dsp[size];
  double *mine, *all;
  PetscCall(PetscMalloc2(n + 1, &mine, nall + 1, &all));
  for (PetscInt i = 0; i < n; i++) mine[i] = rows[3 * i];
  PetscCallMPI(MPI_Allgatherv(mine, nloc, MPI_DOUBLE, all, cnt, dsp, MPI_DOUBLE, comm));
  qsort(all, (size_t)nall, sizeof(double), cmp_d);
  PetscCall(PetscMalloc4(n + 1, &fe->voff, n + 1, &fe->R, n + 1, &fe->Z, n + 1, &fe->w));
  const double L = fe->sim.L;
  fe->own_last = -1;
  for (PetscInt i = 0; i < n; i++) {
    const double *k = bsearch(&rows[3 * i], all, (size_t)nall, sizeof(double), cmp_d);
    PetscCheck(k, comm, PETSC_ERR_PLIB, "top vertex lost in the gather");
    const PetscInt g = k - all;
    /* a vertex at the radius of its predecessor (none on a conforming
     * section) would count twice: no weight */
    const int dup = g && all[g] - all[g - 1] < 1e-12;
    fe->R[i] = rows[3 * i] * L, fe->Z[i] = rows[3 * i + 1] * L;
    fe->voff[i] = (int)rows[3 * i + 2];
    fe->w[i] =
        dup ? 0.0 : 0.5 * L * ((g + 1 < nall ? all[g + 1] : all[g]) - (g ? all[g - 1] : all[g]));
    if (g == nall - 1) fe->own_last = (int)i;
  }
  fe->nv = (int)n;
  PetscCall(PetscFree2(mine, all));
  PetscCall(PetscFree2(cnt, dsp));
  PetscCall(PetscFree(rows));
  PetscCall(VecDuplicate(fe->sim.u, &fe->lam));
  PetscCall(VecDuplicate(fe->sim.u, &fe->rhs));
  PetscCall(VecDuplicate(fe->sim.u, &fe->r1));
  PetscCall(VecDuplicate(fe->sim.u, &fe->r2));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEDestroy(dm_design_fe *fe)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&fe->lam));
  PetscCall(VecDestroy(&fe->rhs));
  PetscCall(VecDestroy(&fe->r1));
  PetscCall(VecDestroy(&fe->r2));
  PetscCall(PetscFree4(fe->voff, fe->R, fe->Z, fe->w));
  PetscCall(DemorphSimDestroy(&fe->sim));
  PetscFunctionReturn(0);
}

/* channel potentials from parameters: a blend (1 - t) p0 + t p1 */
typedef struct {
  dm_design_fe *fe;
  const double *p0, *p1;
  PetscInt its;
} blend_ctx;

static PetscErrorCode blend_load(void *ctx, PetscReal t)
{
  blend_ctx *b = ctx;
  dm_design_fe *fe = b->fe;
  for (int j = 0; j < fe->np; j++)
    fe->sim.chat[fe->chan[j]] = ((1 - t) * (b->p0 ? b->p0[j] : 0.0) + t * b->p1[j]) / fe->sim.V0;
  return 0;
}

static PetscErrorCode blend_accept(void *ctx, PetscReal t, PetscInt its, Vec u)
{
  ((blend_ctx *)ctx)->its += its;
  return 0;
}

/* March the blend from t = 0 to 1 with the continuation (cutbacks, damping). */
static PetscErrorCode blend_solve(dm_design_fe *fe, const double *p0, const double *p1,
                                  PetscReal step, PetscBool *ok)
{
  dm_continuation c;
  blend_ctx b = {fe, p0, p1, 0};
  PetscReal reached;
  PetscFunctionBeginUser;
  dm_continuation_defaults(&c, step);
  c.min_step = step / 4096;
  PetscCall(DemorphContinuationRun(fe->sim.snes, fe->sim.u, &c, 0.0, 1.0, 0, NULL, blend_load,
                                   blend_accept, &b, &reached, ok));
  fe->nnewton += (int)b.its;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFESolve(dm_design_fe *fe, const double *p, PetscBool *ok)
{
  const double t0 = MPI_Wtime();
  Vec save;
  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  PetscCall(VecDuplicate(fe->sim.u, &save));
  PetscCall(VecCopy(fe->sim.u, save));
  const blend_ctx one = {fe, NULL, p, 0};
  if (fe->sigma != 0) {
    /* from the state held: Newton, else the homotopy between the parameters */
    SNESConvergedReason reason;
    PetscInt its;
    PetscCall(blend_load((void *)&one, 1.0));
    PetscCall(SNESSolve(fe->sim.snes, NULL, fe->sim.u));
    PetscCall(SNESGetConvergedReason(fe->sim.snes, &reason));
    PetscCall(SNESGetIterationNumber(fe->sim.snes, &its));
    fe->nnewton += (int)its;
    *ok = reason > 0;
    int moved = 0;
    for (int j = 0; j < fe->np; j++) moved |= p[j] != fe->p[j];
    if (!*ok && moved) {
      PetscCall(VecCopy(save, fe->sim.u));
      PetscCall(blend_solve(fe, fe->p, p, 0.25, ok));
    }
  }
  if (!*ok) { /* a ramp from the flat sheet */
    PetscCall(VecSet(fe->sim.u, 0.0));
    PetscCall(blend_solve(fe, NULL, p, 1.0 / fe->steps, ok));
  }
  fe->nsolves++;
  if (*ok) {
    for (int j = 0; j < fe->np; j++) fe->p[j] = p[j];
    if (fe->sigma == 0) {
      /* heights in the direction the sheet bends: fixed at the first state */
      PetscInt side;
      PetscCall(DemorphSimBendSign(&fe->sim, &side));
      fe->sigma = (double)side;
    }
  } else {
    PetscCall(VecCopy(save, fe->sim.u));
    PetscCall(blend_load((void *)&(blend_ctx){fe, NULL, fe->p, 0}, 1.0));
  }
  PetscCall(VecDestroy(&save));
  fe->t_solve += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEObjective(dm_design_fe *fe, double *J, double *grad)
{
  DM dm = fe->sim.dm;
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  Vec loc, gl;
  const PetscScalar *U;
  PetscScalar *G;
  const double L = fe->sim.L, H = fe->t->height, s = fe->sigma ? fe->sigma : 1.0;
  const int nv = fe->nv, last = fe->own_last;
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  /* constrained displacements are zero (axis, supports): the zeroed local
   * vector keeps them so */
  PetscCall(DMGetLocalVector(dm, &loc));
  PetscCall(VecSet(loc, 0.0));
  PetscCall(DMGlobalToLocal(dm, fe->sim.u, INSERT_VALUES, loc));
  PetscCall(VecGetArrayRead(loc, &U));
  double *e, *dt;
  PetscCall(PetscMalloc2(nv + 1, &e, nv + 1, &dt));
  /* the rim's height, from the rank that owns the rim vertex */
  double zN = last >= 0 ? fe->Z[last] + L * U[fe->voff[last] + 1] : 0.0;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &zN, 1, MPI_DOUBLE, MPI_SUM, comm));
  double sums[3] = {0, 0, 0}, emax = 0; /* weight, weighted e^2, weighted e */
  for (int i = 0; i < nv; i++) {
    const double r = fe->R[i] + L * U[fe->voff[i]], z = fe->Z[i] + L * U[fe->voff[i] + 1];
    e[i] = s * (z - zN) - dm_target_eval(fe->t, r, &dt[i]);
    sums[0] += fe->w[i], sums[1] += fe->w[i] * e[i] * e[i], sums[2] += fe->w[i] * e[i];
    emax = fmax(emax, fabs(e[i]));
  }
  PetscCall(VecRestoreArrayRead(loc, &U));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums, 3, MPI_DOUBLE, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &emax, 1, MPI_DOUBLE, MPI_MAX, comm));
  const double W = sums[0];
  fe->rms = sqrt(sums[1] / W), fe->maxerr = emax;
  *J = sums[1] / (W * H * H);
  if (!grad) {
    PetscCall(PetscFree2(e, dt));
    PetscCall(DMRestoreLocalVector(dm, &loc));
    PetscFunctionReturn(0);
  }
  /* dJ/du at the owned top vertices (nondimensional u); the rim height
   * enters every error, so its owner takes the sum of those terms */
  PetscCall(VecSet(loc, 0.0));
  PetscCall(VecGetArray(loc, &G));
  const double c = 2.0 * L / (W * H * H);
  for (int i = 0; i < nv; i++) {
    G[fe->voff[i]] += -c * fe->w[i] * e[i] * dt[i];
    G[fe->voff[i] + 1] += c * s * fe->w[i] * e[i];
  }
  if (last >= 0) G[fe->voff[last] + 1] -= c * s * sums[2];
  PetscCall(VecRestoreArray(loc, &G));
  PetscCall(PetscFree2(e, dt));
  gl = fe->rhs;
  PetscCall(VecSet(gl, 0.0));
  /* ghost entries are zero: adding leaves each owned entry as it is */
  PetscCall(DMLocalToGlobal(dm, loc, ADD_VALUES, gl));
  PetscCall(DMRestoreLocalVector(dm, &loc));
  /* adjoint: the tangent is symmetric, so K^T = K (the same factorisation) */
  PetscCall(DemorphDesignFEAdjointGradient(fe, gl, PETSC_FALSE, grad));
  fe->ngrad++;
  fe->t_grad += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

typedef struct {
  dm_design_fe *fe;
  int evals;
  double hist[DM_DESIGN_STALL_ITS + 1]; /* sqrt(J) of the last iterates, newest last */
  int nhist;
} tao_ctx;

/* TAO's own tests, then the stagnation of RMS / H = sqrt(J): below the
 * model's accuracy further iterations only move the error in digits the
 * mesh does not resolve (docs/design.md) */
static PetscErrorCode tao_converged(Tao tao, void *ctx)
{
  tao_ctx *tc = ctx;
  dm_design_fe *fe = tc->fe;
  TaoConvergedReason reason;
  PetscReal f;
  PetscFunctionBeginUser;
  PetscCall(TaoDefaultConvergenceTest(tao, NULL));
  PetscCall(TaoGetConvergedReason(tao, &reason));
  if (reason != TAO_CONTINUE_ITERATING || !(fe->stall_tol > 0)) PetscFunctionReturn(0);
  PetscCall(TaoGetSolutionStatus(tao, NULL, &f, NULL, NULL, NULL, NULL));
  const int n = DM_DESIGN_STALL_ITS + 1;
  if (tc->nhist == n) memmove(tc->hist, tc->hist + 1, sizeof(double) * (n - 1)), tc->nhist--;
  tc->hist[tc->nhist++] = PetscSqrtReal(PetscMax(f, 0));
  if (tc->nhist == n && tc->hist[0] - tc->hist[n - 1] < DM_DESIGN_STALL_ITS * fe->stall_tol) {
    fe->stalled = 1;
    PetscCall(TaoSetConvergedReason(tao, TAO_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEAdjointGradient(dm_design_fe *fe, Vec dJdu, PetscBool transpose,
                                              double *grad)
{
  Mat A, P;
  KSP ksp;
  PetscFunctionBeginUser;
  PetscCall(SNESGetJacobian(fe->sim.snes, &A, &P, NULL, NULL));
  PetscCall(SNESComputeJacobian(fe->sim.snes, fe->sim.u, A, P));
  PetscCall(SNESGetKSP(fe->sim.snes, &ksp));
  PetscCall(KSPSetOperators(ksp, A, P));
  if (transpose)
    PetscCall(KSPSolveTranspose(ksp, dJdu, fe->lam));
  else
    PetscCall(KSPSolve(ksp, dJdu, fe->lam));
  /* dR/dp_j: the residual is quadratic in the channel potentials (ideal
   * dielectric enthalpy), so the central difference is exact */
  for (int j = 0; j < fe->np; j++) {
    PetscReal *ch = &fe->sim.chat[fe->chan[j]], keep = *ch, dot;
    const PetscReal h = 0.25 * PetscMax(PetscAbsReal(keep), 0.1);
    *ch = keep + h;
    PetscCall(SNESComputeFunction(fe->sim.snes, fe->sim.u, fe->r1));
    *ch = keep - h;
    PetscCall(SNESComputeFunction(fe->sim.snes, fe->sim.u, fe->r2));
    *ch = keep;
    PetscCall(VecAXPY(fe->r1, -1.0, fe->r2));
    PetscCall(VecDot(fe->lam, fe->r1, &dot));
    grad[j] = -dot / (2 * h) / fe->sim.V0;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEParams(dm_design_fe *fe, Vec x, double *p)
{
  const PetscScalar *X;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(x, &n));
  PetscCall(VecGetArrayRead(x, &X));
  for (PetscInt j = 0; j < n; j++) p[j] = X[j] * fe->pscale;
  PetscCall(VecRestoreArrayRead(x, &X));
  PetscCallMPI(MPI_Bcast(p, fe->np, MPI_DOUBLE, 0, PetscObjectComm((PetscObject)x)));
  PetscFunctionReturn(0);
}

static PetscErrorCode tao_fg(Tao tao, Vec x, PetscReal *f, Vec g, void *ctx)
{
  tao_ctx *tc = ctx;
  dm_design_fe *fe = tc->fe;
  PetscScalar *Gv;
  PetscInt n;
  double p[DM_LIST_MAX], grad[DM_LIST_MAX], J;
  PetscBool ok;
  PetscFunctionBeginUser;
  PetscCall(DemorphDesignFEParams(fe, x, p));
  PetscCall(DemorphDesignFESolve(fe, p, &ok));
  if (!ok) {
    /* no equilibrium there: a large value makes the line search step back */
    *f = 1e6;
    for (int j = 0; j < fe->np; j++) grad[j] = 0;
  } else {
    PetscCall(DemorphDesignFEObjective(fe, &J, grad));
    *f = J;
    if (J < fe->best_J) {
      /* the best FE-evaluated design so far: what a stopped run reports */
      fe->best_J = J, fe->best_rms = fe->rms, fe->best_max = fe->maxerr;
      for (int j = 0; j < fe->np; j++) fe->best_p[j] = p[j];
    }
  }
  PetscCall(VecGetLocalSize(g, &n));
  PetscCall(VecGetArray(g, &Gv));
  for (PetscInt j = 0; j < n; j++) Gv[j] = grad[j] * fe->pscale;
  PetscCall(VecRestoreArray(g, &Gv));
  tc->evals++;
  if (fe->progress)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "  refine eval %3d: RMS %.4f mm (%.2f %% of H), max %.4f mm%s  %.1f s\n",
                          tc->evals, 1e3 * fe->rms, 100 * fe->rms / fe->t->height, 1e3 * fe->maxerr,
                          ok ? "" : " (no equilibrium)", MPI_Wtime() - fe->t0));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEOptimise(dm_design_fe *fe, double *p0, const double *lo,
                                       const double *hi, int max_it, PetscBool *ok)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fe->sim.dm);
  PetscMPIInt rank;
  Tao tao;
  Vec x, xl, xu;
  PetscScalar *X, *XL, *XU;
  tao_ctx tc = {fe, 0, {0}, 0};
  TaoConvergedReason reason;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const PetscInt nl = rank ? 0 : fe->np;
  PetscCall(VecCreateMPI(comm, nl, fe->np, &x));
  PetscCall(VecDuplicate(x, &xl));
  PetscCall(VecDuplicate(x, &xu));
  PetscCall(VecGetArray(x, &X));
  PetscCall(VecGetArray(xl, &XL));
  PetscCall(VecGetArray(xu, &XU));
  for (PetscInt j = 0; j < nl; j++) {
    XL[j] = lo[j] / fe->pscale, XU[j] = hi[j] / fe->pscale;
    X[j] = PetscMin(PetscMax(p0[j] / fe->pscale, XL[j]), XU[j]);
  }
  PetscCall(VecRestoreArray(x, &X));
  PetscCall(VecRestoreArray(xl, &XL));
  PetscCall(VecRestoreArray(xu, &XU));
  /* the state held is the start: it counts as the best so far */
  fe->best_J = PETSC_INFINITY;
  if (fe->sigma != 0) {
    double J;
    PetscCall(DemorphDesignFEObjective(fe, &J, NULL));
    fe->best_J = J, fe->best_rms = fe->rms, fe->best_max = fe->maxerr;
    for (int j = 0; j < fe->np; j++) fe->best_p[j] = fe->p[j];
  }
  PetscCall(TaoCreate(comm, &tao));
  PetscCall(TaoSetType(tao, TAOBLMVM));
  PetscCall(TaoSetSolution(tao, x));
  PetscCall(TaoSetVariableBounds(tao, xl, xu));
  PetscCall(TaoSetObjectiveAndGradient(tao, NULL, tao_fg, &tc));
  /* J = (RMS/H)^2: stop when the projected gradient fell by 1e4 (the
   * stagnation of the RMS beyond that is below the solver's accuracy) */
  PetscCall(TaoSetTolerances(tao, 1e-12, 0.0, 1e-4));
  PetscCall(TaoSetMaximumIterations(tao, max_it));
  PetscCall(TaoSetMaximumFunctionEvaluations(tao, 3 * max_it + 10));
  PetscCall(TaoSetConvergenceTest(tao, tao_converged, &tc));
  fe->stalled = 0;
  PetscCall(TaoSetFromOptions(tao));
  PetscCall(TaoSolve(tao));
  PetscCall(TaoGetConvergedReason(tao, &reason));
  fe->tao_reason = (int)reason;
  /* -design_max_it reached is a stop, not convergence (exit 3, the reason in
   * summary.txt: it ran to 11.9 % RMS with status complete); a failed line
   * search is the stagnation at the solver's accuracy */
  *ok = reason > 0 || reason == TAO_DIVERGED_LS_FAILURE;
  /* the best point evaluated (TAO's own, unless its line search ended on a
   * worse one); the FE state goes back there */
  double p[DM_LIST_MAX];
  PetscCall(DemorphDesignFEParams(fe, x, p));
  if (fe->best_J < PETSC_INFINITY)
    for (int j = 0; j < fe->np; j++) p[j] = fe->best_p[j];
  PetscBool sok;
  PetscCall(DemorphDesignFESolve(fe, p, &sok));
  if (sok)
    for (int j = 0; j < fe->np; j++) p0[j] = p[j];
  *ok = *ok && sok;
  PetscCall(TaoDestroy(&tao));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&xl));
  PetscCall(VecDestroy(&xu));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesignFEProfile(dm_design_fe *fe, PetscInt *n, PetscReal **r, PetscReal **z)
{
  PetscReal apex;
  PetscFunctionBeginUser;
  /* already heights in the direction the sheet bends, as the objective's */
  PetscCall(DemorphSimTopSurface(&fe->sim, n, r, z, &apex));
  PetscFunctionReturn(0);
}
