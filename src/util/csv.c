#include "demorph/csv.h"

#include "demorph/options.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static char *trim(char *s)
{
  while (isspace((unsigned char)*s)) s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
  return s;
}

/* Split a record in place into fields (RFC 4180: a field may be quoted,
 * "" inside quotes is one quote, commas and newlines inside quotes belong to
 * the field). Returns the number of fields; at most max are stored. */
static int split(char *line, char **f, int max)
{
  int n = 0;
  char *r = line, *w = line;
  for (;;) {
    while (*r == ' ' || *r == '\t') r++;
    char *start = w;
    if (*r == '"') {
      r++;
      for (; *r; r++) {
        if (*r == '"') {
          if (r[1] == '"')
            r++;
          else {
            r++;
            break;
          }
        }
        *w++ = *r;
      }
      while (*r && *r != ',') *w++ = *r++; /* text after the closing quote */
    } else
      while (*r && *r != ',') *w++ = *r++;
    const int more = *r == ',';
    *w++ = '\0';
    if (f && n < max) f[n] = start;
    n++;
    if (!more) break;
    r++;
  }
  return n;
}

/* One record: up to an unquoted LF, CR LF or CR (CR-only files are read as
 * lines). -1 at the end of the file, 0 a record, else a DM_ERR status with a
 * message naming path and line. *line is the record's first line; *nlines
 * counts the physical lines it spans. */
static int read_record(FILE *fp, const char *path, char **buf, size_t *cap, size_t *line,
                       size_t *nlines)
{
  size_t len = 0;
  int c, inq = 0, any = 0;
  *line += *nlines;
  *nlines = 1;
  while ((c = getc_unlocked(fp)) != EOF) {
    any = 1;
    if (c == '\r') {
      const int d = getc_unlocked(fp);
      if (d != '\n' && d != EOF) ungetc(d, fp);
      c = '\n';
    }
    if (c == '\n') {
      if (!inq) break;
      ++*nlines;
    }
    if (c == '\0')
      return dm_error_set(DM_ERR_INPUT, "%s:%zu: holds a NUL byte (a binary file?)", path,
                          *line + *nlines - 1);
    if (c == '"') inq = !inq;
    if (len + 2 > *cap) {
      if (*cap >= DM_CSV_LINE_MAX)
        return dm_error_set(DM_ERR_INPUT, "%s:%zu: line longer than %d characters", path, *line,
                            DM_CSV_LINE_MAX);
      size_t nc = *cap ? 2 * *cap : 256;
      char *nb = realloc(*buf, nc);
      if (!nb) return dm_error_set(DM_ERR_SYSTEM, "out of memory reading %s", path);
      *buf = nb, *cap = nc;
    }
    (*buf)[len++] = (char)c;
  }
  if (ferror(fp))
    return dm_error_set(DM_ERR_INPUT, "%s:%zu: cannot read: %s", path, *line, strerror(errno));
  if (inq) return dm_error_set(DM_ERR_INPUT, "%s:%zu: a quoted field is not closed", path, *line);
  if (!any) return -1;
  (*buf)[len] = '\0';
  return 0;
}

dm_status dm_input_open(const char *path, FILE **fp)
{
  *fp = fopen(path, "rb");
  if (!*fp) return dm_error_set(DM_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
  struct stat sb;
  if (fstat(fileno(*fp), &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISFIFO(sb.st_mode)) {
    fclose(*fp);
    *fp = NULL;
    return dm_error_set(DM_ERR_INPUT, "%s: is %s, not a file", path,
                        S_ISDIR(sb.st_mode) ? "a directory" : "a device");
  }
  return DM_OK;
}

dm_status dm_input_slurp(const char *path, size_t max, char **text, size_t *n)
{
  FILE *fp;
  *text = NULL, *n = 0;
  dm_status st = dm_input_open(path, &fp);
  if (st) return st;
  char *b = malloc(max + 1);
  if (!b) {
    fclose(fp);
    return dm_error_set(DM_ERR_SYSTEM, "out of memory reading %s", path);
  }
  const size_t got = fread(b, 1, max + 1, fp);
  const int err = ferror(fp);
  const int e = errno;
  fclose(fp);
  if (err)
    st = dm_error_set(DM_ERR_INPUT, "%s: cannot read: %s", path, strerror(e));
  else if (got > max)
    st = dm_error_set(DM_ERR_INPUT, "%s: larger than %zu bytes", path, max);
  if (st) {
    free(b);
    return st;
  }
  b[got] = '\0';
  *text = b, *n = got;
  return DM_OK;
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
  FILE *fp;
  dm_status st = dm_input_open(path, &fp);
  if (st) return st;
  char *buf = NULL, **f = NULL;
  size_t cap = 0, line = 0, nlines = 1, rcap = 0;
  int rc;
  /* a UTF-8 byte-order mark (spreadsheet exports) is not part of the header */
  const int c0 = getc_unlocked(fp);
  if (c0 != 0xEF) {
    if (c0 != EOF) ungetc(c0, fp);
  } else if (!(getc_unlocked(fp) == 0xBB && getc_unlocked(fp) == 0xBF) && fseek(fp, 0, SEEK_SET)) {
    fclose(fp);
    return dm_error_set(DM_ERR_INPUT, "%s: starts with a broken byte-order mark", path);
  }
  line = 0;
  nlines = 1;
  /* header: first non-blank, non-comment line */
  while ((rc = read_record(fp, path, &buf, &cap, &line, &nlines)) == 0)
    if (!blank(buf) && trim(buf)[0] != '#') break;
  if (rc > 0) {
    st = (dm_status)rc;
    goto done;
  }
  if (rc) {
    st = dm_error_set(DM_ERR_INPUT, "%s: no header line (empty file)", path);
    goto done;
  }
  char *hcopy = strdup(buf);
  t->ncol = hcopy ? split(hcopy, NULL, 0) : 1;
  free(hcopy);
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
  while ((rc = read_record(fp, path, &buf, &cap, &line, &nlines)) == 0) {
    if (blank(buf) || trim(buf)[0] == '#') continue;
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
          snprintf(t->bad_text[i], sizeof t->bad_text[i], "%.60s", cell);
        }
      }
      t->data[t->nrow * (size_t)t->ncol + (size_t)i] = v;
    }
    t->lines[t->nrow++] = line;
  }
  if (rc > 0) st = (dm_status)rc;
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

void dm_csv_put_field(FILE *f, const char *s)
{
  if (!strpbrk(s, ",\"\r\n") && !(s[0] == ' ' || (s[0] && s[strlen(s) - 1] == ' '))) {
    fputs(s, f);
    return;
  }
  /* RFC 4180: quoted, inner quotes doubled */
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}
