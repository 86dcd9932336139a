/* FE objective, adjoint gradient and TAO refinement of a 3D design
 * (design3d.h). The equilibrium solves are the 2D design's
 * (DemorphDesignFESolve: Newton from the state held, a homotopy between
 * parameters, a ramp from zero); the objective is the 3D height map's. */
#include "demorph/design3d.h"
#include "demorph/register.h"

#include <math.h>
#include <petscdmplex.h>
#include <petsctao.h>
#include <string.h>

PetscErrorCode DemorphDesign3DFECreate(const dm_actuator *b, const dm_meshopts *mo, int nseg,
                                       const dm_segment *seg, const dm_grid *tg, double H, int np,
                                       int steps, dm_design3d_fe *f)
{
  MPI_Comm comm = PETSC_COMM_WORLD;
  dm_design_fe *fe = &f->fe;
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(f, sizeof *f));
  {
    const PetscErrorCode ierr = DemorphSimCreateSegments(comm, b, mo, nseg, seg, &fe->sim);
    if (ierr) {
      (void)DemorphSimDestroy(&fe->sim);
      PetscCall(ierr);
    }
  }
  f->tg = tg, f->H = H > 0 ? H : 1e-3;
  const int q = fe->sim.quadrants;
  f->nfit = q == 1 ? 1 : q == 2 ? 2 : 3;
  fe->np = np, fe->steps = steps > 0 ? steps : 10, fe->sigma = 0;
  fe->pscale = b->voltage_max > 0 ? b->voltage_max : 1.0;
  fe->best_J = PETSC_INFINITY;
  for (int j = 0; j < np; j++) fe->chan[j] = 1 + j; /* zone j + 1 on channel j + 1 */
  /* the owned top-face vertices */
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
  PetscCall(PetscMalloc2(ve - vs + 1, &f->voff, 2 * (ve - vs) + 2, &f->XY));
  PetscCall(VecGetArrayRead(coords, &X));
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt val, off, xo, goff;
    PetscCall(DMLabelGetValue(top, v, &val));
    if (val != 1) continue;
    PetscCall(PetscSectionGetOffset(gs, v, &goff));
    if (goff < 0) continue; /* a ghost */
    PetscCall(PetscSectionGetFieldOffset(ls, v, 0, &off));
    PetscCall(PetscSectionGetOffset(cs, v, &xo));
    f->voff[n] = (int)off, f->XY[2 * n] = X[xo], f->XY[2 * n + 1] = X[xo + 1];
    n++;
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  f->nv = (int)n;
  PetscCall(VecDuplicate(fe->sim.u, &fe->lam));
  PetscCall(VecDuplicate(fe->sim.u, &fe->rhs));
  PetscCall(VecDuplicate(fe->sim.u, &fe->r1));
  PetscCall(VecDuplicate(fe->sim.u, &fe->r2));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesign3DFEDestroy(dm_design3d_fe *f)
{
  dm_design_fe *fe = &f->fe;
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&fe->lam));
  PetscCall(VecDestroy(&fe->rhs));
  PetscCall(VecDestroy(&fe->r1));
  PetscCall(VecDestroy(&fe->r2));
  PetscCall(PetscFree2(f->voff, f->XY));
  PetscCall(DemorphSimDestroy(&fe->sim));
  PetscFunctionReturn(0);
}

/* x = A^-1 b for the small symmetric positive system of the fit (n <= 3) */
static void solve_small(int n, double A[3][3], const double b[3], double x[3])
{
  double M[3][4];
  for (int i = 0; i < n; i++) {
    for (int j = 0; j < n; j++) M[i][j] = A[i][j];
    M[i][3] = b[i];
  }
  for (int k = 0; k < n; k++) {
    const double piv = M[k][k] != 0 ? M[k][k] : 1e-300;
    for (int i = k + 1; i < n; i++) {
      const double m = M[i][k] / piv;
      for (int j = k; j < n; j++) M[i][j] -= m * M[k][j];
      M[i][3] -= m * M[k][3];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = M[i][3];
    for (int j = i + 1; j < n; j++) s -= M[i][j] * x[j];
    x[i] = M[i][i] != 0 ? s / M[i][i] : 0;
  }
}

PetscErrorCode DemorphDesign3DFEObjective(dm_design3d_fe *f, double *J, double *grad)
{
  dm_design_fe *fe = &f->fe;
  DM dm = fe->sim.dm;
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  Vec loc;
  const PetscScalar *U;
  const double L = fe->sim.L, H = f->H;
  const int nv = f->nv, nf = f->nfit;
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(DMGetLocalVector(dm, &loc));
  PetscCall(VecSet(loc, 0.0)); /* constrained displacements are zero */
  PetscCall(DMGlobalToLocal(dm, fe->sim.u, INSERT_VALUES, loc));
  PetscCall(VecGetArrayRead(loc, &U));
  double *d, *px, *py, *fx, *fy;
  PetscCall(PetscMalloc5(nv + 1, &d, nv + 1, &px, nv + 1, &py, nv + 1, &fx, nv + 1, &fy));
  /* heights against the target at the deformed positions, the fit's sums */
  double sums[13] = {0}; /* A (9), b (3), count */
  for (int i = 0; i < nv; i++) {
    const PetscScalar *u = &U[f->voff[i]];
    const double x = L * (f->XY[2 * i] + u[0]), y = L * (f->XY[2 * i + 1] + u[1]),
                 z = DM_DESIGN3D_UP * L * u[2];
    const double t = 1e-3 * dm_grid_interp_cubic(f->tg, 1e3 * x, 1e3 * y, &fx[i], &fy[i]);
    if (!isfinite(t)) {
      d[i] = NAN;
      continue;
    }
    d[i] = z - t, px[i] = x, py[i] = y;
    const double phi[3] = {1, x, y};
    for (int a = 0; a < nf; a++) {
      for (int c = 0; c < nf; c++) sums[3 * a + c] += phi[a] * phi[c];
      sums[9 + a] += phi[a] * d[i];
    }
    sums[12] += 1;
  }
  PetscCall(VecRestoreArrayRead(loc, &U));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums, 13, MPI_DOUBLE, MPI_SUM, comm));
  double A[3][3], c[3] = {0, 0, 0};
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) A[a][b] = sums[3 * a + b];
  solve_small(nf, A, &sums[9], c);
  for (int a = 0; a < 3; a++) f->fit[a] = a < nf ? c[a] : 0;
  double se[2] = {0, 0}, emax = 0;
  for (int i = 0; i < nv; i++) {
    if (!isfinite(d[i])) continue;
    d[i] -= c[0] + (nf > 1 ? c[1] * px[i] : 0) + (nf > 2 ? c[2] * py[i] : 0); /* the error e */
    se[0] += d[i] * d[i], emax = fmax(emax, fabs(d[i]));
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, se, 1, MPI_DOUBLE, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &emax, 1, MPI_DOUBLE, MPI_MAX, comm));
  const double W = sums[12] > 0 ? sums[12] : 1;
  f->npts = (int)sums[12];
  f->rms = sqrt(se[0] / W), f->maxerr = emax;
  *J = se[0] / (W * H * H);
  if (!grad) {
    PetscCall(PetscFree5(d, px, py, fx, fy));
    PetscCall(DMRestoreLocalVector(dm, &loc));
    PetscFunctionReturn(0);
  }
  /* dJ/du (nondimensional u) at fixed alignment: the fit's own derivative
   * vanishes at its least-squares optimum (envelope) */
  PetscScalar *G;
  PetscCall(VecSet(loc, 0.0));
  PetscCall(VecGetArray(loc, &G));
  const double k = 2.0 * L / (W * H * H);
  for (int i = 0; i < nv; i++) {
    if (!isfinite(d[i])) continue;
    PetscScalar *g = &G[f->voff[i]];
    g[0] += k * d[i] * (-fx[i] - (nf > 1 ? c[1] : 0));
    g[1] += k * d[i] * (-fy[i] - (nf > 2 ? c[2] : 0));
    g[2] += DM_DESIGN3D_UP * k * d[i];
  }
  PetscCall(VecRestoreArray(loc, &G));
  PetscCall(PetscFree5(d, px, py, fx, fy));
  PetscCall(VecSet(fe->rhs, 0.0));
  PetscCall(DMLocalToGlobal(dm, loc, ADD_VALUES, fe->rhs));
  PetscCall(DMRestoreLocalVector(dm, &loc));
  /* adjoint: K^T lambda = dJ/du with the tangent at the solution (the
   * direct solver's factorisation solves the transposed system; the
   * iterative one the tangent itself, the Hessian of the enthalpy); dR/dV_k
   * is zone k's Maxwell-stress term */
  PetscCall(DemorphDesignFEAdjointGradient(
      fe, fe->rhs, strcmp(fe->sim.mesh.solver, "iterative") ? PETSC_TRUE : PETSC_FALSE, grad));
  fe->ngrad++;
  fe->t_grad += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

typedef struct {
  dm_design3d_fe *f;
  int evals;
} tao3_ctx;

static PetscErrorCode tao3_fg(Tao tao, Vec x, PetscReal *fv, Vec g, void *ctx)
{
  tao3_ctx *tc = ctx;
  dm_design3d_fe *f = tc->f;
  dm_design_fe *fe = &f->fe;
  PetscScalar *Gv;
  PetscInt n;
  double p[DM_LIST_MAX], grad[DM_LIST_MAX] = {0}, J = 1e6;
  PetscBool ok;
  PetscFunctionBeginUser;
  PetscCall(DemorphDesignFEParams(fe, x, p));
  PetscCall(DemorphDesignFESolve(fe, p, &ok));
  if (ok) {
    PetscCall(DemorphDesign3DFEObjective(f, &J, grad));
    if (J < fe->best_J) {
      fe->best_J = J, fe->best_rms = f->rms, fe->best_max = f->maxerr;
      for (int j = 0; j < fe->np; j++) fe->best_p[j] = p[j];
    }
  }
  *fv = J; /* no equilibrium: a large value makes the line search step back */
  PetscCall(VecGetLocalSize(g, &n));
  PetscCall(VecGetArray(g, &Gv));
  for (PetscInt j = 0; j < n; j++) Gv[j] = grad[j] * fe->pscale;
  PetscCall(VecRestoreArray(g, &Gv));
  tc->evals++;
  if (fe->progress)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "  refine eval %3d: RMS %.4f mm (%.2f %% of H), max %.4f mm%s  %.1f s\n",
                          tc->evals, 1e3 * f->rms, 100 * f->rms / f->H, 1e3 * f->maxerr,
                          ok ? "" : " (no equilibrium)", MPI_Wtime() - fe->t0));
  PetscFunctionReturn(0);
}

/* TAO's own test, and a stop once the design meets the acceptance RMS */
static PetscErrorCode tao3_converged(Tao tao, void *ctx)
{
  dm_design3d_fe *f = ctx;
  PetscReal fv;
  PetscFunctionBeginUser;
  PetscCall(TaoDefaultConvergenceTest(tao, NULL));
  PetscCall(TaoGetSolutionStatus(tao, NULL, &fv, NULL, NULL, NULL, NULL));
  if (f->J_accept > 0 && fv <= f->J_accept)
    PetscCall(TaoSetConvergedReason(tao, TAO_CONVERGED_USER));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphDesign3DFEOptimise(dm_design3d_fe *f, double *p0, const double *lo,
                                         const double *hi, int max_it, PetscBool *ok)
{
  dm_design_fe *fe = &f->fe;
  MPI_Comm comm = PetscObjectComm((PetscObject)fe->sim.dm);
  PetscMPIInt rank;
  Tao tao;
  Vec x, xl, xu;
  PetscScalar *X, *XL, *XU;
  tao3_ctx tc = {f, 0};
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
  fe->best_J = PETSC_INFINITY;
  PetscCall(TaoCreate(comm, &tao));
  PetscCall(TaoSetType(tao, TAOBLMVM));
  PetscCall(TaoSetSolution(tao, x));
  PetscCall(TaoSetVariableBounds(tao, xl, xu));
  PetscCall(TaoSetObjectiveAndGradient(tao, NULL, tao3_fg, &tc));
  /* J = (RMS/H)^2: the acceptance's J stops it (a design that meets the
   * acceptance is done), else the projected gradient fallen by 1e4 */
  PetscCall(TaoSetTolerances(tao, 1e-12, 0.0, 1e-4));
  PetscCall(TaoSetConvergenceTest(tao, tao3_converged, f));
  PetscCall(TaoSetMaximumIterations(tao, max_it));
  PetscCall(TaoSetMaximumFunctionEvaluations(tao, 3 * max_it + 10));
  PetscCall(TaoSetFromOptions(tao));
  PetscCall(TaoSolve(tao));
  PetscCall(TaoGetConvergedReason(tao, &reason));
  fe->tao_reason = (int)reason;
  *ok = reason > 0 || reason == TAO_DIVERGED_LS_FAILURE;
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
