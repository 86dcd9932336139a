#include "demorph/summary.h"

#include "demorph/blas.h"

#include <time.h>

#ifndef DEMORPH_VERSION
#define DEMORPH_VERSION "unknown"
#endif

dm_status dm_summary_begin(dm_summary *s, const char *dir, const char *command, const char *what)
{
  const dm_status st = dm_outfile_open(&s->o, dir, "summary.txt", 1);
  s->f = s->o.f;
  if (st) return st;
  const time_t now = time(NULL);
  char date[64];
  strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&now));
  fprintf(s->f, "demorph %s %s (%s)\ndate: %s\n", DEMORPH_VERSION, command, what, date);
  dm_blas_print(s->f); /* the BLAS/LAPACK really loaded: timings depend on it */
  fprintf(s->f, "\n[parameters]\n");
  return DM_OK;
}

void dm_summary_section(dm_summary *s, const char *name)
{
  fprintf(s->f, "\n[%s]\n", name);
}

dm_status dm_summary_end(dm_summary *s, int nfiles, const char *const files[], int stopped,
                         const char *reason, double wall_s)
{
  fprintf(s->f, "\n[files]\n");
  for (int k = 0; k < nfiles; k++) fprintf(s->f, "%s\n", files[k]);
  fprintf(s->f, "summary.txt\n\n[status]\nstatus: %s\n", stopped ? "stopped" : "complete");
  if (stopped && reason && *reason) fprintf(s->f, "stop_reason: %s\n", reason);
  fprintf(s->f, "wall_time_s: %.3f\n", wall_s);
  return dm_outfile_commit(&s->o);
}
