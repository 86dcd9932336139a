#include "demorph/csv.h"

#include "demorph/options.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static char *trim(char *s)
{
  while (isspace((unsigned char)*s)) s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
  /* tolerate quoted header names */
  if (e - s >= 2 && *s == '"' && e[-1] == '"') {
    e[-1] = '\0';
    s++;
  }
  return s;
}

/* Split line in place on commas; returns the number of fields. */
static int split(char *line, char **f, int max)
{
  int n = 0;
  for (char *p = line;; p++) {
    if (n < max) f[n] = p;
    n++;
    p = strchr(p, ',');
    if (!p) break;
    *p = '\0';
  }
  return n;
}

static int read_line(FILE *fp, char **buf, size_t *cap)
{
  size_t len = 0;
  int c;
  while ((c = fgetc(fp)) != EOF) {
    if (len + 2 > *cap) {
      size_t nc = *cap ? 2 * *cap : 256;
      char *nb = realloc(*buf, nc);
      if (!nb) return -2;
      *buf = nb, *cap = nc;
    }
    if (c == '\n') break;
    (*buf)[len++] = (char)c;
  }
  if (c == EOF && len == 0) return -1;
  if (len && (*buf)[len - 1] == '\r') len--;
  (*buf)[len] = '\0';
  return 0;
}

void dm_csv_free(dm_csv *t)
{
  if (t->names)
    for (int i = 0; i < t->ncol; i++) free(t->names[i]);
  free(t->names);
  free(t->data);
  free(t->lines);
  free(t->bad_line);
  free(t->bad_text);
  memset(t, 0, sizeof *t);
}

static int blank(const char *s)
{
  for (; *s; s++)
    if (!isspace((unsigned char)*s)) return 0;
  return 1;
}

dm_status dm_csv_read(const char *path, unsigned flags, dm_csv *t)
{
  memset(t, 0, sizeof *t);
  snprintf(t->path, sizeof t->path, "%s", path);
  FILE *fp = fopen(path, "r");
  if (!fp) return dm_error_set(DM_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
  char *buf = NULL, **f = NULL;
  size_t cap = 0, line = 0, rcap = 0;
  dm_status st = DM_OK;
  int rc;
  /* header: first non-blank, non-comment line */
  while ((rc = read_line(fp, &buf, &cap)) == 0) {
    line++;
    if (!blank(buf) && buf[0] != '#') break;
  }
  if (rc) {
    st = dm_error_set(DM_ERR_INPUT, "%s: no header line (empty file)", path);
    goto done;
  }
  t->ncol = 1;
  for (const char *p = buf; *p; p++) t->ncol += *p == ',';
  f = malloc(sizeof(char *) * (size_t)t->ncol);
  t->names = calloc((size_t)t->ncol, sizeof(char *));
  t->bad_line = calloc((size_t)t->ncol, sizeof(size_t));
  t->bad_text = calloc((size_t)t->ncol, sizeof *t->bad_text);
  if (!f || !t->names || !t->bad_line || !t->bad_text) {
    st = dm_error_set(DM_ERR_SYSTEM, "out of memory");
    goto done;
  }
  split(buf, f, t->ncol);
  for (int i = 0; i < t->ncol; i++) t->names[i] = strdup(trim(f[i]));
  while ((rc = read_line(fp, &buf, &cap)) == 0) {
    line++;
    if (blank(buf) || buf[0] == '#') continue;
    const int n = split(buf, f, t->ncol);
    if (n != t->ncol) {
      st = dm_error_set(DM_ERR_INPUT, "%s:%zu: %d fields, the header has %d", path, line, n,
                        t->ncol);
      goto done;
    }
    if (t->nrow == rcap) {
      rcap = rcap ? 2 * rcap : 1024;
      double *nd = realloc(t->data, sizeof(double) * rcap * (size_t)t->ncol);
      size_t *nl = nd ? realloc(t->lines, sizeof(size_t) * rcap) : NULL;
      if (nd) t->data = nd;
      if (!nd || !nl) {
        st = dm_error_set(DM_ERR_SYSTEM, "out of memory reading %s", path);
        goto done;
      }
      t->lines = nl;
    }
    for (int i = 0; i < t->ncol; i++) {
      char *cell = trim(f[i]);
      double v;
      if ((flags & DM_CSV_ALLOW_NAN) && (!*cell || !strcasecmp(cell, "nan")))
        v = NAN;
      else if (dm_parse_real(cell, &v)) {
        v = NAN;
        if (!t->bad_line[i]) {
          t->bad_line[i] = line;
          snprintf(t->bad_text[i], sizeof t->bad_text[i], "%s", cell);
        }
      }
      t->data[t->nrow * (size_t)t->ncol + (size_t)i] = v;
    }
    t->lines[t->nrow++] = line;
  }
  if (rc == -2) st = dm_error_set(DM_ERR_SYSTEM, "out of memory reading %s", path);
done:
  free(buf);
  free(f);
  fclose(fp);
  if (st) dm_csv_free(t);
  return st;
}

int dm_csv_col(const dm_csv *t, const char *name)
{
  for (int i = 0; i < t->ncol; i++)
    if (!strcmp(t->names[i], name)) return i;
  return -1;
}

dm_status dm_csv_use(const dm_csv *t, const char *name, int *col)
{
  *col = dm_csv_col(t, name);
  if (*col >= 0 && t->bad_line[*col])
    return dm_error_set(DM_ERR_INPUT, "%s:%zu: column %d (%s): '%s' is not a number", t->path,
                        t->bad_line[*col], *col + 1, name, t->bad_text[*col]);
  return DM_OK;
}
