/* Stiffener patterns: read, check, symmetry test and segments of the three
 * examples and of a generated toolpath of N rings as 2000-point polygons
 * (what a slicer writes), best of 3 runs each. Usage: bench_stiffeners
 * SRCDIR [N]. */
#include "demorph/stiffeners.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void run(const char *path, int gcode, const dm_actuator *a)
{
  double best[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  int ncurves = 0, nseg = 0, sym = 0;
  for (int rep = 0; rep < 3; rep++) {
    dm_pattern p;
    const double o[2] = {0, 0};
    double t[5];
    t[0] = now();
    dm_status st =
        gcode ? dm_pattern_read_gcode(path, o, 1.0, a, &p) : dm_pattern_read_yaml(path, a, &p);
    t[1] = now();
    if (!st) st = dm_pattern_check(&p, a);
    t[2] = now();
    if (st) {
      printf("%s: %s\n", path, dm_error_message());
      return;
    }
    sym = dm_pattern_is_symmetric(&p, 2, 1e-7) ? 2 : dm_pattern_is_symmetric(&p, 1, 1e-7);
    t[3] = now();
    dm_segment *s;
    if (!dm_pattern_segments(&p, 0.25e-3, &nseg, &s)) free(s);
    t[4] = now();
    for (int k = 0; k < 4; k++) best[k] = fmin(best[k], t[k + 1] - t[k]);
    ncurves = p.n;
    dm_pattern_free(&p);
  }
  const char *base = strrchr(path, '/');
  printf("%-16s %6d curves  read %8.4f s  check %8.4f s  symmetry (%s) %8.4f s  "
         "%7d segments of 0.25 mm %8.4f s\n",
         gcode  ? "toolpath"
         : base ? base + 1
                : path,
         ncurves, best[0], best[1],
         sym == 2 ? "quarter"
         : sym    ? "half"
                  : "none",
         best[2], nseg, best[3]);
}

int main(int argc, char **argv)
{
  const char *src = argc > 1 ? argv[1] : ".";
  const int nr = argc > 2 ? atoi(argv[2]) : 15;
  dm_actuator a;
  dm_actuator_defaults(&a);
  const char *ex[3] = {"oblique.yaml", "anticone.yaml", "segments.yaml"};
  for (int e = 0; e < 3; e++) {
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/%s", src, ex[e]);
    run(path, 0, &a);
  }
  char path[] = "/tmp/bench_stiffeners.XXXXXX";
  const int fd = mkstemp(path);
  FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
  if (!f) return 1;
  fprintf(f, "G21\nG90\nM82\nG92 E0\n");
  double e = 0;
  for (int k = 1; k <= nr; k++) {
    const double r = 14.85 * k / nr;
    fprintf(f, "G0 X%.4f Y0\n", r);
    for (int j = 1; j <= 2000; j++)
      fprintf(f, "G1 X%.4f Y%.4f E%.3f\n", r * cos(2 * M_PI * j / 2000),
              r * sin(2 * M_PI * j / 2000), e += 0.01);
  }
  fclose(f);
  run(path, 1, &a);
  remove(path);
  return 0;
}
