#include "neohookean.h"

static dm_status nh_iso(const dm_params *p, double I1b, double I2b, double *w, double dw[2],
                        double d2w[3])
{
  (void)I2b;
  *w = 0.5 * p->mu * (I1b - 3.0);
  dw[0] = 0.5 * p->mu;
  dw[1] = 0.0;
  d2w[0] = d2w[1] = d2w[2] = 0.0;
  return DM_OK;
}

const dm_model dm_model_neohookean = {
    "neohookean", "nearly incompressible neo-Hookean, mu/2 (I1bar-3) + kappa (J-1)^2", nh_iso, 0,
    NULL};
