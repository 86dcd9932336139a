/* demorph: command dispatch. Each subcommand lives in its own file; this one
 * handles help, checks the options file, and brackets PETSc. */
#include "cli.h"
#include "demorph/blas.h"

#include <petscsys.h>
#include <stdlib.h>
#include <string.h>

#ifndef DEMORPH_VERSION
#define DEMORPH_VERSION "unknown"
#endif

static const dm_command *const commands[] = {&dm_cmd_cone,         &dm_cmd_simulate,
                                             &dm_cmd_fit_material, &dm_cmd_fit_permittivity,
                                             &dm_cmd_curvature,    &dm_cmd_sweep};
#define NCMD (sizeof commands / sizeof commands[0])

static void list_commands(FILE *out)
{
  fprintf(out,
          "demorph %s: voltage-driven shape morphing of dielectric-elastomer sheets\n\n"
          "usage: demorph <command> [-options_file FILE.yaml] [-option value ...]\n"
          "       demorph <command> -help\n\ncommands:\n",
          DEMORPH_VERSION);
  fprintf(out, "  %-12s %s\n", "help", "list the commands (this text)");
  fprintf(out, "  %-12s %s\n", "version", "print the version");
  for (size_t i = 0; i < NCMD; i++)
    fprintf(out, "  %-12s %s\n", commands[i]->name, commands[i]->summary);
  fprintf(out, "\nAll inputs are SI (m, Pa, V). Exit codes: 0 success, 2 invalid input, "
               "3 solve did not converge.\n");
}

static void command_help(const dm_command *c)
{
  printf("demorph %s: %s\n\nusage: demorph %s %s[-options_file FILE.yaml] [-option value ...]\n\n",
         c->name, c->summary, c->name, c->usage ? c->usage : "");
  for (const dm_optgroup *const *g = c->groups; *g; g++) {
    dm_options_help(stdout, *g);
    printf("\n");
  }
  if (c == &dm_cmd_simulate) printf("%s\n", dm_simulate_notes);
  printf("Options can also come from a YAML file: nested keys join with '_'\n"
         "(actuator: {radius: 15.5e-3} is -actuator_radius 15.5e-3); the command line wins.\n");
}

int main(int argc, char **argv)
{
  dm_blas_apply_thread_policy(); /* before anything runs BLAS, and what `version` reports */
  if (argc < 2) {
    list_commands(stderr);
    return 2;
  }
  const char *name = argv[1];
  if (!strcmp(name, "help") || !strcmp(name, "-help") || !strcmp(name, "--help") ||
      !strcmp(name, "-h")) {
    list_commands(stdout);
    return 0;
  }
  if (!strcmp(name, "version") || !strcmp(name, "--version")) {
    char blas[8192];
    dm_blas_describe(blas, sizeof blas);
    printf("demorph %s\nblas: %s\n", DEMORPH_VERSION, blas);
    return 0;
  }
  const dm_command *cmd = NULL;
  for (size_t i = 0; i < NCMD; i++)
    if (!strcmp(commands[i]->name, name)) cmd = commands[i];
  if (!cmd) {
    fprintf(stderr, "demorph: error: unknown command '%s' (see 'demorph help')\n", name);
    return 2;
  }
  /* positional arguments come before the first option */
  int npos = 0;
  while (2 + npos < argc && argv[2 + npos][0] != '-') npos++;
  char **pos = argv + 2;
  for (int i = 2 + npos; i < argc; i++) {
    if (!strcmp(argv[i], "-help") || !strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      command_help(cmd);
      return 0;
    }
    if (!strcmp(argv[i], "-options_file")) {
      if (i + 1 >= argc) {
        fprintf(stderr, "demorph %s: error: option -options_file needs a file name\n", name);
        return 2;
      }
      FILE *f = fopen(argv[i + 1], "r");
      if (!f) {
        fprintf(stderr, "demorph %s: error: option -options_file: cannot read '%s'\n", name,
                argv[i + 1]);
        return 2;
      }
      fclose(f);
      char msg[1024];
      if (dm_cli_check_yaml(argv[i + 1], msg, sizeof msg)) {
        fprintf(stderr, "demorph %s: error: option -options_file: %s\n", name, msg);
        return 2;
      }
    }
  }
  /* PETSc sees only the options: argv[0] followed by argv[2 + npos ..] */
  int pargc = argc - 1 - npos;
  char **pargv = malloc(sizeof(char *) * (size_t)(pargc + 1));
  if (!pargv) return 1;
  pargv[0] = argv[0];
  for (int i = 1; i < pargc; i++) pargv[i] = argv[1 + npos + i];
  pargv[pargc] = NULL;
  char **pargv_mut = pargv;
  if (PetscInitialize(&pargc, &pargv_mut, NULL, NULL)) {
    fprintf(stderr, "demorph %s: error: could not read the options (malformed -options_file?)\n",
            name);
    free(pargv);
    return 2;
  }
  const int code = cmd->run(npos, pos);
  PetscFinalize();
  free(pargv);
  return code;
}
