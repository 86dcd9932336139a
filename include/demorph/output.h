/* Output files that never appear half-written: each file is written under a
 * temporary name in its target folder and renamed into place on commit. */
#ifndef DEMORPH_OUTPUT_H
#define DEMORPH_OUTPUT_H

#include "demorph/error.h"

#include <limits.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

typedef struct {
  FILE *f;
  char path[PATH_MAX]; /* final name */
  char tmp[PATH_MAX];  /* temporary name while writing */
} dm_outfile;

/* Create dir and its parents (mkdir -p). */
dm_status dm_output_mkdir(const char *dir);
/* Join dir/name into buf (DM_ERR_INPUT if too long). */
dm_status dm_output_path(char *buf, size_t n, const char *dir, const char *name);
/* Reserve a temporary file next to dir/name; o->f is open for writing
 * (NULL when open_stream = 0: the caller writes o->tmp through a library). */
dm_status dm_outfile_open(dm_outfile *o, const char *dir, const char *name, int open_stream);
/* Flush, check for write errors and rename into place. */
dm_status dm_outfile_commit(dm_outfile *o);
/* Drop the temporary file (error paths). */
void dm_outfile_abort(dm_outfile *o);

#ifdef __cplusplus
}
#endif
#endif
