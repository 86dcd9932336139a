/* Load continuation around a SNES: adaptive steps, cutback on failure,
 * growth after easy steps; a step is accepted only when SNES converged. */
#ifndef DEMORPH_SOLVE_H
#define DEMORPH_SOLVE_H

#include <petscsnes.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Sets the load (e.g. the electrode voltage) before a solve. */
typedef PetscErrorCode (*dm_setload_fn)(void *ctx, PetscReal load);
/* Called after each accepted step (progress lines, outputs). */
typedef PetscErrorCode (*dm_accept_fn)(void *ctx, PetscReal load, PetscInt its, Vec u);

typedef struct {
  PetscReal step;      /* first and largest step */
  PetscReal min_step;  /* give up below this */
  PetscInt easy_its;   /* a step converged in at most this many iterations grows */
  PetscReal growth;    /* step growth factor after an easy step */
  PetscReal cut;       /* step reduction after a failure */
  PetscBool damping;   /* pass limit points by pseudo-transient damping */
  PetscInt mask_field; /* the field whose dofs are damped (displacement) */
  PetscInt max_pseudo; /* most damped solves per limit point (a snap to a distant
                          branch took 62 in tests/test_fem_snap.c) */
} dm_continuation;

void dm_continuation_defaults(dm_continuation *c, PetscReal step);

/* March the load from `from` to `to` (from < to), stopping on each of the
 * nstops values in stops (ascending) exactly. u holds the start and, on
 * return, the last converged state; *reached the load it belongs to
 * (== to on success). *ok = PETSC_FALSE when the step fell below min_step. */
/* Pseudo-transient continuation at a fixed load (Kelley-Keyes): solve
 * F(u) + alpha d (u - u_prev) = 0 with d the displacement part of |diag J|,
 * alpha halved after each converged pseudo-step, then the undamped F(u) = 0
 * from the result. *ok when that final undamped solve converged; the damping
 * never enters an accepted state. */
PetscErrorCode DemorphPseudoTransientSolve(SNES snes, Vec u, PetscInt mask_field,
                                           PetscInt max_steps, PetscBool *ok,
                                           PetscInt *pseudo_steps);

PetscErrorCode DemorphContinuationRun(SNES snes, Vec u, const dm_continuation *c, PetscReal from,
                                      PetscReal to, PetscInt nstops, const PetscReal *stops,
                                      dm_setload_fn setload, dm_accept_fn accept, void *ctx,
                                      PetscReal *reached, PetscBool *ok);

#ifdef __cplusplus
}
#endif
#endif
