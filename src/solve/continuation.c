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

PetscErrorCode DemorphContinuationRun(SNES snes, Vec u, const dm_continuation *c, PetscReal from,
                                      PetscReal to, PetscInt nstops, const PetscReal *stops,
                                      dm_setload_fn setload, dm_accept_fn accept, void *ctx,
                                      PetscReal *reached, PetscBool *ok)
{
  Vec ubak, uprev;
  PetscReal load = from, h = c->step, prev_load = from;
  PetscBool have_prev = PETSC_FALSE;
  PetscInt next = 0;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(u, &ubak));
  PetscCall(VecDuplicate(u, &uprev));
  *ok = PETSC_TRUE;
  while (next < nstops && stops[next] <= from) next++;
  while (load < to - 1e-12 * PetscMax(1.0, PetscAbsReal(to))) {
    PetscReal trial = PetscMin(load + h, to);
    /* land exactly on requested loads */
    if (next < nstops && trial > stops[next]) trial = stops[next];
    PetscCall(VecCopy(u, ubak));
    /* secant predictor from the last two converged states: Newton then
     * starts on the branch instead of at the previous load */
    if (have_prev && load > prev_load) {
      const PetscReal s = (trial - load) / (load - prev_load);
      PetscCall(VecAXPBYPCZ(u, -s, s, 1.0, uprev, ubak)); /* u += s (u - uprev) */
    }
    PetscCall(setload(ctx, trial));
    SNESConvergedReason reason;
    PetscInt its;
    PetscCall(SNESSolve(snes, NULL, u));
    PetscCall(SNESGetConvergedReason(snes, &reason));
    PetscCall(SNESGetIterationNumber(snes, &its));
    if (reason > 0) {
      PetscCall(VecCopy(ubak, uprev));
      prev_load = load, have_prev = PETSC_TRUE;
      load = trial;
      while (next < nstops && stops[next] <= load * (1 + 1e-12)) next++; /* duplicates too */
      if (accept) PetscCall(accept(ctx, load, its, u));
      if (its <= c->easy_its) h = PetscMin(h * c->growth, c->step);
    } else {
      PetscCall(VecCopy(ubak, u));
      h *= c->cut;
      if (h < c->min_step) {
        /* a limit point (or a hard step): try to pass it at this load with
         * pseudo-transient damping; accept only the undamped solution */
        PetscBool passed = PETSC_FALSE;
        PetscInt np = 0;
        if (c->damping) {
          const PetscReal target = PetscMin(load + PetscMax(c->min_step, 0.25 * c->step), to);
          PetscCall(setload(ctx, target));
          PetscCall(
              DemorphPseudoTransientSolve(snes, u, c->mask_field, c->max_pseudo, &passed, &np));
          if (passed) {
            PetscCall(PetscInfo(snes, "passed %g by %d pseudo-transient steps\n", (double)target,
                                (int)np));
            PetscCall(VecCopy(ubak, uprev));
            prev_load = load, have_prev = PETSC_FALSE; /* no secant across a jump */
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
  PetscCall(VecDestroy(&ubak));
  PetscCall(VecDestroy(&uprev));
  PetscFunctionReturn(0);
}
