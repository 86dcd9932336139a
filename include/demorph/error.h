/* Error reporting shared by every module.
 *
 * Pure-C modules (models, analytic, geometry validation) return a dm_status and
 * leave a human-readable message here; the CLI turns the status into the exit
 * code of INTERFACE.md (2 usage/input, 3 solve did not converge). */
#ifndef DEMORPH_ERROR_H
#define DEMORPH_ERROR_H

#include <stdarg.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  DM_OK = 0,
  DM_ERR_INPUT = 2,  /* invalid option, file or parameter: nothing written */
  DM_ERR_SOLVE = 3,  /* no equilibrium / no convergence: last valid state kept */
  DM_ERR_DOMAIN = 4, /* a model evaluated outside its domain (J <= 0, Gent lock) */
  DM_ERR_SYSTEM = 5  /* I/O or library failure */
} dm_status;

#if defined(__GNUC__)
#define DM_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define DM_PRINTF(a, b)
#endif

/* Record a message (overwrites the previous one) and return code. */
dm_status dm_error_set(dm_status code, const char *fmt, ...) DM_PRINTF(2, 3);
/* Prefix the current message with context ("option -x: ..."), keeping code. */
dm_status dm_error_prefix(dm_status code, const char *fmt, ...) DM_PRINTF(2, 3);
const char *dm_error_message(void);
void dm_error_clear(void);

#ifdef __cplusplus
}
#endif
#endif
