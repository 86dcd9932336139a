#include "gent.h"

#include <math.h>

static dm_status gent_iso(const dm_params *p, double I1b, double I2b, double *w, double dw[2],
                          double d2w[3])
{
  (void)I2b;
  const double g = 1.0 - (I1b - 3.0) / p->jlim;
  if (!(g > 0.0))
    return dm_error_set(DM_ERR_DOMAIN,
                        "Gent model at its locking stretch: I1bar - 3 = %g reaches J_lim = %g",
                        I1b - 3.0, p->jlim);
  *w = -0.5 * p->mu * p->jlim * log(g);
  dw[0] = 0.5 * p->mu / g;
  dw[1] = 0.0;
  d2w[0] = 0.5 * p->mu / (p->jlim * g * g);
  d2w[1] = d2w[2] = 0.0;
  return DM_OK;
}

static dm_status gent_check(const dm_params *p)
{
  if (!(p->jlim > 0.0) || !isfinite(p->jlim))
    return dm_error_set(DM_ERR_INPUT, "Gent J_lim must be > 0 (got %g)", p->jlim);
  return DM_OK;
}

const dm_model dm_model_gent = {
    "gent", "nearly incompressible Gent, -mu Jlim/2 ln(1-(I1bar-3)/Jlim)", gent_iso, 0, gent_check};
