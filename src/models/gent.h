/* Nearly incompressible Gent:
 *   W_iso = -mu J_lim/2 ln(1 - (I1bar - 3)/J_lim).
 * Chains lock at I1bar - 3 = J_lim: evaluating there is a domain error with
 * a message, never a NaN. */
#ifndef DEMORPH_MODELS_GENT_H
#define DEMORPH_MODELS_GENT_H
#include "demorph/model.h"
extern const dm_model dm_model_gent;
#endif
