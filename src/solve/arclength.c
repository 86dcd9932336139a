/* Equilibrium paths through limit points: pseudo-arclength and charge
 * control by a bordered Newton method built on the SNES's own residual,
 * Jacobian and KSP (PETSc 3.18 has no arc-length SNES), and the stability of
 * each state from the inertia of the LDL^T factorisation.
 *
 * Bordered system, with c(u, load) = 0 the extra (path) equation:
 *   [ J      R_l ] [du]     [R]
 *   [ c_u^T  c_l ] [dl] = - [c]
 * is solved with one factorisation of J and two solves, J w1 = R and
 * J w2 = R_l: dl = (c_u . w1 - c) / (c_l - c_u . w2), du = -w1 - dl w2.
 * R_l = dR/dload is exact (DemorphLoadDerivative); for charge control c is
 * q - q*, and c_u = dq/du = -R_l by the symmetry of the enthalpy's Hessian. */
#include "demorph/bifurcation.h"
#include "demorph/solve.h"

#include <petscdm.h>
#include <petscsection.h>
#include <string.h>

PetscErrorCode DemorphLoadDerivative(SNES snes, Vec u, PetscReal load, dm_setload_fn setload,
                                     void *ctx, Vec dRdload)
{
  Vec Fm;
  /* any increment is exact for a quadratic; one of the load's size keeps
   * the cancellation error at round-off of the residual itself */
  const PetscReal h = 0.5 * PetscAbsReal(load) + 1e-2;
  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(u, &Fm));
  PetscCall(setload(ctx, load + h));
  PetscCall(SNESComputeFunction(snes, u, dRdload));
  PetscCall(setload(ctx, load - h));
  PetscCall(SNESComputeFunction(snes, u, Fm));
  PetscCall(setload(ctx, load));
  PetscCall(VecAXPY(dRdload, -1.0, Fm));
  PetscCall(VecScale(dRdload, 1.0 / (2 * h)));
  PetscCall(VecDestroy(&Fm));
  PetscFunctionReturn(0);
}

/* Local state vector with the boundary values of the current load */
static PetscErrorCode local_state(DM dm, Vec u, Vec xl)
{
  PetscErrorCode (*bfun)(DM, Vec, void *) = NULL;
  void *bctx = NULL;
  PetscFunctionBeginUser;
  PetscCall(DMSNESGetBoundaryLocal(dm, &bfun, &bctx));
  PetscCheck(bfun, PetscObjectComm((PetscObject)dm), PETSC_ERR_SUP,
             "the charge needs essential boundary values set through the DM");
  PetscCall(VecZeroEntries(xl));
  PetscCall(bfun(dm, xl, bctx));
  if (u) PetscCall(DMGlobalToLocal(dm, u, INSERT_VALUES, xl));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphCharge(SNES snes, Vec u, PetscReal load, dm_setload_fn setload, void *ctx,
                             PetscReal *q, PetscReal *dqdload)
{
  DM dm;
  Vec xl, fl, el;
  PetscErrorCode (*f)(DM, Vec, Vec, void *) = NULL;
  void *fctx = NULL;
  const PetscReal h = 0.5 * PetscAbsReal(load) + 1e-2;
  PetscReal qs[3] = {0, 0, 0};
  const PetscReal at[3] = {load, load + h, load - h};
  PetscFunctionBeginUser;
  PetscCall(SNESGetDM(snes, &dm));
  PetscCall(DMSNESGetFunctionLocal(dm, &f, &fctx));
  PetscCheck(f, PetscObjectComm((PetscObject)dm), PETSC_ERR_SUP,
             "the charge needs a local residual set through the DM");
  PetscCall(DMGetLocalVector(dm, &xl));
  PetscCall(DMGetLocalVector(dm, &fl));
  PetscCall(DMGetLocalVector(dm, &el));
  /* the load's direction in the local dofs: boundary values at load 1 minus
   * those at 0 (the loaded electrodes, scaled per channel) */
  PetscCall(setload(ctx, 1.0));
  PetscCall(local_state(dm, NULL, el));
  PetscCall(setload(ctx, 0.0));
  PetscCall(local_state(dm, NULL, xl));
  PetscCall(VecAXPY(el, -1.0, xl));
  /* the residual at the loaded essential dofs is dPi/dx_i there (the
   * reaction), so dPi/dload = sum_i e_i dPi/dx_i; cells are owned once, so
   * the ranks' partial sums add up */
  for (int k = 0; k < (dqdload ? 3 : 1); k++) {
    PetscScalar d;
    PetscCall(setload(ctx, at[k]));
    PetscCall(local_state(dm, u, xl));
    PetscCall(f(dm, xl, fl, fctx));
    PetscCall(VecDot(fl, el, &d)); /* local vectors: this rank's part */
    qs[k] = -PetscRealPart(d);
  }
  PetscCall(
      MPIU_Allreduce(MPI_IN_PLACE, qs, 3, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)dm)));
  PetscCall(setload(ctx, load));
  *q = qs[0];
  if (dqdload) *dqdload = (qs[1] - qs[2]) / (2 * h); /* q is linear in the load: exact */
  PetscCall(DMRestoreLocalVector(dm, &el));
  PetscCall(DMRestoreLocalVector(dm, &fl));
  PetscCall(DMRestoreLocalVector(dm, &xl));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphInertia(SNES snes, PetscInt *negative)
{
  KSP ksp;
  PC pc;
  PetscBool chol;
  MatSolverType st = NULL;
  Mat F = NULL;
  PetscFunctionBeginUser;
  *negative = -1;
  PetscCall(SNESGetKSP(snes, &ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCCHOLESKY, &chol));
  if (!chol) PetscFunctionReturn(0);
  PetscCall(PCFactorGetMatSolverType(pc, &st));
  if (!st || strcmp(st, MATSOLVERMUMPS)) PetscFunctionReturn(0);
  PetscCall(PCFactorGetMatrix(pc, &F));
  MatFactorType ft = MAT_FACTOR_NONE;
  if (F) PetscCall(MatGetFactorType(F, &ft));
  if (ft != MAT_FACTOR_CHOLESKY) PetscFunctionReturn(0);
  PetscCall(MatMumpsGetInfog(F, 12, negative));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphFreeDofsOutside(SNES snes, PetscInt mask_field, PetscInt *n)
{
  DM dm;
  PetscSection gs;
  PetscInt pStart, pEnd, nf, cnt = 0;
  PetscFunctionBeginUser;
  PetscCall(SNESGetDM(snes, &dm));
  PetscCall(DMGetGlobalSection(dm, &gs));
  PetscCall(PetscSectionGetNumFields(gs, &nf));
  PetscCall(PetscSectionGetChart(gs, &pStart, &pEnd));
  for (PetscInt p = pStart; p < pEnd; p++)
    for (PetscInt f = 0; f < nf; f++) {
      PetscInt dof, cdof, off;
      if (f == mask_field) continue;
      PetscCall(PetscSectionGetFieldDof(gs, p, f, &dof));
      PetscCall(PetscSectionGetFieldConstraintDof(gs, p, f, &cdof));
      PetscCall(PetscSectionGetFieldOffset(gs, p, f, &off));
      if (dof <= 0 || off < 0) continue; /* not owned */
      cnt += dof - cdof;
    }
  PetscCall(MPIU_Allreduce(&cnt, n, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)dm)));
  PetscFunctionReturn(0);
}

void dm_path_defaults(dm_path *p, dm_path_control control, PetscReal ds)
{
  memset(p, 0, sizeof *p);
  p->control = control;
  p->ds = ds;
  p->ds_max = ds;
  p->ds_min = ds / 4096;
  p->target_its = 4;
  p->max_its = 10;
  p->max_steps = 1000;
  p->bisections = 8;
  p->mask_field = 0;
  p->reuse_rate = 0;
  p->locate_factorizations = 10;
  p->locate_modes = 2;
  p->max_critical = 8;
  p->load_min = PETSC_MIN_REAL;
}

/* ---- the path follower ---- */

/* most halvings of one step to separate eigenvalues crossing together */
enum { MULTI_CUTS = 4 };

typedef enum { C_ARC, C_LOAD, C_CHARGE } cmode;

typedef struct {
  SNES snes;
  KSP ksp;
  Mat J, P;
  dm_setload_fn setload;
  void *ctx;
  const dm_path *o;
  PetscReal theta; /* weight of |du|^2 in the arclength: 1/N */
  PetscReal atol, rtol, stol;
  Vec R, Rl, w1, w2, du, tu; /* tu: displacement part of the path tangent */
  Vec tsave, t1, z; /* the start's and the end's tangent during a location; a null vector */
  PetscReal tl;     /* its load part */
  PetscInt nphi;
  PetscBool have_factor; /* the KSP holds J of this step (or of its start) */
  PetscInt nfact;        /* factorisations since the last reset */
  /* of the last refresh: */
  PetscReal q, dqdl, schur;
  PetscInt negative;
} path_ws;

static PetscErrorCode factorise(path_ws *w, Vec u, PetscReal load)
{
  KSPConvergedReason kr;
  PetscFunctionBeginUser;
  PetscCall(DemorphLoadDerivative(w->snes, u, load, w->setload, w->ctx, w->Rl));
  PetscCall(SNESComputeJacobian(w->snes, u, w->J, w->P));
  PetscCall(KSPSetOperators(w->ksp, w->J, w->P));
  PetscCall(KSPSolve(w->ksp, w->Rl, w->w2));
  PetscCall(KSPGetConvergedReason(w->ksp, &kr));
  w->nfact++;
  w->have_factor = PETSC_TRUE;
  if (w->o->stats) w->o->stats->factorizations++;
  PetscCheck(kr >= 0, PetscObjectComm((PetscObject)w->snes), PETSC_ERR_NOT_CONVERGED,
             "factorisation failed (KSP reason %d)", (int)kr);
  PetscFunctionReturn(0);
}

/* Factorise at a converged state: inertia, charge, tangent data. */
static PetscErrorCode refresh(path_ws *w, Vec u, PetscReal load)
{
  PetscScalar d;
  PetscFunctionBeginUser;
  PetscCall(factorise(w, u, load));
  PetscCall(DemorphInertia(w->snes, &w->negative));
  PetscCall(DemorphCharge(w->snes, u, load, w->setload, w->ctx, &w->q, &w->dqdl));
  PetscCall(VecDot(w->Rl, w->w2, &d));
  w->schur = w->dqdl + PetscRealPart(d); /* dq/dload along the path of fixed load equilibrium */
  PetscFunctionReturn(0);
}

static PetscInt stable_flag(const path_ws *w)
{
  if (w->negative < 0) return -1;
  if (w->o->control == DM_PATH_CHARGE)
    /* Hessian of Pi + q* load in (u, load): inertia of J plus the sign of
     * its Schur complement -(dq/dload + R_l . J^-1 R_l) */
    return w->negative + (w->schur > 0 ? 1 : 0) == w->nphi + 1;
  return w->negative == w->nphi;
}

/* Weighted inner product of the path space */
static PetscErrorCode wdot(path_ws *w, Vec a, PetscReal al, Vec b, PetscReal bl, PetscReal *r)
{
  PetscScalar d;
  PetscFunctionBeginUser;
  PetscCall(VecDot(a, b, &d));
  *r = w->theta * PetscRealPart(d) + al * bl;
  PetscFunctionReturn(0);
}

/* Tangent at the refreshed state (J w2 = R_l): along (-w2, 1) in arclength,
 * oriented along the previous tangent (or increasing load at the start). */
static PetscErrorCode arc_tangent(path_ws *w, PetscBool first)
{
  PetscReal n2, along = 1;
  PetscFunctionBeginUser;
  PetscCall(wdot(w, w->w2, 1.0, w->w2, 1.0, &n2)); /* theta |w2|^2 + 1 */
  n2 = PetscSqrtReal(n2);
  if (first)
    along = 1.0;
  else {
    PetscCall(wdot(w, w->tu, w->tl, w->w2, -1.0, &along));
    along = -along; /* t . (-w2, 1) */
  }
  const PetscReal sgn = along >= 0 ? 1.0 : -1.0;
  PetscCall(VecCopy(w->w2, w->tu));
  PetscCall(VecScale(w->tu, -sgn / n2));
  w->tl = sgn / n2;
  PetscFunctionReturn(0);
}

/* Newton on R = 0 plus the path equation from (u, *load); u0, l0 the
 * state the step started from. *conv on convergence, else u, *load are
 * the last iterate. */
static PetscErrorCode corrector(path_ws *w, Vec u, PetscReal *load, cmode mode, Vec u0,
                                PetscReal l0, PetscReal target, PetscInt *its, PetscBool *conv)
{
  PetscReal fnorm0 = 0, fprev = 0, dnorm = PETSC_MAX_REAL;
  PetscBool chord = PETSC_FALSE;
  PetscInt k;
  PetscFunctionBeginUser;
  *conv = PETSC_FALSE;
  *its = 0;
  for (k = 0; k <= w->o->max_its; k++) {
    PetscReal fnorm, c = 0, cl, q = 0, dqdl = 0;
    PetscCall(w->setload(w->ctx, *load));
    PetscCall(SNESComputeFunction(w->snes, u, w->R));
    PetscCall(VecNorm(w->R, NORM_2, &fnorm));
    if (PetscIsInfOrNanReal(fnorm)) break; /* outside the model's domain */
    if (!k) fnorm0 = fnorm;
    switch (mode) {
    case C_ARC:
      PetscCall(VecWAXPY(w->du, -1.0, u0, u));
      PetscCall(wdot(w, w->tu, w->tl, w->du, *load - l0, &c));
      c -= target;
      break;
    case C_LOAD: c = *load - target; break;
    case C_CHARGE:
      PetscCall(DemorphCharge(w->snes, u, *load, w->setload, w->ctx, &q, &dqdl));
      c = q - target;
      break;
    }
    /* the path equation only picks the point on the path (equilibrium is
     * the residual's business): near a limit point w1 and w2 grow and
     * cancel in du, so it is met to a relative 1e-8, not to round-off */
    const PetscReal ctol = 1e-8 * (PetscAbsReal(target) + (mode == C_ARC ? 0 : 1));
    PetscCall(PetscInfo(w->snes, "path corrector %d: |R| %g, path equation %g, load %g\n", (int)k,
                        (double)fnorm, (double)c, (double)*load));
    /* SNES's tests: absolute, relative to the first residual (or to the
     * one the load change alone causes, when the predictor made the first
     * one small: no tolerance below round-off), and the step length */
    PetscReal rlnorm = 0, unorm = 0;
    if (k) {
      PetscCall(VecNorm(w->Rl, NORM_2, &rlnorm));
      PetscCall(VecNorm(u, NORM_2, &unorm));
    }
    const PetscReal fref = PetscMax(fnorm0, rlnorm * PetscAbsReal(*load - l0));
    if (k && PetscAbsReal(c) <= ctol &&
        (fnorm <= w->atol || fnorm <= w->rtol * fref || dnorm <= w->stol * unorm)) {
      *conv = PETSC_TRUE;
      break;
    }
    if (k == w->o->max_its) break;
    /* modified Newton as in the voltage continuation: from the third
     * iterate on, keep the factorisation after a Newton step that cut the
     * residual to reuse_rate of the one before, and while chord steps cut
     * it 4x */
    const PetscBool reuse = w->have_factor && w->o->reuse_rate > 0 && k >= 2 &&
                            fnorm <= (chord ? 0.25 : w->o->reuse_rate) * fprev;
    chord = reuse;
    if (!reuse) PetscCall(factorise(w, u, *load));
    fprev = fnorm;
    PetscCall(KSPSolve(w->ksp, w->R, w->w1));
    PetscScalar a, b;
    switch (mode) {
    case C_ARC:
      PetscCall(VecDot(w->tu, w->w1, &a));
      PetscCall(VecDot(w->tu, w->w2, &b));
      a *= w->theta, b *= w->theta, cl = w->tl;
      break;
    case C_LOAD: a = b = 0, cl = 1; break;
    default: /* charge: c_u = -R_l, c_l = dq/dload */
      PetscCall(VecDot(w->Rl, w->w1, &a));
      PetscCall(VecDot(w->Rl, w->w2, &b));
      a = -a, b = -b, cl = dqdl;
      break;
    }
    const PetscReal den = cl - PetscRealPart(b);
    if (!(PetscAbsReal(den) > 0)) break;
    const PetscReal dl = (PetscRealPart(a) - c) / den;
    PetscCall(VecWAXPY(w->du, dl, w->w2, w->w1)); /* w1 + dl w2, negated below */
    PetscCall(VecAXPY(u, -1.0, w->du));
    *load += dl;
    (*its)++;
    if (w->o->stats) w->o->stats->newton++;
    PetscCall(VecNorm(w->du, NORM_2, &dnorm));
  }
  PetscCall(w->setload(w->ctx, *load));
  PetscFunctionReturn(0);
}

static PetscErrorCode report(path_ws *w, dm_path_fn accept, void *ctx, PetscInt step,
                             PetscReal load, PetscReal s, PetscInt its, const dm_critical *crit,
                             Vec u)
{
  dm_path_point p;
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&p, sizeof p));
  p.step = step, p.load = load, p.charge = w->q, p.s = s, p.stable = stable_flag(w);
  p.negative = w->negative, p.its = its, p.factorizations = w->nfact;
  p.critical = crit ? PETSC_TRUE : PETSC_FALSE;
  p.dload_ds = w->o->control == DM_PATH_CHARGE ? 1.0 / w->schur : w->tl;
  p.modes = w->negative < 0 ? -1 : w->negative - w->nphi;
  if (crit) {
    p.kind = (PetscInt)crit->kind, p.eigenvalue = crit->eigenvalue, p.stable = crit->stable_after;
    p.load_cosine = crit->load_cosine, p.mode = w->z, p.tangent_cosine = crit->tangent_cosine;
    p.modes_before = crit->modes_before, p.modes_after = crit->modes_after;
  }
  w->nfact = 0;
  if (accept) PetscCall(accept(ctx, &p, u));
  PetscFunctionReturn(0);
}

/* Chord length between two states in the path norm */
static PetscErrorCode chord(path_ws *w, Vec a, PetscReal la, Vec b, PetscReal lb, PetscReal *d)
{
  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(w->du, -1.0, b, a));
  PetscCall(wdot(w, w->du, la - lb, w->du, la - lb, d));
  *d = PetscSqrtReal(*d);
  PetscFunctionReturn(0);
}

/* Predicted state at step h from (u0, l0): along the arclength tangent, or
 * for charge control along (du, dl)/dq = (-w2, 1) / schur of the start */
static PetscErrorCode predict(path_ws *w, Vec u0, PetscReal l0, PetscReal h, Vec u, PetscReal *load)
{
  PetscFunctionBeginUser;
  PetscCall(VecCopy(u0, u));
  if (w->o->control == DM_PATH_CHARGE) {
    PetscCall(VecAXPY(u, -h / w->schur, w->w2));
    *load = l0 + h / w->schur;
  } else {
    PetscCall(VecAXPY(u, h, w->tu));
    *load = l0 + h * w->tl;
  }
  PetscFunctionReturn(0);
}

/* A trial state of a location (bifurcation.h): from the cubic Hermite
 * interpolation of the step's converged ends and their tangents (arclength;
 * error O(h^4), so one Newton iteration corrects it), corrected on the
 * hyperplane through it normal to the chord (limit points too), or for
 * charge control from the linear interpolation at the interpolated charge.
 * The inertia and eigenvalue are read off the corrector's last
 * factorisation, at its last iterate before the final (small) update: no
 * factorisation of its own. */
typedef struct {
  path_ws *w;
  cmode mode;
  Vec u0, unew;
  PetscReal l0, lnew, q0, qnew, len, tl0, tl1;
} trial_ctx;

static PetscErrorCode trial_state(void *ctx, PetscReal t, Vec u, PetscReal *load, PetscInt *nfact,
                                  PetscBool *ok)
{
  trial_ctx *tc = ctx;
  path_ws *w = tc->w;
  PetscInt its;
  PetscReal target = 0;
  const PetscInt f0 = w->nfact;
  PetscFunctionBeginUser;
  if (tc->mode == C_CHARGE) {
    PetscCall(VecCopy(tc->u0, u));
    PetscCall(VecAXPBY(u, t, 1 - t, tc->unew)); /* (1 - t) u0 + t unew */
    *load = tc->l0 + t * (tc->lnew - tc->l0);
    target = tc->q0 + t * (tc->qnew - tc->q0);
  } else {
    const PetscReal t2 = t * t, t3 = t2 * t, L = tc->len;
    const PetscReal h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                    h11 = t3 - t2;
    PetscScalar al[4] = {h00, h01, h10 * L, h11 * L};
    Vec xs[4] = {tc->u0, tc->unew, w->tsave, w->t1};
    PetscCall(VecSet(u, 0.0));
    PetscCall(VecMAXPY(u, 4, al, xs));
    *load = h00 * tc->l0 + h01 * tc->lnew + L * (h10 * tc->tl0 + h11 * tc->tl1);
    PetscCall(VecWAXPY(w->du, -1.0, tc->u0, u));
    PetscCall(wdot(w, w->tu, w->tl, w->du, *load - tc->l0, &target)); /* w->tu: the chord */
  }
  PetscCall(corrector(w, u, load, tc->mode, tc->u0, tc->l0, target, &its, ok));
  *nfact = w->nfact - f0;
  if (*ok && *nfact == 0) {
    /* converged at the interpolated state without a factorisation there */
    PetscCall(factorise(w, u, *load));
    *nfact = w->nfact - f0;
  }
  PetscFunctionReturn(0);
}

/* The load component of the tangent at the refreshed state, oriented along
 * the stored tangent (arc_tangent without writing it) */
static PetscErrorCode tangent_load(path_ws *w, PetscReal *tl)
{
  PetscReal n2 = 1, along = 0;
  PetscFunctionBeginUser;
  PetscCall(wdot(w, w->w2, 1.0, w->w2, 1.0, &n2));
  PetscCall(wdot(w, w->tu, w->tl, w->w2, -1.0, &along));
  *tl = (-along >= 0 ? 1.0 : -1.0) / PetscSqrtReal(n2);
  PetscFunctionReturn(0);
}

/* The path itself; DemorphPathRun owns the work vectors (freed on an error too). */
static PetscErrorCode path_body(path_ws *wp, Vec u0, Vec unew, Vec ucrit, SNES snes, Vec u,
                                const dm_path *o, PetscReal from, PetscReal to,
                                dm_setload_fn setload, dm_path_fn accept, void *ctx,
                                PetscReal *reached, PetscBool *ok)
{
  path_ws w = *wp;
  PetscInt N, step = 0, maxit, maxf;
  PetscReal load = from, s = 0, ds = o->ds;
  const PetscBool charge = o->control == DM_PATH_CHARGE;
  const cmode mode = charge ? C_CHARGE : C_ARC;

  PetscFunctionBeginUser;
  w.snes = snes, w.setload = setload, w.ctx = ctx, w.o = o;
  PetscCall(SNESGetKSP(snes, &w.ksp));
  PetscCall(SNESGetJacobian(snes, &w.J, &w.P, NULL, NULL));
  PetscCall(SNESGetTolerances(snes, &w.atol, &w.rtol, &w.stol, &maxit, &maxf));
  PetscCall(SNESSetLagJacobian(snes, 1));
  PetscCall(VecGetSize(u, &N));
  w.theta = 1.0 / (PetscReal)N;
  PetscCall(DemorphFreeDofsOutside(snes, o->mask_field, &w.nphi));
  *ok = PETSC_FALSE;

  /* the start must be an equilibrium: converge it at its load (a switched
   * branch starts from a located critical state, converged already, where
   * Newton's step along the null vector would be ill-posed) */
  if (!o->start_tangent) {
    PetscInt its;
    PetscBool conv;
    PetscCall(VecCopy(u, u0));
    PetscCall(corrector(&w, u, &load, C_LOAD, u0, from, from, &its, &conv));
    PetscCheck(conv, PetscObjectComm((PetscObject)snes), PETSC_ERR_NOT_CONVERGED,
               "the start of the path is not an equilibrium at load %.6g", (double)from);
  }
  PetscCall(refresh(&w, u, load));
  if (!charge && o->start_tangent) {
    /* a switched branch: along the given direction (unit path norm) */
    PetscReal n2 = 1;
    PetscCall(wdot(&w, o->start_tangent, o->start_tangent_load, o->start_tangent,
                   o->start_tangent_load, &n2));
    PetscCall(VecCopy(o->start_tangent, w.tu));
    PetscCall(VecScale(w.tu, 1.0 / PetscSqrtReal(n2)));
    w.tl = o->start_tangent_load / PetscSqrtReal(n2);
  } else if (!charge)
    PetscCall(arc_tangent(&w, PETSC_TRUE));
  PetscCall(report(&w, accept, ctx, step, load, s, 0, NULL, u));
  PetscInt stable = stable_flag(&w), ncrit = 0;
  PetscInt modes0 = w.negative < 0 ? -1 : w.negative - w.nphi;
  PetscReal tlsave = 0;
  int cuts = 0; /* halvings of the present step for crossings one at a time */

  while (step < o->max_steps && (o->max_length <= 0 || s < o->max_length)) {
    if ((charge && w.q >= o->q_to * (1 - 1e-12)) ||
        load >= to - 1e-12 * PetscMax(1.0, PetscAbsReal(to))) {
      *ok = PETSC_TRUE;
      break;
    }
    /* predictor along the tangent of the start state (w.tu, w.tl, w.w2
     * and w.schur belong to it until the step is accepted) */
    const PetscReal l0 = load, q0 = w.q, schur0 = w.schur;
    const PetscReal h = charge ? PetscMin(ds, o->q_to - q0) : ds;
    PetscInt its;
    PetscBool conv, last = PETSC_FALSE;
    PetscCall(VecCopy(u, u0));
    PetscCall(predict(&w, u0, l0, h, u, &load));
    PetscCall(corrector(&w, u, &load, mode, u0, l0, charge ? q0 + h : h, &its, &conv));
    if (conv && load > to) {
      /* crossed the target load: land on it from the interpolated state */
      const PetscReal f = (to - l0) / (load - l0);
      PetscInt its2;
      PetscCall(VecAXPBY(u, 1 - f, f, u0)); /* u = f u + (1 - f) u0 */
      load = to;
      PetscCall(corrector(&w, u, &load, C_LOAD, u0, l0, to, &its2, &conv));
      its += its2, last = conv;
    }
    if (!conv) {
      if (o->stats) o->stats->rejected++;
      PetscCall(VecCopy(u0, u));
      load = l0;
      ds *= 0.5;
      w.have_factor = PETSC_FALSE; /* J of a rejected iterate */
      PetscCall(PetscInfo(snes, "path step rejected, step %g\n", (double)ds));
      if (ds < o->ds_min) break;
      continue;
    }
    const PetscReal lnew = load;
    PetscCall(VecCopy(u, unew));
    PetscCall(refresh(&w, u, load));
    const PetscInt st = stable_flag(&w);
    const PetscInt modes = w.negative < 0 ? -1 : w.negative - w.nphi;
    /* under charge control the count of the voltage-controlled tangent
     * changes at pull-in while the state stays stable: the flag decides */
    PetscReal tl_new = w.tl;
    if (!charge) PetscCall(tangent_load(&w, &tl_new));
    const PetscBool turned_step = !charge && (tl_new > 0) != (w.tl > 0);
    const PetscBool changed =
        st >= 0 && stable >= 0 &&
        (st != stable ||
         (!charge && modes != modes0 &&
          ((modes <= o->locate_modes && modes0 <= o->locate_modes) || turned_step)));
    /* several eigenvalues through zero in one step, one of them within the
     * counts located: a location finds the first only, so the step is cut
     * (at most MULTI_CUTS halvings) until the crossings come one per step; a pair that crosses
     * together (a double eigenvalue of a rotationally symmetric sheet: cos and sin m theta) stays
     * together and is located as one point */
    if (st >= 0 && stable >= 0 && !charge && o->bisections > 0 && ncrit < o->max_critical &&
        modes >= 0 && modes0 >= 0 && PetscAbsInt(modes - modes0) > 1 &&
        PetscMin(modes, modes0) < PetscMax(o->locate_modes, 1) && cuts < MULTI_CUTS &&
        !(o->start_tangent && !step) && ds > 4 * o->ds_min) {
      cuts++;
      PetscCall(VecCopy(u0, u));
      load = l0;
      ds *= 0.5;
      w.have_factor = PETSC_FALSE;
      if (o->stats) o->stats->rejected++;
      PetscCall(PetscInfo(snes, "%d modes crossed in one step: step cut to %g\n",
                          (int)PetscAbsInt(modes - modes0), (double)ds));
      continue;
    }
    cuts = 0;
    /* not in the first step of a switched branch: it leaves the critical
     * state, whose own inertia is that of the crossing */
    if (changed && o->bisections > 0 && ncrit < o->max_critical && !(o->start_tangent && !step)) {
      /* locate the change of inertia in the step (bifurcation.h): the
       * crossing eigenvalue by regula falsi between the step's ends */
      trial_ctx tc = {&w, mode, u0, unew, l0, lnew, q0, w.q, 0, w.tl, 0};
      PetscBool turned;
      dm_critical crit;
      PetscReal lc, dc;
      if (charge)
        turned = (w.schur > 0) != (schur0 > 0);
      else {
        /* the end's tangent, oriented along the start's */
        PetscCall(tangent_load(&w, &tc.tl1));
        turned = (tc.tl1 > 0) != (w.tl > 0);
        PetscCall(VecCopy(w.w2, w.t1));
        PetscCall(VecScale(w.t1, -tc.tl1)); /* (-w2, 1) / norm, oriented */
        /* the trials' hyperplanes are normal to the chord */
        PetscCall(VecCopy(w.tu, w.tsave));
        tlsave = w.tl;
        PetscCall(chord(&w, unew, lnew, u0, l0, &tc.len));
        PetscCall(VecWAXPY(w.tu, -1.0, u0, unew));
        PetscCall(VecScale(w.tu, 1.0 / tc.len));
        w.tl = (lnew - l0) / tc.len;
      }
      w.nfact = 0;
      PetscCall(DemorphLocateCritical(snes, o->mask_field, w.nphi, trial_state, &tc, u0, l0, unew,
                                      lnew, turned, o->locate_factorizations - 1, setload, ctx,
                                      ucrit, &lc, w.z, &crit));
      if (!charge) {
        PetscCall(VecCopy(w.tsave, w.tu));
        w.tl = tlsave;
      }
      ncrit++;
      /* the located state's inertia and charge without a factorisation */
      w.negative = crit.negative;
      w.nfact = crit.factorizations;
      PetscCall(DemorphCharge(snes, ucrit, lc, setload, ctx, &w.q, &w.dqdl));
      PetscCall(chord(&w, ucrit, lc, u0, l0, &dc));
      PetscCall(PetscInfo(snes,
                          "critical point (%s) at load %g: eigenvalue %g (ends %g, %g), load "
                          "cosine %g, %d trials, %d factorisations\n",
                          dm_critical_kind_name(crit.kind), (double)lc, (double)crit.eigenvalue,
                          (double)crit.eig_before, (double)crit.eig_after, (double)crit.load_cosine,
                          (int)crit.trials, (int)crit.factorizations));
      crit.stable_after = st; /* the stability the path has after the point */
      PetscCall(report(&w, accept, ctx, step, lc, s + dc, 0, &crit, ucrit));
      PetscCall(VecCopy(unew, u));
      load = lnew;
      PetscCall(refresh(&w, u, load)); /* back at the accepted state */
      w.nfact = 0;
    }
    if (!charge) PetscCall(arc_tangent(&w, PETSC_FALSE));
    PetscReal dsn;
    PetscCall(chord(&w, u, load, u0, l0, &dsn));
    s += dsn;
    step++;
    if (o->stats) o->stats->steps++;
    stable = stable_flag(&w);
    modes0 = w.negative < 0 ? -1 : w.negative - w.nphi;
    PetscCall(report(&w, accept, ctx, step, load, s, its, NULL, u));
    if (load < o->load_min) {
      *ok = PETSC_TRUE; /* a branch that returned below its range ends there */
      break;
    }
    if (last) {
      *ok = PETSC_TRUE;
      break;
    }
    /* step length from the iteration count */
    const PetscReal g = its > 0 ? (PetscReal)o->target_its / (PetscReal)its : 2.0;
    ds = PetscMin(o->ds_max, ds * PetscMax(0.5, PetscMin(2.0, g)));
  }
  PetscCall(setload(ctx, load));
  *reached = load;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphPathRun(SNES snes, Vec u, const dm_path *o, PetscReal from, PetscReal to,
                              dm_setload_fn setload, dm_path_fn accept, void *ctx,
                              PetscReal *reached, PetscBool *ok)
{
  path_ws w;
  Vec u0, unew, ucrit;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  PetscCall(PetscMemzero(&w, sizeof w));
  PetscCall(SNESSetUp(snes));
  PetscCall(VecDuplicate(u, &w.R));
  PetscCall(VecDuplicate(u, &w.Rl));
  PetscCall(VecDuplicate(u, &w.w1));
  PetscCall(VecDuplicate(u, &w.w2));
  PetscCall(VecDuplicate(u, &w.du));
  PetscCall(VecDuplicate(u, &w.tu));
  PetscCall(VecDuplicate(u, &w.tsave));
  PetscCall(VecDuplicate(u, &w.t1));
  PetscCall(VecDuplicate(u, &w.z));
  PetscCall(VecDuplicate(u, &u0));
  PetscCall(VecDuplicate(u, &unew));
  PetscCall(VecDuplicate(u, &ucrit));
  /* the path's error (a bad solver option at its first factorisation, say)
   * is returned after the clean-up, not instead of it */
  const PetscErrorCode ierr =
      path_body(&w, u0, unew, ucrit, snes, u, o, from, to, setload, accept, ctx, reached, ok);
  PetscCall(VecDestroy(&w.R));
  PetscCall(VecDestroy(&w.Rl));
  PetscCall(VecDestroy(&w.w1));
  PetscCall(VecDestroy(&w.w2));
  PetscCall(VecDestroy(&w.du));
  PetscCall(VecDestroy(&w.tu));
  PetscCall(VecDestroy(&w.tsave));
  PetscCall(VecDestroy(&w.t1));
  PetscCall(VecDestroy(&w.z));
  PetscCall(VecDestroy(&u0));
  PetscCall(VecDestroy(&unew));
  PetscCall(VecDestroy(&ucrit));
  PetscFunctionReturn(ierr);
}
