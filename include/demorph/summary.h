/* summary.txt, the same for every command: a title line, then the sections
 * date, [parameters], [result], [files] and [status], so a script (or a
 * person) finds each in the same place whatever command wrote the folder. */
#ifndef DEMORPH_SUMMARY_H
#define DEMORPH_SUMMARY_H

#include "demorph/output.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  dm_outfile o;
  FILE *f; /* the caller prints "key: value" lines into the open section */
} dm_summary;

/* Open dir/summary.txt: "demorph <version> <command> (<what>)", the date
 * (UTC, ISO 8601) and the BLAS line, then the [parameters] section. */
dm_status dm_summary_begin(dm_summary *s, const char *dir, const char *command, const char *what);
/* Start the next section ("result", or extra tables like "steps"). */
void dm_summary_section(dm_summary *s, const char *name);
/* [files] (the nfiles names, then summary.txt) and [status]: complete or
 * stopped (with reason), wall time; commit the file. */
dm_status dm_summary_end(dm_summary *s, int nfiles, const char *const files[], int stopped,
                         const char *reason, double wall_s);

#ifdef __cplusplus
}
#endif
#endif
