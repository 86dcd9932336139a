#include "demorph/bifurcation.h"
#include "demorph/solve.h"

#include <petscdm.h>
#include <petscsection.h>
#include <string.h>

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
  c->predictor = DM_PREDICT_QUADRATIC;
  c->reuse_rate = 0.7;
  c->start_factored = PETSC_FALSE;
  c->stats = NULL;
  c->critical = NULL;
  c->locate_factorizations = 10;
  c->locate_modes = 2;
  c->max_critical = 8;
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
  PetscReal fmax;     /* largest residual of this solve (or fref) */
  PetscReal fref;     /* residual the load step causes at the unpredicted state */
  PetscBool active;   /* off during pseudo-transient damping */
  PetscBool factored; /* the KSP holds a factorisation of this problem */
  PetscBool chord;    /* the next iteration keeps the last factorisation */
  dm_continuation_stats *stats;
  PetscInt nfact;
  PetscReal f0;      /* residual at the start of this Newton solve */
  PetscReal eta_min; /* the KSP's own rtol (set up once) */
  PetscReal eta_max; /* -demorph_ksp_rtol_max: 0 for a direct solver */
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

/* The linear tolerance of the next Newton step with a Krylov solver
 * (-demorph_ksp_rtol_max > 0, set by -solver iterative in 3D): solve only as
 * accurately as this Newton iteration needs. An inexact step leaves about
 * eta |F| of residual, so eta = 0.1 ftol / |F| (ftol: the Newton tolerance
 * this solve must reach, unchanged) makes the step that could end Newton
 * end it, as an exact one would; earlier steps take eta_max, between the
 * KSP's own rtol and eta_max. A fixed 1e-4 cut the GMRES iterations of the
 * coarse-quarter sweep 2.5x but took 125 Newton iterations instead of 103
 * (each step's last solve was 1e-4 short); with this rule the Newton count
 * is the direct solver's (docs/performance.md). */
static PetscErrorCode newton_forcing(SNES snes, work_ctx *wc, PetscInt it, PetscReal fnorm,
                                     SNESConvergedReason reason)
{
  KSP ksp;
  PetscReal rtol, atol, dtol, satol, srtol, sstol;
  PetscInt maxit, smaxit, smaxf;
  PetscFunctionBeginUser;
  if (!(wc->eta_max > 0)) PetscFunctionReturn(0);
  PetscCall(SNESGetKSP(snes, &ksp));
  PetscCall(KSPGetTolerances(ksp, &rtol, &atol, &dtol, &maxit));
  if (!(wc->eta_min > 0)) wc->eta_min = rtol;
  if (it == 0) wc->f0 = fnorm;
  PetscReal eta = wc->eta_min;
  if (!reason && fnorm > 0) {
    PetscCall(SNESGetTolerances(snes, &satol, &srtol, &sstol, &smaxit, &smaxf));
    PetscReal ftol = PetscMax(satol, srtol * wc->f0);
    if (wc->fref > 0) ftol = PetscMax(ftol, srtol * wc->fref);
    eta = PetscMin(wc->eta_max, PetscMax(wc->eta_min, 0.01 * ftol / fnorm));
  }
  PetscCall(KSPSetTolerances(ksp, eta, atol, dtol, maxit));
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
  /* round-off floor: once the residual is 1e-8 of the largest of the
   * solve, an iteration that neither halves nor doubles it shows the floor
   * of the assembly's sums (it grows with the stresses, about 1e-9 of the
   * load step's residual in the paper sweep, where rtol = 1e-9 would
   * otherwise ask for one more factorisation that changes nothing) */
  wc->fmax = it == 0 ? PetscMax(fnorm, wc->fref) : PetscMax(wc->fmax, fnorm);
  if (!*reason && it > 0 && fnorm >= 0.5 * wc->fprev && fnorm <= 2 * wc->fprev &&
      wc->fprev <= 1e-8 * wc->fmax)
    *reason = SNES_CONVERGED_FNORM_RELATIVE;
  /* modified Newton: from the third iterate of a step on, keep the
   * factorisation for the next iteration when the last Newton step cut the
   * residual to `rate` of the one before, and keep it up while each chord
   * step cuts the residual by 4 (a chord step costs a residual and a solve,
   * a tenth of a factorisation and Jacobian); a chord step that does not
   * refactorises next. In the paper sweep the second Newton step of a
   * voltage step cuts the residual only 2-3x (the thin sheet's membrane
   * response), yet the chord steps that follow with its factorisation
   * converge like Newton's: 2.7 instead of 4.4 factorisations per step.
   * Never in the first two iterations: the first step's large cut only
   * resolves the load increment, and the previous state's factorisation at
   * the predicted state made steps fail. The iterates stay undamped and the
   * tolerances are unchanged. */
  PetscCall(newton_forcing(snes, wc, it, fnorm, *reason));
  PetscBool reuse = wc->active && wc->rate > 0 && wc->factored && it >= 2 &&
                    fnorm <= (wc->chord ? 0.25 : wc->rate) * wc->fprev;
  PetscCall(SNESSetLagJacobian(snes, reuse ? -1 : -2));
  wc->chord = reuse;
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

/* The damped solves; DemorphPseudoTransientSolve owns the vectors and puts
 * the SNES callbacks back, on an error too. */
static PetscErrorCode pseudo_body(SNES snes, Vec u, damp_ctx *dc, Mat J, Mat P, PetscInt mask_field,
                                  PetscInt max_steps, PetscBool *ok, PetscInt *pseudo_steps)
{
  DM dm;
  PetscSection gs;
  PetscInt pStart, pEnd, rStart;
  PetscScalar *m;
  SNESConvergedReason reason;

  PetscFunctionBeginUser;
  /* d = |diag J(u)| on the damped field's dofs, 0 elsewhere */
  PetscCall(dc->jac(snes, u, J, P, dc->jctx));
  PetscCall(MatGetDiagonal(P, dc->d));
  PetscCall(VecAbs(dc->d));
  PetscCall(SNESGetDM(snes, &dm));
  PetscCall(DMGetGlobalSection(dm, &gs));
  PetscCall(PetscSectionGetChart(gs, &pStart, &pEnd));
  PetscCall(VecGetOwnershipRange(dc->tmp, &rStart, NULL));
  PetscCall(VecSet(dc->tmp, 0.0));
  PetscCall(VecGetArray(dc->tmp, &m));
  for (PetscInt p = pStart; p < pEnd; p++) {
    PetscInt dof, off, cdof;
    PetscCall(PetscSectionGetFieldDof(gs, p, mask_field, &dof));
    PetscCall(PetscSectionGetFieldConstraintDof(gs, p, mask_field, &cdof));
    PetscCall(PetscSectionGetFieldOffset(gs, p, mask_field, &off));
    if (dof <= 0 || off < 0) continue; /* not owned */
    for (PetscInt k = 0; k < dof - cdof; k++) m[off - rStart + k] = 1.0;
  }
  PetscCall(VecRestoreArray(dc->tmp, &m));
  PetscCall(VecPointwiseMult(dc->d, dc->d, dc->tmp));
  PetscCall(SNESSetFunction(snes, NULL, damped_f, dc));
  PetscCall(SNESSetJacobian(snes, NULL, NULL, damped_j, dc));
  dc->alpha = 1.0;
  PetscInt fails = 0;
  /* bounded: at most max_steps damped solves, 6 failures in a row; alpha
   * shrinks to 1e-6 in 20 successes when there is no equilibrium to find */
  for (PetscInt it = 0; it < max_steps && dc->alpha > 1e-6 && fails < 6; it++) {
    PetscCall(VecCopy(u, dc->uref));
    PetscCall(SNESSolve(snes, NULL, u));
    PetscCall(SNESGetConvergedReason(snes, &reason));
    PetscCall(PetscInfo(snes, "pseudo-step %d: alpha %g, %s\n", (int)it, (double)dc->alpha,
                        reason > 0 ? "converged" : "failed"));
    if (reason > 0) {
      dc->alpha *= 0.5, fails = 0;
      (*pseudo_steps)++;
    } else {
      PetscCall(VecCopy(dc->uref, u));
      dc->alpha *= 4.0, fails++;
    }
  }
  PetscCall(SNESSetFunction(snes, NULL, dc->f, dc->fctx));
  PetscCall(SNESSetJacobian(snes, NULL, NULL, dc->jac, dc->jctx));
  /* the undamped problem decides */
  PetscCall(VecCopy(u, dc->uref));
  PetscCall(SNESSolve(snes, NULL, u));
  PetscCall(SNESGetConvergedReason(snes, &reason));
  if (reason > 0)
    *ok = PETSC_TRUE;
  else
    PetscCall(VecCopy(dc->uref, u));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphPseudoTransientSolve(SNES snes, Vec u, PetscInt mask_field,
                                           PetscInt max_steps, PetscBool *ok,
                                           PetscInt *pseudo_steps)
{
  damp_ctx dc;
  Mat J, P;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  *pseudo_steps = 0;
  PetscCall(PetscMemzero(&dc, sizeof dc));
  PetscCall(SNESGetFunction(snes, NULL, &dc.f, &dc.fctx));
  PetscCall(SNESGetJacobian(snes, &J, &P, &dc.jac, &dc.jctx));
  PetscCall(VecDuplicate(u, &dc.uref));
  PetscCall(VecDuplicate(u, &dc.d));
  PetscCall(VecDuplicate(u, &dc.tmp));
  /* an error inside is returned after the clean-up, not instead of it */
  const PetscErrorCode ierr =
      pseudo_body(snes, u, &dc, J, P, mask_field, max_steps, ok, pseudo_steps);
  PetscCall(SNESSetFunction(snes, NULL, dc.f, dc.fctx));
  PetscCall(SNESSetJacobian(snes, NULL, NULL, dc.jac, dc.jctx));
  PetscCall(VecDestroy(&dc.uref));
  PetscCall(VecDestroy(&dc.d));
  PetscCall(VecDestroy(&dc.tmp));
  PetscFunctionReturn(ierr);
}

/* A predictor solve (tangent, curvature) with the Newton step's KSP. With
 * a Krylov solver it only needs the accuracy of a predictor: its error
 * moves Newton's start, not the converged state, and at the Newton steps'
 * rtol these solves were the longest of the sweep (228 GMRES iterations
 * against 84-112 for Newton's on the 28k-unknown full disk:
 * docs/performance.md), so -demorph_predictor_rtol (default 1e-4) applies
 * there; a direct solve (preonly) is unchanged. */
static PetscErrorCode predictor_solve(KSP ksp, Vec b, Vec x)
{
  KSPType kt;
  PetscReal rtol, atol, dtol, prtol = 1e-4;
  PetscInt maxit;
  PetscFunctionBeginUser;
  PetscCall(KSPGetType(ksp, &kt));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-demorph_predictor_rtol", &prtol, NULL));
  if (!kt || !strcmp(kt, KSPPREONLY) || prtol <= 0) {
    PetscCall(KSPSolve(ksp, b, x));
    PetscFunctionReturn(0);
  }
  PetscCall(KSPGetTolerances(ksp, &rtol, &atol, &dtol, &maxit));
  PetscCall(KSPSetTolerances(ksp, PetscMax(rtol, prtol), atol, dtol, maxit));
  PetscErrorCode ierr = KSPSolve(ksp, b, x);
  PetscCall(KSPSetTolerances(ksp, rtol, atol, dtol, maxit));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* du/dload at a converged state from the KSP's factorisation of J there:
 * J du/dload = -dR/dload; *rlnorm = |dR/dload| */
static PetscErrorCode tangent_solve(SNES snes, KSP ksp, Vec u, PetscReal load,
                                    dm_setload_fn setload, void *ctx, Vec t, PetscReal *rlnorm,
                                    PetscBool *ok)
{
  KSPConvergedReason kr;
  PetscFunctionBeginUser;
  PetscCall(DemorphLoadDerivative(snes, u, load, setload, ctx, t));
  PetscCall(VecNorm(t, NORM_2, rlnorm));
  PetscCall(predictor_solve(ksp, t, t));
  PetscCall(KSPGetConvergedReason(ksp, &kr));
  PetscCall(VecScale(t, -1.0));
  *ok = kr >= 0 ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

/* d2u/dload2 at a converged state (u, load) with tangent t, with the
 * KSP's factorisation of J there: differentiating R(u(l), l) = 0 twice,
 * J u'' = -d2/de2 R(u + e t, l + e) at e = 0, the second derivative along
 * the tangent taken as a central difference of step e (the next load step:
 * it averages the curvature over the step the predictor covers). */
static PetscErrorCode curvature(SNES snes, KSP ksp, Vec u, PetscReal load, Vec t, PetscReal e,
                                dm_setload_fn setload, void *ctx, Vec a, PetscBool *ok)
{
  Vec x, F;
  KSPConvergedReason kr;
  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(u, &x));
  PetscCall(VecDuplicate(u, &F));
  PetscCall(VecWAXPY(x, e, t, u));
  PetscCall(setload(ctx, load + e));
  PetscCall(SNESComputeFunction(snes, x, a));
  PetscCall(VecWAXPY(x, -e, t, u));
  PetscCall(setload(ctx, load - e));
  PetscCall(SNESComputeFunction(snes, x, F));
  PetscCall(VecAXPY(a, 1.0, F));
  PetscCall(setload(ctx, load));
  PetscCall(SNESComputeFunction(snes, u, F));
  PetscCall(VecAXPY(a, -2.0, F));
  PetscCall(VecScale(a, -1.0 / (e * e)));
  PetscCall(predictor_solve(ksp, a, a));
  PetscCall(KSPGetConvergedReason(ksp, &kr));
  *ok = kr >= 0 ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&F));
  PetscFunctionReturn(0);
}

/* A trial state of a location in a voltage continuation: Newton at the
 * interpolated voltage from the interpolated ends (plain Newton: the
 * inertia comes from its last factorisation) */
typedef struct {
  SNES snes;
  work_ctx *wc;
  Vec u0, u1;
  PetscReal l0, l1;
  dm_setload_fn setload;
  void *ctx;
} vtrial_ctx;

static PetscErrorCode vtrial(void *ctx, PetscReal t, Vec u, PetscReal *load, PetscInt *nfact,
                             PetscBool *ok)
{
  vtrial_ctx *tc = ctx;
  SNESConvergedReason reason;
  const PetscInt f0 = tc->wc->nfact;
  PetscFunctionBeginUser;
  PetscCall(VecCopy(tc->u0, u));
  PetscCall(VecAXPBY(u, t, 1 - t, tc->u1));
  *load = tc->l0 + t * (tc->l1 - tc->l0);
  PetscCall(tc->setload(tc->ctx, *load));
  tc->wc->fref = 0;
  PetscCall(SNESSolve(tc->snes, NULL, u));
  PetscCall(SNESGetConvergedReason(tc->snes, &reason));
  *ok = reason > 0 ? PETSC_TRUE : PETSC_FALSE;
  if (*ok && tc->wc->nfact == f0) {
    Mat J, P;
    KSP ksp;
    PetscCall(SNESGetJacobian(tc->snes, &J, &P, NULL, NULL));
    PetscCall(SNESGetKSP(tc->snes, &ksp));
    PetscCall(SNESComputeJacobian(tc->snes, u, J, P));
    PetscCall(KSPSetOperators(ksp, J, P));
    PetscCall(KSPSetUp(ksp));
  }
  *nfact = tc->wc->nfact - f0;
  PetscFunctionReturn(0);
}

/* Factorise the Jacobian at (u, load) through the counted wrapper */
static PetscErrorCode refactor(SNES snes, Vec u, PetscReal load, dm_setload_fn setload, void *ctx)
{
  Mat J, P;
  KSP ksp;
  PetscFunctionBeginUser;
  PetscCall(setload(ctx, load));
  PetscCall(SNESGetJacobian(snes, &J, &P, NULL, NULL));
  PetscCall(SNESGetKSP(snes, &ksp));
  PetscCall(SNESComputeJacobian(snes, u, J, P));
  PetscCall(KSPSetOperators(ksp, J, P));
  PetscCall(KSPSetUp(ksp));
  PetscFunctionReturn(0);
}

/* After an accepted step from (u0, l0) to (u, l1): locate a change of the
 * inertia (the KSP holds the last factorisation of the step) and report it;
 * the KSP holds the factorisation at u on return when one was located. */
static PetscErrorCode locate_voltage(work_ctx *wc, SNES snes, const dm_continuation *c, Vec u0,
                                     PetscReal l0, Vec u, PetscReal l1, dm_setload_fn setload,
                                     void *ctx, PetscInt nphi, PetscInt *prev_modes,
                                     PetscInt *ncrit)
{
  PetscInt neg;
  PetscFunctionBeginUser;
  PetscCall(DemorphInertia(snes, &neg));
  if (neg < 0) PetscFunctionReturn(0);
  const PetscInt modes = neg - nphi, m0 = *prev_modes;
  const PetscBool changed =
      m0 >= 0 && modes != m0 &&
      ((modes == 0) != (m0 == 0) || (modes <= c->locate_modes && m0 <= c->locate_modes));
  *prev_modes = modes;
  if (!changed || *ncrit >= c->max_critical) PetscFunctionReturn(0);
  Vec ucrit, z, ut;
  PetscReal lc, rate = wc->rate;
  dm_critical crit;
  const PetscInt f0 = wc->nfact;
  vtrial_ctx tc = {snes, wc, u0, u, l0, l1, setload, ctx};
  PetscCall(VecDuplicate(u, &ucrit));
  PetscCall(VecDuplicate(u, &z));
  PetscCall(VecDuplicate(u, &ut));
  PetscCall(VecCopy(u, ut)); /* SNESSolve in the trials works on its own vector */
  wc->rate = 0;
  /* SNESComputeJacobian honours the lag the modified Newton left (-1:
   * never): every Jacobian of the location is computed */
  PetscCall(SNESSetLagJacobian(snes, 1));
  /* the end's inertia from the last factorisation may be a chord step's:
   * refactorise there */
  PetscCall(refactor(snes, u, l1, setload, ctx));
  PetscCall(DemorphInertia(snes, &neg));
  *prev_modes = neg - nphi;
  PetscCall(DemorphLocateCritical(snes, c->mask_field, nphi, vtrial, &tc, u0, l0, ut, l1,
                                  PETSC_FALSE, c->locate_factorizations - 2, setload, ctx, ucrit,
                                  &lc, z, &crit));
  wc->rate = rate;
  (*ncrit)++;
  if (c->critical) {
    dm_path_point p;
    PetscCall(PetscMemzero(&p, sizeof p));
    p.load = lc, p.critical = PETSC_TRUE, p.negative = crit.negative;
    p.modes = crit.negative - nphi, p.stable = *prev_modes == 0;
    p.kind = (PetscInt)crit.kind, p.eigenvalue = crit.eigenvalue, p.load_cosine = crit.load_cosine;
    p.tangent_cosine = crit.tangent_cosine;
    p.modes_before = crit.modes_before, p.modes_after = crit.modes_after, p.mode = z;
    p.factorizations = crit.factorizations + 2, p.dload_ds = 1;
    PetscCall(DemorphCharge(snes, ucrit, lc, setload, ctx, &p.charge, NULL));
    PetscCall(c->critical(ctx, &p, ucrit));
  }
  PetscCall(PetscInfo(snes, "critical point (%s) at load %g, %d factorisations\n",
                      dm_critical_kind_name(crit.kind), (double)lc, (int)(wc->nfact - f0)));
  PetscCall(refactor(snes, u, l1, setload, ctx)); /* back at the accepted state */
  wc->factored = PETSC_TRUE;
  PetscCall(SNESSetLagJacobian(snes, -2)); /* the next step's first iteration computes it */
  PetscCall(VecDestroy(&ucrit));
  PetscCall(VecDestroy(&z));
  PetscCall(VecDestroy(&ut));
  PetscFunctionReturn(0);
}

/* The work vectors of one continuation run (NULL when the predictor does
 * not need them) */
typedef struct {
  Vec ubak, uprev, dudl, d2u, dudl_prev;
} cont_work;

/* The steps; DemorphContinuationRun owns the work vectors and puts the
 * SNES callbacks back, on an error too. */
static PetscErrorCode continuation_body(work_ctx *wc, const cont_work *w, SNES snes, Vec u,
                                        const dm_continuation *c, PetscReal from, PetscReal to,
                                        PetscInt nstops, const PetscReal *stops,
                                        dm_setload_fn setload, dm_accept_fn accept, void *ctx,
                                        PetscReal *reached, PetscBool *ok)
{
  Vec ubak = w->ubak, uprev = w->uprev, dudl = w->dudl, d2u = w->d2u, dudl_prev = w->dudl_prev;
  PetscReal load = from, h = c->step, prev_load = from, rlnorm = 0;
  PetscBool have_prev = PETSC_FALSE, have_tangent = PETSC_FALSE, have_curv = PETSC_FALSE;
  const PetscBool tangent =
      c->predictor == DM_PREDICT_TANGENT || c->predictor == DM_PREDICT_QUADRATIC;
  const PetscBool quadratic = c->predictor == DM_PREDICT_QUADRATIC;
  PetscInt next = 0;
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
  wc->eta_max = 0, wc->eta_min = 0;
  {
    KSPType kt;
    PetscCall(KSPGetType(ksp, &kt));
    if (kt && strcmp(kt, KSPPREONLY))
      PetscCall(PetscOptionsGetReal(NULL, NULL, "-demorph_ksp_rtol_max", &wc->eta_max, NULL));
  }
  if (tangent && c->start_factored) {
    /* the start's tangent and curvature with its factorisation (from rest
     * the tangent is zero and the curvature is the whole predictor) */
    PetscCall(tangent_solve(snes, ksp, u, load, setload, ctx, dudl, &rlnorm, &have_tangent));
    if (have_tangent && quadratic && to > load)
      PetscCall(curvature(snes, ksp, u, load, dudl, PetscMin(h, to - load), setload, ctx, d2u,
                          &have_curv));
  }
  PetscInt nphi = 0, prev_modes = -1, ncrit = 0;
  if (c->critical) {
    PetscInt neg = -1;
    PetscCall(DemorphFreeDofsOutside(snes, c->mask_field, &nphi));
    if (c->start_factored) PetscCall(DemorphInertia(snes, &neg));
    prev_modes = neg < 0 ? -1 : neg - nphi;
  }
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
      /* and the second-order term: the first-order one leaves a residual
       * 20x larger in the paper sweep, and Newton needs a step more */
      if (have_curv) PetscCall(VecAXPY(u, 0.5 * (trial - load) * (trial - load), d2u));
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
      if (c->critical)
        PetscCall(locate_voltage(wc, snes, c, ubak, prev_load, u, load, setload, ctx, nphi,
                                 &prev_modes, &ncrit));
      if (dudl && wc->factored) {
        /* with the last factorisation (this solve's; after chord steps a few
         * iterates old): one solve and two residuals, no factorisation */
        const PetscBool had = have_tangent;
        if (quadratic && had) PetscCall(VecCopy(dudl, dudl_prev));
        PetscCall(tangent_solve(snes, ksp, u, load, setload, ctx, dudl, &rlnorm, &have_tangent));
        /* d2u/dload2 from the last two tangents: free, O(step) accurate */
        have_curv = quadratic && had && have_tangent;
        if (have_curv)
          PetscCall(VecAXPBYPCZ(d2u, 1.0 / (load - prev_load), -1.0 / (load - prev_load), 0.0, dudl,
                                dudl_prev));
      } else
        have_tangent = have_curv = PETSC_FALSE;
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
            have_tangent = have_curv = PETSC_FALSE;
            load = target;
            if (c->critical) {
              /* no location across a jump: count from the state after it */
              PetscInt neg;
              PetscCall(DemorphInertia(snes, &neg));
              prev_modes = neg < 0 ? -1 : neg - nphi;
            }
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
  cont_work w = {NULL, NULL, NULL, NULL, NULL};
  work_ctx wc;
  const PetscBool tangent =
      c->predictor == DM_PREDICT_TANGENT || c->predictor == DM_PREDICT_QUADRATIC;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  PetscCall(PetscMemzero(&wc, sizeof wc));
  PetscCall(SNESSetUp(snes));
  PetscCall(SNESGetJacobian(snes, NULL, NULL, &wc.jac, &wc.jctx));
  PetscCall(VecDuplicate(u, &w.ubak));
  PetscCall(VecDuplicate(u, &w.uprev));
  if (tangent) PetscCall(VecDuplicate(u, &w.dudl));
  if (c->predictor == DM_PREDICT_QUADRATIC) {
    PetscCall(VecDuplicate(u, &w.d2u));
    PetscCall(VecDuplicate(u, &w.dudl_prev));
  }
  /* an error (a bad solver option at the first factorisation, say) is
   * returned after the clean-up, not instead of it */
  const PetscErrorCode ierr = continuation_body(&wc, &w, snes, u, c, from, to, nstops, stops,
                                                setload, accept, ctx, reached, ok);
  PetscCall(SNESSetJacobian(snes, NULL, NULL, wc.jac, wc.jctx));
  PetscCall(SNESSetConvergenceTest(snes, SNESConvergedDefault, NULL, NULL));
  PetscCall(SNESSetLagJacobian(snes, 1));
  PetscCall(VecDestroy(&w.dudl));
  PetscCall(VecDestroy(&w.d2u));
  PetscCall(VecDestroy(&w.dudl_prev));
  PetscCall(VecDestroy(&w.ubak));
  PetscCall(VecDestroy(&w.uprev));
  PetscFunctionReturn(ierr);
}
