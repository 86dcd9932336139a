#include "cli.h"

#include <petscsys.h>
#include <string.h>
#include <yaml.h>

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

double dm_cli_wtime(void)
{
  return MPI_Wtime();
}

int dm_cli_check_yaml(const char *path, char *msg, size_t n)
{
  const size_t len = strlen(path);
  const int is_yaml =
      (len > 5 && !strcmp(path + len - 5, ".yaml")) || (len > 4 && !strcmp(path + len - 4, ".yml"));
  if (!is_yaml) return 0;
  FILE *f = fopen(path, "rb");
  if (!f) {
    snprintf(msg, n, "cannot read '%s'", path);
    return 1;
  }
  yaml_parser_t p;
  yaml_event_t ev;
  int bad = 0, done = 0, depth = 0, top_mapping = -1;
  yaml_parser_initialize(&p);
  yaml_parser_set_input_file(&p, f);
  while (!done) {
    if (!yaml_parser_parse(&p, &ev)) {
      snprintf(msg, n, "%s:%zu:%zu: %s%s%s", path, (size_t)p.problem_mark.line + 1,
               (size_t)p.problem_mark.column + 1, p.problem ? p.problem : "syntax error",
               p.context ? " " : "", p.context ? p.context : "");
      bad = 1;
      break;
    }
    /* PETSc reads a mapping of options at the top of each document */
    if (depth == 0 && top_mapping < 0) {
      if (ev.type == YAML_MAPPING_START_EVENT)
        top_mapping = 1;
      else if (ev.type == YAML_SEQUENCE_START_EVENT || ev.type == YAML_SCALAR_EVENT)
        top_mapping = 0;
    }
    if (ev.type == YAML_MAPPING_START_EVENT || ev.type == YAML_SEQUENCE_START_EVENT) depth++;
    if (ev.type == YAML_MAPPING_END_EVENT || ev.type == YAML_SEQUENCE_END_EVENT) depth--;
    done = ev.type == YAML_STREAM_END_EVENT;
    yaml_event_delete(&ev);
  }
  if (!bad && top_mapping == 0) {
    snprintf(msg, n, "%s:1:1: the top level must be a mapping of options (key: value)", path);
    bad = 1;
  }
  yaml_parser_delete(&p);
  fclose(f);
  return bad;
}
