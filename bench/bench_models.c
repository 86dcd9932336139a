/* ns per pointwise evaluation (stress + all tangents) of each model, 3D and
 * axisymmetric. Usage: bench_models [N]  (default 1e6 evaluations). */
#include "demorph/model.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv)
{
  const long n = argc > 1 ? atol(argv[1]) : 1000000;
  const dm_params p = {1.0, 100.0, 5.7, 0.1, 1.0};
  const unsigned fl = DM_EVAL_STRESS | DM_EVAL_TANGENT;
  double sink = 0;
  printf("%-14s %12s %12s\n", "model", "3D ns/eval", "axisym ns/eval");
  for (size_t m = 0; m < dm_model_count(); m++) {
    const dm_model *mod = dm_model_at(m);
    dm_eval3 e;
    dm_evalax ea;
    double t = now();
    for (long i = 0; i < n; i++) {
      const double d = 1e-7 * (double)(i % 1000);
      const double F[9] = {1.1 + d, 0.05, 0.01, -0.02, 0.95, 0.03, 0.0, 0.02, 0.97 - d};
      const double G[3] = {0.1, 0.2, 0.5 + d};
      dm_model_eval3(mod, &p, F, G, fl, &e);
      sink += e.A[40];
    }
    const double t3 = (now() - t) / n * 1e9;
    t = now();
    for (long i = 0; i < n; i++) {
      const double d = 1e-7 * (double)(i % 1000);
      const double F[5] = {1.1 + d, 0.05, -0.02, 0.95, 0.97 - d}, G[2] = {0.1, 0.5 + d};
      dm_model_eval_axisym(mod, &p, F, G, fl, &ea);
      sink += ea.A[12];
    }
    const double ta = (now() - t) / n * 1e9;
    printf("%-14s %12.1f %12.1f\n", mod->name, t3, ta);
  }
  fprintf(stderr, "(checksum %g, %ld evaluations each)\n", sink, n);
  return 0;
}
