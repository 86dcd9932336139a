/* Ideal dielectric (D = eps E) through the electric enthalpy
 *   Omega_e(F, G) = -eps/2 J |F^-T G|^2.
 * Its stress is J sigma_Maxwell F^-T; it adds to the mechanical parts. */
#ifndef DEMORPH_MODELS_DIELECTRIC_IDEAL_H
#define DEMORPH_MODELS_DIELECTRIC_IDEAL_H
#include "demorph/model.h"

/* Finv is F^-1 (row-major, Finv[3J+i]), J = det F. Adds into out according
 * to flags (energy, P and D, tangents A, B, C); the tangents A and B only in
 * the rows/columns of the n components idx of F (see model.c). */
void dm_dielectric_ideal_add(double eps, const double Finv[9], double J, const double G[3],
                             unsigned flags, const int *idx, int n, dm_eval3 *out);
#endif
