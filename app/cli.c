#include "cli.h"

#include <petscsys.h>
#include <string.h>

#define OFF(f) offsetof(dm_outopts, f)
static const dm_optspec output_specs[] = {
    {"output_dir", DM_OPT_STRING, OFF(output_dir), "", "-", NULL,
     "output folder, created if missing (default results/<command>)"},
    {"plots", DM_OPT_BOOL, OFF(plots), "true", "-", NULL, "write PNG figures"},
};
const dm_optgroup dm_output_options = {"Output", output_specs,
                                       sizeof output_specs / sizeof output_specs[0]};

dm_status dm_cli_read_output(const char *cmd, dm_outopts *o)
{
  dm_status st = dm_options_read(&dm_output_options, o);
  if (st) return st;
  if (!o->output_dir[0]) snprintf(o->output_dir, sizeof o->output_dir, "results/%s", cmd);
  return DM_OK;
}

int dm_cli_fail(const char *cmd, dm_status st)
{
  fprintf(stderr, "demorph %s: %s: %s\n", cmd, st == DM_ERR_SOLVE ? "not converged" : "error",
          dm_error_message());
  switch (st) {
  case DM_ERR_INPUT: return 2;
  case DM_ERR_SOLVE: return 3;
  default: return 1;
  }
}

int dm_cli_rank(void)
{
  PetscMPIInt r = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}

double dm_cli_wtime(void) { return MPI_Wtime(); }
