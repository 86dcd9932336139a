/* Table-driven options on top of the PETSc options database.
 *
 * One table per module describes each option once: its name, type, default,
 * unit and help. The same table fills a struct (by offset), prints
 * `demorph <cmd> -help`, and is what the unused-option check compares
 * against. Values are parsed here (not by PETSc) so that a bad value gets a
 * message naming the option and what is allowed. */
#ifndef DEMORPH_OPTIONS_H
#define DEMORPH_OPTIONS_H

#include "demorph/error.h"

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DM_LIST_MAX 64
#define DM_STR_MAX 256

typedef enum { DM_OPT_REAL, DM_OPT_INT, DM_OPT_BOOL, DM_OPT_STRING, DM_OPT_REALLIST } dm_opt_type;

typedef struct {
  int n;
  double v[DM_LIST_MAX];
} dm_reallist;

typedef struct {
  const char *name; /* without the leading dash */
  dm_opt_type type;
  size_t offset; /* into the struct being filled: double, int, int, char[DM_STR_MAX], dm_reallist */
  const char *def;     /* default as the user would type it ("" = empty) */
  const char *unit;    /* "m", "Pa", "V", "-" */
  const char *choices; /* "a|b|c" for a closed set of strings, else NULL */
  const char *help;
} dm_optspec;

typedef struct {
  const char *title; /* section heading in -help */
  const dm_optspec *specs;
  size_t n;
} dm_optgroup;

/* Fill obj from defaults, then from the options database. DM_ERR_INPUT with
 * a message naming the option for unparsable values or unknown choices. */
dm_status dm_options_read(const dm_optgroup *g, void *obj);
/* Defaults only, without the options database. */
dm_status dm_options_defaults(const dm_optgroup *g, void *obj);
void dm_options_help(FILE *out, const dm_optgroup *g);
/* Error naming every option given but never read by the command. */
dm_status dm_options_check_unused(void);
/* The same, skipping PETSc's prefixes (-snes_, -ksp_, -pc_, -log_, ...) that
 * solver objects may still read while they run; check those afterwards. */
dm_status dm_options_check_unused_ex(int skip_petsc);

/* Parsing helpers (also used for CSV cells). Return 0 on success. */
int dm_parse_real(const char *s, double *v);
int dm_parse_int(const char *s, int *v);

#ifdef __cplusplus
}
#endif
#endif
