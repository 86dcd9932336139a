/* Closed-form cone model of the paper (PHYSICS.md section 2), generalised to
 * every registered model: the sheet is in incompressible pure shear (hoop
 * stretch 1, rings), the field acts on the active fraction n/m of the stack,
 * and the free sheet minimises
 *     W(l) = pi R^2 m t0 Omega(diag(l, 1, 1/l), G = V/t0)  with eps -> eps n/m.
 * Equilibrium s(l) = dOmega/dl = 0; neo-Hookean gives l = (1 - E_hat^2)^-1/4.
 * A force F on the apex (opposing the actuation) adds F R sqrt(l^2 - 1). */
#ifndef DEMORPH_CONE_H
#define DEMORPH_CONE_H

#include "demorph/actuator.h"
#include "demorph/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const dm_model *model;
  dm_params p; /* elastomer, eps already scaled by n/m */
  double R, t0;
  int m, n;
} dm_cone;

typedef struct {
  double voltage; /* V */
  double ehat;    /* sqrt(n/m) sqrt(eps/mu) V/t0 */
  double stretch; /* radial (slant) stretch */
  double apex;    /* R sqrt(l^2 - 1), m */
  int iterations; /* root-finder iterations */
} dm_cone_state;

dm_status dm_cone_init(dm_cone *c, const dm_actuator *a);
double dm_cone_ehat(const dm_cone *c, double voltage);
/* Equilibrium at a voltage. DM_ERR_SOLVE (message says why) where the model
 * has no stable pure-shear equilibrium (neo-Hookean E_hat >= 1). */
dm_status dm_cone_solve(const dm_cone *c, double voltage, dm_cone_state *out);
/* Apex (m) at n voltages v (V, >= 0) in any order: what dm_cone_solve gives,
 * for many points at once (a fit's residual over 1e6 measured rows). One
 * exact solve at the largest voltage bounds the stable branch 1..l_top; since
 * Omega is quadratic in the field, the equilibrium field there is explicit,
 * G^2 = X(l) = -s_mech(l) / s_el(l), increasing along the stable branch. X and
 * dX/dl are tabulated on DM_CONE_TABLE stretches and each point's stretch
 * comes from inverting the cubic Hermite interpolant of X(l) (smooth in l,
 * also next to the limit point where l(V) is not). Small n, or a model whose
 * stress is not quadratic in the field, get one exact solve per point.
 * DM_ERR_SOLVE (dm_cone_solve's message) if the largest voltage has no
 * stable equilibrium. */
enum { DM_CONE_TABLE = 2048 };
dm_status dm_cone_apex_many(const dm_cone *c, int n, const double *v, double *apex);
/* Height of the top surface above the rim at deformed radius r (m). */
double dm_cone_profile_z(const dm_cone *c, const dm_cone_state *s, double r);
/* Apex force (N) at a voltage and an imposed apex displacement dz (m). */
dm_status dm_cone_force(const dm_cone *c, double voltage, double dz, double *force);
/* Force map F[i*nd + j] at voltages v[0..nv-1] and displacements d[0..nd-1].
 * Omega is quadratic in the field, so s(l; V) = s_mech(l) + V^2 s_el(l): two
 * kernel calls per displacement, then arithmetic. */
dm_status dm_cone_forcemap(const dm_cone *c, int nv, const double *v, int nd, const double *d,
                           double *F);
/* Voltage where E_hat = 1 (the neo-Hookean limit), V. */
double dm_cone_limit_voltage(const dm_cone *c);

#ifdef __cplusplus
}
#endif
#endif
