/* Force map of the closed-form cone on an N x N grid (default 1000 x 1000):
 * best of 5 wall times, model evaluation only (no file output). */
#include "demorph/cone.h"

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
  const int n = argc > 1 ? atoi(argv[1]) : 1000;
  dm_actuator *a = malloc(sizeof *a);
  dm_cone c;
  dm_actuator_defaults(a);
  const char *models[2] = {"neohookean", "gent"};
  double *v = malloc(sizeof(double) * n), *d = malloc(sizeof(double) * n);
  double *F = malloc(sizeof(double) * (size_t)n * n);
  for (int i = 0; i < n; i++) v[i] = 2500.0 * i / (n - 1), d[i] = 10e-3 * i / (n - 1);
  for (int m = 0; m < 2; m++) {
    snprintf(a->elastomer.model, sizeof a->elastomer.model, "%s", models[m]);
    dm_cone_init(&c, a);
    double best = 1e30;
    for (int rep = 0; rep < 5; rep++) {
      const double t = now();
      if (dm_cone_forcemap(&c, n, v, n, d, F)) return 1;
      const double dt = now() - t;
      if (dt < best) best = dt;
    }
    printf("forcemap %s %dx%d: %.2f ms (F[end] = %.4f N)\n", models[m], n, n, 1e3 * best,
           F[(size_t)n * n - 1]);
  }
  free(v), free(d), free(F), free(a);
  return 0;
}
