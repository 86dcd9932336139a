/* Shared pieces of the demorph subcommands. */
#ifndef DEMORPH_APP_CLI_H
#define DEMORPH_APP_CLI_H

#include "demorph/error.h"
#include "demorph/field.h"
#include "demorph/mesh.h"
#include "demorph/options.h"
#include "demorph/scan.h"
#include "demorph/stiffeners.h"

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
/* Syntax check of a YAML options file's text before PETSc reads it: 0 if
 * fine, else 1 with "file:line:column: problem" in msg. */
int dm_cli_check_yaml_text(const char *path, const char *text, size_t len, char *msg, size_t n);
int dm_cli_is_yaml_name(const char *path);
/* The options file as main reads it before PETSc: a regular text file of at
 * most 1 MiB without NUL bytes or lines over 65536 characters, YAML (by its
 * .yaml/.yml name) or PETSc's "-name value" lines. 0 if fine, else 1 with
 * "file:line: problem" in msg. */
int dm_cli_check_options_file(const char *path, char *msg, size_t n);
/* Read a whole file of at most max bytes (dm_input_slurp); 1 with msg on error. */
int dm_cli_slurp(const char *path, size_t max, char **text, size_t *n, char *msg, size_t nmsg);
/* PETSc's message for its last error, on one line. */
const char *dm_cli_petsc_message(void);
/* A PETSc error code as a status: an error about option values (unknown
 * type, bad number, unsupported choice, mesh too large) is DM_ERR_INPUT with
 * one line naming the option whose value PETSc quotes; others DM_ERR_SYSTEM. */
dm_status dm_cli_petsc_status(int ierr, const char *when);
/* The positional inputs and options files, which must not lie in the
 * output folder (its contents are replaced at the end of the run). */
void dm_cli_set_inputs(int n, const char *const *in, int nfiles, const char *const *files);
double dm_cli_wtime(void);
/* "results in DIR/ (...)" on stdout from the list of files written, one
 * entry per kind: a per-voltage name (profile_1000V.csv) shows as
 * profile_*V.csv; summary.txt last. */
void dm_cli_print_results(const char *dir, int nf, const char *const *files);

/* The stiffener pattern a run was given (-stiffeners_file, -stiffeners_gcode
 * or the -rings_* options). Axisymmetric: as concentric rings into a (a
 * pattern that is not concentric rings is an input error). 3D: as segments
 * (caller frees *seg), after checking the mirror symmetry -symmetry asks
 * for; name gets the pattern file's base name ("" for the rings). */
dm_status dm_cli_pattern_axisym(dm_actuator *a);
dm_status dm_cli_pattern_segments3d(const dm_actuator *a, const dm_meshopts *mo, int *nseg,
                                    dm_segment **seg, char *name, size_t len);

/* A height map in any layout `demorph curvature` reads (x,y,z points or a
 * grid, columns named with their units, or an r,z profile revolved) onto a
 * grid of spacing h mm (0: the file's own). Lengths in mm; kind describes
 * the layout for summaries. */
dm_status dm_cli_load_heightmap(const char *path, double h, dm_grid *g, char *kind, size_t nk);

/* demorph design -dimension 3 (app/cmd_design3d.c): the options it shares
 * with the axisymmetric design, read there. */
typedef struct {
  const char *shape, *profile, *vars;
  double height, width, voltage;
  int max_it;                  /* -design_max_it: TAO iterations of the FE refinement */
  const dm_breakdown_opts *bd; /* -elastomer_breakdown_field (Eb = 0: none) */
  double bmargin;              /* -design_breakdown_margin */
} dm_design3d_common;
extern const dm_optgroup dm_design3d_options;
int dm_cli_design3d(dm_actuator *a, const dm_meshopts *mo, const dm_design3d_common *c,
                    const dm_outopts *out, double t0);

extern const dm_command dm_cmd_cone;
extern const dm_command dm_cmd_compare;
extern const dm_command dm_cmd_fit_material;
extern const dm_command dm_cmd_fit_permittivity;
extern const dm_command dm_cmd_curvature;
extern const dm_command dm_cmd_simulate;
extern const dm_command dm_cmd_forcemap;
extern const char dm_simulate_notes[]; /* simulate -help: the PETSc options that matter */
extern const dm_command dm_cmd_sweep;
extern const dm_command dm_cmd_paper;
extern const dm_command dm_cmd_design;
extern const dm_command dm_cmd_export_abaqus;
extern const dm_command dm_cmd_run_inp;

#endif
