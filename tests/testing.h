/* Minimal assertion helpers: every check compares a number against a
 * tolerance and reports both, so a failure says by how much. */
#ifndef DEMORPH_TESTING_H
#define DEMORPH_TESTING_H
#include <math.h>
#include <stdio.h>

static int t_failures = 0, t_checks = 0;

#define CHECK_CLOSE(got, want, tol)                                                                \
  do {                                                                                             \
    const double g_ = (got), w_ = (want), t_ = (tol);                                              \
    t_checks++;                                                                                    \
    if (!(fabs(g_ - w_) <= t_)) {                                                                  \
      t_failures++;                                                                                \
      fprintf(stderr, "%s:%d: %s = %.12g, want %.12g (tol %.3g, off %.3g)\n", __FILE__, __LINE__,  \
              #got, g_, w_, t_, fabs(g_ - w_));                                                    \
    }                                                                                              \
  } while (0)

#define CHECK_REL(got, want, rtol) CHECK_CLOSE(got, want, (rtol)*fabs(want))

#define CHECK(cond)                                                                                \
  do {                                                                                             \
    t_checks++;                                                                                    \
    if (!(cond)) {                                                                                 \
      t_failures++;                                                                                \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                     \
    }                                                                                              \
  } while (0)

#define TEST_DONE()                                                                                \
  do {                                                                                             \
    printf("%d checks, %d failed\n", t_checks, t_failures);                                        \
    return t_failures ? 1 : 0;                                                                     \
  } while (0)

/* Deterministic uniform random numbers in [0,1) (xorshift64*). */
static unsigned long long t_rng = 0x9E3779B97F4A7C15ull;
static inline double t_rand(void)
{
  t_rng ^= t_rng >> 12;
  t_rng ^= t_rng << 25;
  t_rng ^= t_rng >> 27;
  return (double)((t_rng * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}
#endif
