/* FE objective of the inverse design, its adjoint gradient and the TAO
 * refinement, on the axisymmetric coupled solver (simulate.h). Serial: the
 * top-surface objective reads the vertices of one process. */
#include "demorph/design.h"
#include "demorph/solve.h"

#include <math.h>
#include <petscdmplex.h>
#include <petsctao.h>
#include <stdlib.h>
#include <string.h>

static int cmp_row(const void *a, const void *b)
{
  const double x = ((const double *)a)[0], y = ((const double *)b)[0];
  return (x > y) - (x < y);
}

PetscErrorCode DemorphDesignFECreate(const dm_actuator *a, const dm_meshopts *mo,
                                     const dm_target *t, int np, const int *chan, int steps,
                                     dm_design_fe *fe)
{
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCheck(size == 1, PETSC_COMM_WORLD, PETSC_ERR_SUP, "the design runs on one process");
  PetscCall(PetscMemzero(fe, sizeof *fe));
  PetscCall(DemorphSimCreate(PETSC_COMM_WORLD, a, mo, &fe->sim));
  fe->t = t, fe->np = np, fe->sigma = 0, fe->steps = steps > 0 ? steps : 30;
  fe->pscale = a->voltage_max > 0 ? a->voltage_max : 1.0;
  for (int j = 0; j < np; j++) fe->chan[j] = chan[j];
  /* the top-face vertices, by reference radius, with their u offsets */
  DM dm = fe->sim.dm, cdm;
  DMLabel top;
  PetscSection ls, cs;
  Vec coords;
  const PetscScalar *X;
  PetscInt vs, ve, n = 0;
  PetscCall(DMGetLabel(dm, "top", &top));
  PetscCall(DMGetLocalSection(dm, &ls));
  PetscCall(DMGetCoordinateDM(dm, &cdm));
  PetscCall(DMGetLocalSection(cdm, &cs));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
  double *rows;
  PetscCall(PetscMalloc1(3 * (ve - vs) + 3, &rows));
  PetscCall(VecGetArrayRead(coords, &X));
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt val, off, xo;
    PetscCall(DMLabelGetValue(top, v, &val));
    if (val != 1) continue;
    PetscCall(PetscSectionGetFieldOffset(ls, v, 0, &off));
    PetscCall(PetscSectionGetOffset(cs, v, &xo));
    rows[3 * n] = X[xo], rows[3 * n + 1] = X[xo + 1], rows[3 * n + 2] = (double)off;
    n++;
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  qsort(rows, (size_t)n, 3 * sizeof(double), cmp_row);
  PetscCall(PetscMalloc4(n + 1, &fe->voff, n + 1, &fe->R, n + 1, &fe->Z, n + 1, &fe->w));
  const double L = fe->sim.L;
  for (PetscInt i = 0; i < n; i++) {
    if (fe->nv && rows[3 * i] * L - fe->R[fe->nv - 1] < 1e-12 * L) continue;
    fe->R[fe->nv] = rows[3 * i] * L, fe->Z[fe->nv] = rows[3 * i + 1] * L;
    fe->voff[fe->nv++] = (int)rows[3 * i + 2];
  }
  PetscCall(PetscFree(rows));
  for (int i = 0; i < fe->nv; i++)
    fe->w[i] = 0.5 * ((i + 1 < fe->nv ? fe->R[i + 1] : fe->R[i]) - (i ? fe->R[i - 1] : fe->R[i]));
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
      PetscInt n;
      PetscReal *r, *z, apex;
      PetscCall(DemorphSimTopSurface(&fe->sim, &n, &r, &z, &apex));
      PetscCall(PetscFree2(r, z));
      fe->sigma = apex < 0 ? -1.0 : 1.0;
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
  Vec loc, gl;
  const PetscScalar *U;
  PetscScalar *G;
  const double L = fe->sim.L, H = fe->t->height, s = fe->sigma ? fe->sigma : 1.0;
  const int nv = fe->nv, last = nv - 1;
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  /* constrained displacements are zero (axis, supports): the zeroed local
   * vector keeps them so */
  PetscCall(DMGetLocalVector(dm, &loc));
  PetscCall(VecSet(loc, 0.0));
  PetscCall(DMGlobalToLocal(dm, fe->sim.u, INSERT_VALUES, loc));
  PetscCall(VecGetArrayRead(loc, &U));
  double W = 0, sum = 0, emax = 0;
  double *e, *dt;
  PetscCall(PetscMalloc2(nv, &e, nv, &dt));
  const double zN = fe->Z[last] + L * U[fe->voff[last] + 1];
  for (int i = 0; i < nv; i++) {
    const double r = fe->R[i] + L * U[fe->voff[i]], z = fe->Z[i] + L * U[fe->voff[i] + 1];
    e[i] = s * (z - zN) - dm_target_eval(fe->t, r, &dt[i]);
    W += fe->w[i], sum += fe->w[i] * e[i] * e[i], emax = fmax(emax, fabs(e[i]));
  }
  PetscCall(VecRestoreArrayRead(loc, &U));
  fe->rms = sqrt(sum / W), fe->maxerr = emax;
  *J = sum / (W * H * H);
  if (!grad) {
    PetscCall(PetscFree2(e, dt));
    PetscCall(DMRestoreLocalVector(dm, &loc));
    PetscFunctionReturn(0);
  }
  /* dJ/du at the top vertices (nondimensional u) */
  PetscCall(VecSet(loc, 0.0));
  PetscCall(VecGetArray(loc, &G));
  const double c = 2.0 * L / (W * H * H);
  for (int i = 0; i < nv; i++) {
    G[fe->voff[i]] += -c * fe->w[i] * e[i] * dt[i];
    G[fe->voff[i] + 1] += c * s * fe->w[i] * e[i];
    G[fe->voff[last] + 1] -= c * s * fe->w[i] * e[i];
  }
  PetscCall(VecRestoreArray(loc, &G));
  PetscCall(PetscFree2(e, dt));
  gl = fe->rhs;
  PetscCall(VecSet(gl, 0.0));
  PetscCall(DMLocalToGlobal(dm, loc, INSERT_VALUES, gl));
  PetscCall(DMRestoreLocalVector(dm, &loc));
  /* adjoint: K lambda = dJ/du with the tangent at the solution (symmetric,
   * so K^T = K: the same factorisation serves) */
  Mat A, P;
  KSP ksp;
  PetscCall(SNESGetJacobian(fe->sim.snes, &A, &P, NULL, NULL));
  PetscCall(SNESComputeJacobian(fe->sim.snes, fe->sim.u, A, P));
  PetscCall(SNESGetKSP(fe->sim.snes, &ksp));
  PetscCall(KSPSetOperators(ksp, A, P));
  PetscCall(KSPSolve(ksp, gl, fe->lam));
  /* dR/dp_j: the residual is quadratic in the boundary potentials (ideal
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
  fe->ngrad++;
  fe->t_grad += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

typedef struct {
  dm_design_fe *fe;
  int evals;
} tao_ctx;

static PetscErrorCode tao_fg(Tao tao, Vec x, PetscReal *f, Vec g, void *ctx)
{
  tao_ctx *tc = ctx;
  dm_design_fe *fe = tc->fe;
  const PetscScalar *X;
  PetscScalar *Gv;
  double p[DM_LIST_MAX], grad[DM_LIST_MAX], J;
  PetscBool ok;
  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(x, &X));
  for (int j = 0; j < fe->np; j++) p[j] = X[j] * fe->pscale;
  PetscCall(VecRestoreArrayRead(x, &X));
  PetscCall(DemorphDesignFESolve(fe, p, &ok));
  PetscCall(VecGetArray(g, &Gv));
  if (!ok) {
    /* no equilibrium there: a large value makes the line search step back */
    *f = 1e6;
    for (int j = 0; j < fe->np; j++) Gv[j] = 0;
  } else {
    PetscCall(DemorphDesignFEObjective(fe, &J, grad));
    *f = J;
    for (int j = 0; j < fe->np; j++) Gv[j] = grad[j] * fe->pscale;
  }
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
  Tao tao;
  Vec x, xl, xu;
  PetscScalar *X, *XL, *XU;
  tao_ctx tc = {fe, 0};
  TaoConvergedReason reason;
  PetscFunctionBeginUser;
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, fe->np, &x));
  PetscCall(VecDuplicate(x, &xl));
  PetscCall(VecDuplicate(x, &xu));
  PetscCall(VecGetArray(x, &X));
  PetscCall(VecGetArray(xl, &XL));
  PetscCall(VecGetArray(xu, &XU));
  for (int j = 0; j < fe->np; j++) {
    XL[j] = lo[j] / fe->pscale, XU[j] = hi[j] / fe->pscale;
    X[j] = PetscMin(PetscMax(p0[j] / fe->pscale, XL[j]), XU[j]);
  }
  PetscCall(VecRestoreArray(x, &X));
  PetscCall(VecRestoreArray(xl, &XL));
  PetscCall(VecRestoreArray(xu, &XU));
  PetscCall(TaoCreate(PETSC_COMM_SELF, &tao));
  PetscCall(TaoSetType(tao, TAOBLMVM));
  PetscCall(TaoSetSolution(tao, x));
  PetscCall(TaoSetVariableBounds(tao, xl, xu));
  PetscCall(TaoSetObjectiveAndGradient(tao, NULL, tao_fg, &tc));
  /* J = (RMS/H)^2: stop when the projected gradient fell by 1e4 (the
   * stagnation of the RMS beyond that is below the solver's accuracy) */
  PetscCall(TaoSetTolerances(tao, 1e-12, 0.0, 1e-4));
  PetscCall(TaoSetMaximumIterations(tao, max_it));
  PetscCall(TaoSetMaximumFunctionEvaluations(tao, 3 * max_it + 10));
  PetscCall(TaoSetFromOptions(tao));
  PetscCall(TaoSolve(tao));
  PetscCall(TaoGetConvergedReason(tao, &reason));
  *ok = reason > 0 || reason == TAO_DIVERGED_MAXITS || reason == TAO_DIVERGED_LS_FAILURE;
  /* the best point TAO holds; the FE state goes back there */
  PetscCall(VecGetArray(x, &X));
  double p[DM_LIST_MAX];
  for (int j = 0; j < fe->np; j++) p[j] = X[j] * fe->pscale;
  PetscCall(VecRestoreArray(x, &X));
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
  PetscCall(DemorphSimTopSurface(&fe->sim, n, r, z, &apex));
  for (PetscInt i = 0; i < *n; i++) (*z)[i] *= fe->sigma ? fe->sigma : 1.0;
  PetscFunctionReturn(0);
}
