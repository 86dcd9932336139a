#include "demorph/solve.h"

#include <petscdm.h>
#include <petscsection.h>

void dm_continuation_defaults(dm_continuation *c, PetscReal step)
{
  c->step = step;
  c->min_step = step / 1024;
  c->easy_its = 4;
  c->growth = 1.5;
  c->cut = 0.5;
  c->damping = PETSC_TRUE;
  c->mask_field = 0;
  c->max_pseudo = 100;
  c->predictor = DM_PREDICT_TANGENT;
  c->reuse_rate = 0.0;
  c->stats = NULL;
}

/* Work accounting and modified Newton around the SNES's Jacobian: the
 * Jacobian function is wrapped to count evaluations (each one is followed by
 * a numeric factorisation), and the convergence test, which SNES calls
 * after every new residual and before the next Jacobian, decides through
 * the Jacobian lag whether the next iteration refactorises. */
typedef struct {
  PetscErrorCode (*jac)(SNES, Vec, Mat, Mat, void *);
  void *jctx;
  PetscReal rate, fprev;
  PetscReal fref;     /* residual the load step causes at the unpredicted state */
  PetscBool active;   /* off during pseudo-transient damping */
  PetscBool factored; /* the KSP holds a factorisation of this problem */
  dm_continuation_stats *stats;
  PetscInt nfact;
} work_ctx;

static PetscErrorCode counted_j(SNES snes, Vec x, Mat J, Mat P, void *ctx)
{
  work_ctx *wc = ctx;
  PetscFunctionBeginUser;
  PetscCall(wc->jac(snes, x, J, P, wc->jctx));
  wc->nfact++;
  wc->factored = PETSC_TRUE;
  if (wc->stats) wc->stats->factorizations++;
  PetscFunctionReturn(0);
}

static PetscErrorCode reuse_test(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm,
                                 PetscReal fnorm, SNESConvergedReason *reason, void *ctx)
{
  work_ctx *wc = ctx;
  PetscFunctionBeginUser;
  PetscCall(SNESConvergedDefault(snes, it, xnorm, snorm, fnorm, reason, NULL));
  /* rtol keeps its meaning relative to the residual of the load step: a
   * good predictor makes the first residual small, and rtol times that
   * would ask for less than round-off */
  if (!*reason && it > 0 && wc->fref > 0) {
    PetscReal atol, rtol, stol;
    PetscInt maxit, maxf;
    PetscCall(SNESGetTolerances(snes, &atol, &rtol, &stol, &maxit, &maxf));
    if (fnorm <= rtol * wc->fref) *reason = SNES_CONVERGED_FNORM_RELATIVE;
  }
  /* keep the factorisation (the previous step's at iteration 0) while the
   * residual falls at least `rate` per iteration: the iterates stay
   * undamped Newton-type steps and the tolerances are unchanged */
  PetscBool reuse =
      wc->active && wc->rate > 0 && wc->factored && (it == 0 || fnorm <= wc->rate * wc->fprev);
  PetscCall(SNESSetLagJacobian(snes, reuse ? -1 : -2));
  wc->fprev = fnorm;
  PetscFunctionReturn(0);
}

typedef struct {
  PetscErrorCode (*f)(SNES, Vec, Vec, void *);
  void *fctx;
  PetscErrorCode (*jac)(SNES, Vec, Mat, Mat, void *);
  void *jctx;
  Vec uref, d, tmp;
  PetscReal alpha;
} damp_ctx;

static PetscErrorCode damped_f(SNES snes, Vec x, Vec F, void *ctx)
{
  damp_ctx *dc = ctx;
  PetscFunctionBeginUser;
  PetscCall(dc->f(snes, x, F, dc->fctx));
  PetscCall(VecWAXPY(dc->tmp, -1.0, dc->uref, x));
  PetscCall(VecPointwiseMult(dc->tmp, dc->tmp, dc->d));
  PetscCall(VecAXPY(F, dc->alpha, dc->tmp));
  PetscFunctionReturn(0);
}

static PetscErrorCode damped_j(SNES snes, Vec x, Mat J, Mat P, void *ctx)
{
  damp_ctx *dc = ctx;
  PetscFunctionBeginUser;
  PetscCall(dc->jac(snes, x, J, P, dc->jctx));
  PetscCall(VecCopy(dc->d, dc->tmp));
  PetscCall(VecScale(dc->tmp, dc->alpha));
  PetscCall(MatDiagonalSet(P, dc->tmp, ADD_VALUES));
  if (J != P) PetscCall(MatDiagonalSet(J, dc->tmp, ADD_VALUES));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphPseudoTransientSolve(SNES snes, Vec u, PetscInt mask_field,
                                           PetscInt max_steps, PetscBool *ok,
                                           PetscInt *pseudo_steps)
{
  damp_ctx dc;
  DM dm;
  PetscSection gs;
  Mat J, P;
  PetscInt pStart, pEnd, rStart;
  PetscScalar *m;
  SNESConvergedReason reason;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  *pseudo_steps = 0;
  PetscCall(PetscMemzero(&dc, sizeof dc));
  PetscCall(SNESGetFunction(snes, NULL, &dc.f, &dc.fctx));
  PetscCall(SNESGetJacobian(snes, &J, &P, &dc.jac, &dc.jctx));
  PetscCall(VecDuplicate(u, &dc.uref));
  PetscCall(VecDuplicate(u, &dc.d));
  PetscCall(VecDuplicate(u, &dc.tmp));
  /* d = |diag J(u)| on the damped field's dofs, 0 elsewhere */
  PetscCall(dc.jac(snes, u, J, P, dc.jctx));
  PetscCall(MatGetDiagonal(P, dc.d));
  PetscCall(VecAbs(dc.d));
  PetscCall(SNESGetDM(snes, &dm));
  PetscCall(DMGetGlobalSection(dm, &gs));
  PetscCall(PetscSectionGetChart(gs, &pStart, &pEnd));
  PetscCall(VecGetOwnershipRange(dc.tmp, &rStart, NULL));
  PetscCall(VecSet(dc.tmp, 0.0));
  PetscCall(VecGetArray(dc.tmp, &m));
  for (PetscInt p = pStart; p < pEnd; p++) {
    PetscInt dof, off, cdof;
    PetscCall(PetscSectionGetFieldDof(gs, p, mask_field, &dof));
    PetscCall(PetscSectionGetFieldConstraintDof(gs, p, mask_field, &cdof));
    PetscCall(PetscSectionGetFieldOffset(gs, p, mask_field, &off));
    if (dof <= 0 || off < 0) continue; /* not owned */
    for (PetscInt k = 0; k < dof - cdof; k++) m[off - rStart + k] = 1.0;
  }
  PetscCall(VecRestoreArray(dc.tmp, &m));
  PetscCall(VecPointwiseMult(dc.d, dc.d, dc.tmp));
  PetscCall(SNESSetFunction(snes, NULL, damped_f, &dc));
  PetscCall(SNESSetJacobian(snes, NULL, NULL, damped_j, &dc));
  dc.alpha = 1.0;
  PetscInt fails = 0;
  /* bounded: at most max_steps damped solves, 6 failures in a row; alpha
   * shrinks to 1e-6 in 20 successes when there is no equilibrium to find */
  for (PetscInt it = 0; it < max_steps && dc.alpha > 1e-6 && fails < 6; it++) {
    PetscCall(VecCopy(u, dc.uref));
    PetscCall(SNESSolve(snes, NULL, u));
    PetscCall(SNESGetConvergedReason(snes, &reason));
    PetscCall(PetscInfo(snes, "pseudo-step %d: alpha %g, %s\n", (int)it, (double)dc.alpha,
                        reason > 0 ? "converged" : "failed"));
    if (reason > 0) {
      dc.alpha *= 0.5, fails = 0;
      (*pseudo_steps)++;
    } else {
      PetscCall(VecCopy(dc.uref, u));
      dc.alpha *= 4.0, fails++;
    }
  }
  PetscCall(SNESSetFunction(snes, NULL, dc.f, dc.fctx));
  PetscCall(SNESSetJacobian(snes, NULL, NULL, dc.jac, dc.jctx));
  /* the undamped problem decides */
  PetscCall(VecCopy(u, dc.uref));
  PetscCall(SNESSolve(snes, NULL, u));
  PetscCall(SNESGetConvergedReason(snes, &reason));
  if (reason > 0)
    *ok = PETSC_TRUE;
  else
    PetscCall(VecCopy(dc.uref, u));
  PetscCall(VecDestroy(&dc.uref));
  PetscCall(VecDestroy(&dc.d));
  PetscCall(VecDestroy(&dc.tmp));
  PetscFunctionReturn(0);
}

/* The steps; DemorphContinuationRun owns the work vectors and puts the
 * SNES callbacks back, on an error too. */
static PetscErrorCode continuation_body(work_ctx *wcp, Vec ubak, Vec uprev, Vec dudl, SNES snes,
                                        Vec u, const dm_continuation *c, PetscReal from,
                                        PetscReal to, PetscInt nstops, const PetscReal *stops,
                                        dm_setload_fn setload, dm_accept_fn accept, void *ctx,
                                        PetscReal *reached, PetscBool *ok)
{
  PetscReal load = from, h = c->step, prev_load = from, rlnorm = 0;
  PetscBool have_prev = PETSC_FALSE, have_tangent = PETSC_FALSE;
  PetscInt next = 0;
  work_ctx *const wc = wcp; /* the callbacks' context */
  KSP ksp;

  PetscFunctionBeginUser;
  PetscCall(SNESGetKSP(snes, &ksp));
  wc->rate = c->reuse_rate, wc->active = PETSC_TRUE, wc->stats = c->stats;
  {
    /* a stale Jacobian's direction is no descent direction a backtracking
     * line search can rely on: modified Newton only with plain steps */
    SNESLineSearch ls;
    PetscBool basic;
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(PetscObjectTypeCompare((PetscObject)ls, SNESLINESEARCHBASIC, &basic));
    if (!basic) wc->rate = 0;
  }
  PetscCall(SNESSetJacobian(snes, NULL, NULL, counted_j, wc));
  PetscCall(SNESSetConvergenceTest(snes, reuse_test, wc, NULL));
  *ok = PETSC_TRUE;
  while (next < nstops && stops[next] <= from) next++;
  while (load < to - 1e-12 * PetscMax(1.0, PetscAbsReal(to))) {
    PetscReal trial = PetscMin(load + h, to);
    /* land exactly on requested loads */
    if (next < nstops && trial > stops[next]) trial = stops[next];
    PetscCall(VecCopy(u, ubak));
    /* secant predictor from the last two converged states: Newton then
     * starts on the branch instead of at the previous load */
    wc->fref = have_tangent ? rlnorm * PetscAbsReal(trial - load) : 0;
    if (have_tangent) {
      /* tangent predictor: du/dload from K du/dload = -dR/dload */
      PetscCall(VecAXPY(u, trial - load, dudl));
    } else if (c->predictor == DM_PREDICT_SECANT && have_prev && load > prev_load) {
      const PetscReal s = (trial - load) / (load - prev_load);
      PetscCall(VecAXPBYPCZ(u, -s, s, 1.0, uprev, ubak)); /* u += s (u - uprev) */
    }
    PetscCall(setload(ctx, trial));
    SNESConvergedReason reason;
    PetscInt its;
    PetscCall(SNESSolve(snes, NULL, u));
    PetscCall(SNESGetConvergedReason(snes, &reason));
    PetscCall(SNESGetIterationNumber(snes, &its));
    if (c->stats) c->stats->newton += its;
    if (reason > 0) {
      PetscCall(VecCopy(ubak, uprev));
      prev_load = load, have_prev = PETSC_TRUE;
      load = trial;
      while (next < nstops && stops[next] <= load * (1 + 1e-12)) next++; /* duplicates too */
      if (c->stats) c->stats->steps++;
      if (dudl && wc->factored) {
        /* with the last factorisation (this solve's, at most one iterate
         * old): one solve and two residuals, no factorisation */
        KSPConvergedReason kr;
        PetscCall(DemorphLoadDerivative(snes, u, load, setload, ctx, dudl));
        PetscCall(VecNorm(dudl, NORM_2, &rlnorm));
        PetscCall(KSPSolve(ksp, dudl, dudl));
        PetscCall(KSPGetConvergedReason(ksp, &kr));
        PetscCall(VecScale(dudl, -1.0));
        have_tangent = kr >= 0 ? PETSC_TRUE : PETSC_FALSE;
      }
      if (accept) PetscCall(accept(ctx, load, its, u));
      if (its <= c->easy_its) h = PetscMin(h * c->growth, c->step);
    } else {
      PetscCall(VecCopy(ubak, u));
      wc->factored = PETSC_FALSE; /* J of a rejected iterate: not reused */
      if (c->stats) c->stats->rejected++;
      h *= c->cut;
      if (h < c->min_step) {
        /* a limit point (or a hard step): try to pass it at this load with
         * pseudo-transient damping; accept only the undamped solution */
        PetscBool passed = PETSC_FALSE;
        PetscInt np = 0;
        if (c->damping) {
          const PetscReal target = PetscMin(load + PetscMax(c->min_step, 0.25 * c->step), to);
          PetscCall(setload(ctx, target));
          wc->active = PETSC_FALSE;
          PetscCall(
              DemorphPseudoTransientSolve(snes, u, c->mask_field, c->max_pseudo, &passed, &np));
          wc->active = PETSC_TRUE;
          if (passed) {
            PetscCall(PetscInfo(snes, "passed %g by %d pseudo-transient steps\n", (double)target,
                                (int)np));
            PetscCall(VecCopy(ubak, uprev));
            prev_load = load, have_prev = PETSC_FALSE; /* no secant across a jump */
            have_tangent = PETSC_FALSE;
            load = target;
            while (next < nstops && stops[next] <= load * (1 + 1e-12)) next++;
            PetscCall(SNESGetIterationNumber(snes, &its));
            if (accept) PetscCall(accept(ctx, load, its, u));
            h = c->step * c->cut;
            continue;
          }
          PetscCall(VecCopy(ubak, u));
        }
        *ok = PETSC_FALSE;
        break;
      }
    }
  }
  PetscCall(setload(ctx, load));
  *reached = load;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphContinuationRun(SNES snes, Vec u, const dm_continuation *c, PetscReal from,
                                      PetscReal to, PetscInt nstops, const PetscReal *stops,
                                      dm_setload_fn setload, dm_accept_fn accept, void *ctx,
                                      PetscReal *reached, PetscBool *ok)
{
  Vec ubak, uprev, dudl = NULL;
  work_ctx wc;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  PetscCall(PetscMemzero(&wc, sizeof wc));
  PetscCall(SNESSetUp(snes));
  PetscCall(SNESGetJacobian(snes, NULL, NULL, &wc.jac, &wc.jctx));
  PetscCall(VecDuplicate(u, &ubak));
  PetscCall(VecDuplicate(u, &uprev));
  if (c->predictor == DM_PREDICT_TANGENT) PetscCall(VecDuplicate(u, &dudl));
  /* an error (a bad solver option at the first factorisation, say) is
   * returned after the clean-up, not instead of it */
  const PetscErrorCode ierr = continuation_body(&wc, ubak, uprev, dudl, snes, u, c, from, to,
                                                nstops, stops, setload, accept, ctx, reached, ok);
  PetscCall(SNESSetJacobian(snes, NULL, NULL, wc.jac, wc.jctx));
  PetscCall(SNESSetConvergenceTest(snes, SNESConvergedDefault, NULL, NULL));
  PetscCall(SNESSetLagJacobian(snes, 1));
  PetscCall(VecDestroy(&dudl));
  PetscCall(VecDestroy(&ubak));
  PetscCall(VecDestroy(&uprev));
  PetscFunctionReturn(ierr);
}
