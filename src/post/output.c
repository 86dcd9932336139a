#include "demorph/output.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

dm_status dm_output_mkdir(const char *dir)
{
  char buf[PATH_MAX];
  if (!dir || !*dir) return dm_error_set(DM_ERR_INPUT, "option -output_dir: empty path");
  if (strlen(dir) >= sizeof buf)
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: path too long");
  strcpy(buf, dir);
  for (char *p = buf + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(buf, 0777) && errno != EEXIST)
      return dm_error_set(DM_ERR_INPUT, "option -output_dir: cannot create '%s': %s", buf,
                          strerror(errno));
    *p = '/';
  }
  if (mkdir(buf, 0777) && errno != EEXIST)
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: cannot create '%s': %s", buf,
                        strerror(errno));
  struct stat sb;
  if (stat(buf, &sb) || !S_ISDIR(sb.st_mode))
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s' is not a directory", buf);
  if (access(buf, W_OK))
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s' is not writable", buf);
  return DM_OK;
}

dm_status dm_output_path(char *buf, size_t n, const char *dir, const char *name)
{
  if ((size_t)snprintf(buf, n, "%s/%s", dir, name) >= n)
    return dm_error_set(DM_ERR_INPUT, "output path %s/%s too long", dir, name);
  return DM_OK;
}

dm_status dm_outfile_open(dm_outfile *o, const char *dir, const char *name, int open_stream)
{
  dm_status st;
  o->f = NULL;
  o->tmp[0] = '\0';
  if ((st = dm_output_path(o->path, sizeof o->path, dir, name))) return st;
  /* hidden temporary in the same folder, so rename() is atomic */
  char base[PATH_MAX];
  if ((size_t)snprintf(base, sizeof base, "%s/.%s.tmp-XXXXXX", dir, name) >= sizeof base)
    return dm_error_set(DM_ERR_INPUT, "output path %s/%s too long", dir, name);
  const int fd = mkstemp(base);
  if (fd < 0)
    return dm_error_set(DM_ERR_SYSTEM, "cannot create a file in '%s': %s", dir, strerror(errno));
  strcpy(o->tmp, base);
  if (!open_stream) {
    close(fd);
    return DM_OK;
  }
  o->f = fdopen(fd, "w");
  if (!o->f) {
    close(fd);
    unlink(o->tmp);
    return dm_error_set(DM_ERR_SYSTEM, "cannot open '%s': %s", o->tmp, strerror(errno));
  }
  return DM_OK;
}

dm_status dm_outfile_commit(dm_outfile *o)
{
  int bad = 0;
  if (o->f) {
    bad = ferror(o->f) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
  }
  if (bad) {
    unlink(o->tmp);
    return dm_error_set(DM_ERR_SYSTEM, "write error on '%s'", o->path);
  }
  chmod(o->tmp, 0644);
  if (rename(o->tmp, o->path)) {
    unlink(o->tmp);
    return dm_error_set(DM_ERR_SYSTEM, "cannot rename into '%s': %s", o->path, strerror(errno));
  }
  o->tmp[0] = '\0';
  return DM_OK;
}

void dm_outfile_abort(dm_outfile *o)
{
  if (o->f) fclose(o->f);
  o->f = NULL;
  if (o->tmp[0]) unlink(o->tmp);
  o->tmp[0] = '\0';
}
