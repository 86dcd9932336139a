#include "mooney_rivlin.h"

#include <math.h>

static dm_status mr_iso(const dm_params *p, double I1b, double I2b, double *w, double dw[2],
                        double d2w[3])
{
  const double c1 = 0.5 * p->mu - p->c2;
  *w = c1 * (I1b - 3.0) + p->c2 * (I2b - 3.0);
  dw[0] = c1;
  dw[1] = p->c2;
  d2w[0] = d2w[1] = d2w[2] = 0.0;
  return DM_OK;
}

static dm_status mr_check(const dm_params *p)
{
  if (!isfinite(p->c2))
    return dm_error_set(DM_ERR_INPUT, "Mooney-Rivlin c2 must be finite (got %g)", p->c2);
  return DM_OK;
}

const dm_model dm_model_mooney_rivlin = {
    "mooney-rivlin", "nearly incompressible Mooney-Rivlin, c1 (I1bar-3) + c2 (I2bar-3)", mr_iso, 1,
    mr_check};
