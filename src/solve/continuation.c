#include "demorph/solve.h"

void dm_continuation_defaults(dm_continuation *c, PetscReal step)
{
  c->step = step;
  c->min_step = step / 1024;
  c->easy_its = 4;
  c->growth = 1.5;
  c->cut = 0.5;
}

PetscErrorCode DMContinuationRun(SNES snes, Vec u, const dm_continuation *c, PetscReal from,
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
