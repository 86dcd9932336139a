/* Boundary-value functions and a load setter shared by the FE tests. */
#ifndef DEMORPH_FEM_TESTING_H
#define DEMORPH_FEM_TESTING_H
#include <petscsys.h>

static inline PetscErrorCode zero(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                                  PetscScalar *u, void *ctx)
{
  for (PetscInt c = 0; c < Nc; c++) u[c] = 0.0;
  return 0;
}

/* u = *(PetscReal *)ctx: an electrode at the current voltage */
static inline PetscErrorCode volt(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                                  PetscScalar *u, void *ctx)
{
  u[0] = *(PetscReal *)ctx;
  return 0;
}

static inline PetscErrorCode set_phi(void *ctx, PetscReal v)
{
  *(PetscReal *)ctx = v;
  return 0;
}
#endif
