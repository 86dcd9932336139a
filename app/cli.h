/* Shared pieces of the demorph subcommands. */
#ifndef DEMORPH_APP_CLI_H
#define DEMORPH_APP_CLI_H

#include "demorph/error.h"
#include "demorph/options.h"

#include <stdio.h>

typedef struct {
  const char *name;
  const char *summary;
  const char *usage;                /* positional arguments, if any */
  const dm_optgroup *const *groups; /* NULL-terminated, for -help */
  int (*run)(int npos, char **pos);
} dm_command;

/* Output options every command takes. */
typedef struct {
  char output_dir[DM_STR_MAX];
  int plots;
} dm_outopts;
extern const dm_optgroup dm_output_options;

/* Read the output options; an empty -output_dir becomes results/<cmd>. */
dm_status dm_cli_read_output(const char *cmd, dm_outopts *o);
/* Print "demorph <cmd>: error: ..." and map a status to an exit code. */
int dm_cli_fail(const char *cmd, dm_status st);
int dm_cli_rank(void);
/* Syntax check of a .yaml/.yml options file before PETSc reads it: 0 if fine,
 * else 1 with "file:line:column: problem" in msg. */
int dm_cli_check_yaml(const char *path, char *msg, size_t n);
double dm_cli_wtime(void);

extern const dm_command dm_cmd_cone;
extern const dm_command dm_cmd_fit_material;
extern const dm_command dm_cmd_fit_permittivity;
extern const dm_command dm_cmd_curvature;
extern const dm_command dm_cmd_simulate;
extern const char dm_simulate_notes[]; /* simulate -help: the PETSc options that matter */
extern const dm_command dm_cmd_sweep;

#endif
