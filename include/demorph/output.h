/* Output files that never appear half-written, output folders that never mix
 * two runs.
 *
 * A file is written under a temporary name and renamed into place on commit.
 * A run (dm_run_open, done by the CLI when it reads -output_dir) writes all
 * its files into a staging folder next to the output folder, under a lock;
 * dm_run_commit replaces the folder's contents with them in one atomic
 * exchange at the end (exit 0, or exit 3 flagged in summary.txt), and
 * dm_run_discard (exit 1, 2) or a signal removes them, leaving the old
 * results as they were. While a run is open, dm_outfile_open and
 * dm_output_mkdir on its output folder go to the staging folder, so the
 * commands name only the output folder. */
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

/* Open a run on dir (created with its parents if missing): lock
 * PARENT/.BASE.lock, staging folder PARENT/.BASE.staging-XXXXXX (its path in
 * staging). DM_ERR_INPUT naming -output_dir if dir is not a folder, is a
 * mount point, holds files demorph did not write, or another run holds it. */
dm_status dm_run_open(const char *dir, char *staging, size_t n);
/* Other MPI ranks: write dir's files into the staging folder rank 0 opened. */
void dm_run_adopt(const char *dir, const char *staging);
/* The folder files for dir go to: the staging folder while dir's run is open. */
const char *dm_run_dir(const char *dir);
/* 1 if this process owns an open run. */
int dm_run_active(void);
/* Append the [run] section (status, exit code 0 or 3, unused options, files)
 * to summary.txt, then swap the staging folder into place and release the
 * lock. On failure (DM_ERR_SYSTEM) the old results are intact. */
dm_status dm_run_commit(const char *cmd, int code, const char *unused);
/* Remove the staging folder (and parents the run created), release the lock. */
void dm_run_discard(void);
/* SIGINT, SIGTERM, SIGHUP: remove the staging folder and the lock, print one
 * line, exit 128 + signal number (130, 143, 129). */
void dm_run_catch_signals(void);

#ifdef __cplusplus
}
#endif
#endif
