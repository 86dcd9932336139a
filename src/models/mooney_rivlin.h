/* Nearly incompressible Mooney-Rivlin:
 *   W_iso = c1 (I1bar - 3) + c2 (I2bar - 3),  c1 = mu/2 - c2,
 * so that mu stays the initial shear modulus 2 (c1 + c2). */
#ifndef DEMORPH_MODELS_MOONEY_RIVLIN_H
#define DEMORPH_MODELS_MOONEY_RIVLIN_H
#include "demorph/model.h"
extern const dm_model dm_model_mooney_rivlin;
#endif
