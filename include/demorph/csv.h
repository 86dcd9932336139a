/* Numeric CSV tables with a header row (input side: measurements, scans). */
#ifndef DEMORPH_CSV_H
#define DEMORPH_CSV_H

#include "demorph/error.h"

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  char path[1024];
  int ncol;
  char **names; /* ncol header names, trimmed */
  size_t nrow;
  double *data;     /* nrow x ncol, row-major; NaN for empty/"nan" cells if allowed */
  size_t *lines;    /* file line of each row (1-based), for messages */
  size_t *bad_line; /* per column: first line with a non-numeric cell (0: none) */
  char (*bad_text)[64];
} dm_csv;

enum {
  DM_CSV_ALLOW_NAN = 1u,   /* empty, "nan", "NaN" cells become NaN instead of an error */
  DM_CSV_NO_HEADER_OK = 2u /* reserved */
};

#define DM_CSV_LINE_MAX (1 << 20) /* longest line read (a NUL-free /dev/zero ends here) */

/* Open an input file for reading: DM_ERR_INPUT naming it if it cannot be
 * opened or is a directory or a device. */
dm_status dm_input_open(const char *path, FILE **fp);
/* Read a whole input file of at most max bytes into *text (NUL-terminated,
 * free() it); DM_ERR_INPUT naming the file if unreadable or larger. */
dm_status dm_input_slurp(const char *path, size_t max, char **text, size_t *n);

/* Read the whole file (RFC 4180 quoting; LF, CR LF or CR line ends; a UTF-8
 * byte-order mark is skipped; a NUL byte or a line over DM_CSV_LINE_MAX is an
 * error naming the line). DM_ERR_INPUT naming file and line for an unreadable
 * or empty file or a ragged row. Non-numeric cells are stored as NaN and
 * remembered: columns the caller does not use may hold anything. */
dm_status dm_csv_read(const char *path, unsigned flags, dm_csv *t);
/* Column index by name, or DM_ERR_INPUT naming file, line and column if
 * that column has a non-numeric cell. *col = -1 (DM_OK) if absent. */
dm_status dm_csv_use(const dm_csv *t, const char *name, int *col);
void dm_csv_free(dm_csv *t);
/* Write one text field of an output CSV, quoted (RFC 4180) when it holds a
 * comma, quote, line break or edge space (file names in fit.csv). */
void dm_csv_put_field(FILE *f, const char *s);
/* Column index by exact (case-sensitive) name, -1 if absent. */
int dm_csv_col(const dm_csv *t, const char *name);
static inline double dm_csv_at(const dm_csv *t, size_t row, int col)
{
  return t->data[row * (size_t)t->ncol + (size_t)col];
}

#ifdef __cplusplus
}
#endif
#endif
