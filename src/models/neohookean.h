/* Nearly incompressible neo-Hookean (the paper's FE law):
 *   W_iso = mu/2 (I1bar - 3). */
#ifndef DEMORPH_MODELS_NEOHOOKEAN_H
#define DEMORPH_MODELS_NEOHOOKEAN_H
#include "demorph/model.h"
extern const dm_model dm_model_neohookean;
#endif
