#include "demorph/output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

dm_status dm_output_mkdir(const char *dir)
{
  char buf[PATH_MAX];
  if (dir && dm_run_dir(dir) != dir) return DM_OK; /* the run's staging folder exists */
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
  dir = dm_run_dir(dir); /* an open run writes into its staging folder */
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

/* ---- runs: staging folder, lock, commit --------------------------------
 * A run writes into PARENT/.BASE.staging-XXXXXX next to its output folder
 * PARENT/BASE, holding the lock PARENT/.BASE.lock (flock: released by the
 * kernel whatever way the process ends). The folder's contents are replaced
 * only at the end, by one atomic exchange of the two folders: the old results
 * stay whole until then, and a run that fails (exit 1, 2) or is interrupted
 * leaves them untouched. */

static struct {
  int active, owner, lockfd;
  char user[PATH_MAX];    /* the folder as the command names it */
  char final[PATH_MAX];   /* resolved PARENT/BASE */
  char staging[PATH_MAX]; /* where the run writes */
  char lock[PATH_MAX];
  /* the parents this run created, removed again if it fails: every folder
   * from created (the first one) down to the deepest, leaf (any depth) */
  char created[PATH_MAX], leaf[PATH_MAX];
  int ncreated;
} run = {.lockfd = -1};

/* dir/name into buf; 0 if it fits */
static int pjoin(char *buf, size_t n, const char *dir, const char *name)
{
  return (size_t)snprintf(buf, n, "%s/%s", dir, name) >= n;
}

/* Remove a folder and what it holds (one level of subfolders is enough: runs
 * write flat folders, and foreign folders are refused at open). */
static void remove_tree(const char *dir, int depth)
{
  DIR *d = opendir(dir);
  if (d) {
    struct dirent *e;
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      char p[PATH_MAX];
      if ((size_t)snprintf(p, sizeof p, "%s/%s", dir, e->d_name) >= sizeof p) continue;
      struct stat sb;
      if (!lstat(p, &sb) && S_ISDIR(sb.st_mode) && depth < 4)
        remove_tree(p, depth + 1);
      else
        unlink(p);
    }
    closedir(d);
  }
  rmdir(dir);
}

/* 1 if dir holds a summary.txt whose first line is "demorph ...": a run's
 * own output folder */
static int demorph_folder(const char *dir)
{
  char sp[PATH_MAX], line[16] = "";
  FILE *f = pjoin(sp, sizeof sp, dir, "summary.txt") ? NULL : fopen(sp, "r");
  if (!f) return 0;
  const int ours = fgets(line, sizeof line, f) && !strncmp(line, "demorph ", 8);
  fclose(f);
  return ours;
}

/* 0 if every entry of dir is a file that the previous demorph run there
 * says it wrote (summary.txt: first line "demorph ...", [run] files:), or a
 * folder it says it wrote that is itself a demorph run's folder (the
 * per-figure runs of `demorph paper`), else
 * the first other entry in *bad. A file of a kind demorph writes (.csv,
 * .txt) is not enough: a user's measurements in the folder would be deleted
 * with it (issue 27: `-output_dir .` in a data folder emptied it). */
static int foreign_entry(const char *dir, char *bad, size_t nbad)
{
  DIR *d = opendir(dir);
  if (!d) return 0;
  /* what the previous run says it wrote (summary.txt, [run] files:) */
  char *listed = NULL, sp[PATH_MAX];
  FILE *sf = pjoin(sp, sizeof sp, dir, "summary.txt") ? NULL : fopen(sp, "r");
  if (sf) {
    /* whole lines, however long the list (getline; summary.txt is small) */
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    int first = 1, ours = 0;
    while ((len = getline(&line, &cap, sf)) > 0) {
      if (first) ours = !strncmp(line, "demorph ", 8), first = 0;
      if (ours && !strncmp(line, "files:", 6)) {
        free(listed);
        listed = malloc((size_t)len + 2);
        if (listed) {
          snprintf(listed, (size_t)len + 2, "%s ", line + 6);
          listed[strcspn(listed, "\n")] = ' ';
        }
      }
    }
    free(line);
    fclose(sf);
  }
  struct dirent *e;
  int found = 0;
  while (!found && (e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    char p[PATH_MAX];
    struct stat sb;
    if (pjoin(p, sizeof p, dir, e->d_name) || lstat(p, &sb)) continue;
    /* hidden: only the temporaries of an older demorph's interrupted run */
    char word[NAME_MAX + 3];
    snprintf(word, sizeof word, " %s ", e->d_name);
    const int was_listed = listed && strstr(listed, word);
    if ((S_ISDIR(sb.st_mode) && !(was_listed && demorph_folder(p))) ||
        (!S_ISDIR(sb.st_mode) && e->d_name[0] != '.' && !was_listed) ||
        (e->d_name[0] == '.' && !strstr(e->d_name, ".tmp"))) {
      snprintf(bad, nbad, "%s", e->d_name);
      found = 1;
    }
  }
  closedir(d);
  free(listed);
  return found;
}

/* rmdir of the parents this run created, deepest first (async-signal-safe:
 * rmdir and plain loops only) */
static void remove_created(void)
{
  if (!run.ncreated) return;
  char p[PATH_MAX];
  size_t n = 0, top = 0;
  while (n < sizeof p - 1 && run.leaf[n]) p[n] = run.leaf[n], n++;
  p[n] = '\0';
  while (run.created[top]) top++;
  while (n >= top && n > 0) {
    rmdir(p);
    while (n > 0 && p[n - 1] != '/') n--; /* up one level */
    while (n > 1 && p[n - 1] == '/') n--;
    if (n < top) break;
    p[n] = '\0';
  }
  run.ncreated = 0;
}

/* mkdir -p of dir, remembering what was created */
static dm_status make_parents(const char *dir)
{
  char buf[PATH_MAX];
  snprintf(buf, sizeof buf, "%s", dir);
  for (char *p = buf + 1;; p++) {
    const int end = !*p;
    if (*p && *p != '/') continue;
    *p = '\0';
    if (!mkdir(buf, 0777)) {
      if (!run.ncreated++) snprintf(run.created, sizeof run.created, "%s", buf);
      snprintf(run.leaf, sizeof run.leaf, "%s", buf);
    } else if (errno != EEXIST)
      return dm_error_set(DM_ERR_INPUT, "option -output_dir: cannot create '%s': %s", buf,
                          strerror(errno));
    if (end) break;
    *p = '/';
  }
  struct stat sb;
  if (stat(buf, &sb) || !S_ISDIR(sb.st_mode))
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s' is not a directory", buf);
  return DM_OK;
}

static void release_lock(void)
{
  if (run.lockfd >= 0) {
    unlink(run.lock); /* while holding it: see the inode check in take_lock */
    close(run.lockfd);
  }
  run.lockfd = -1;
}

static dm_status take_lock(const char *shown)
{
  for (int attempt = 0; attempt < 5; attempt++) {
    const int fd = open(run.lock, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      return dm_error_set(DM_ERR_INPUT, "option -output_dir: cannot create the lock '%s': %s",
                          run.lock, strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB)) {
      char pid[32] = "";
      const ssize_t n = read(fd, pid, sizeof pid - 1);
      pid[n > 0 ? n : 0] = '\0';
      pid[strcspn(pid, "\n")] = '\0';
      close(fd);
      return dm_error_set(DM_ERR_INPUT,
                          "option -output_dir: '%s' is in use by another demorph run (pid %s, "
                          "lock %s); wait for it or choose another folder",
                          shown, pid[0] ? pid : "?", run.lock);
    }
    /* the holder before us may have unlinked the file we locked */
    struct stat a, b;
    if (fstat(fd, &a) || stat(run.lock, &b) || a.st_ino != b.st_ino || a.st_dev != b.st_dev) {
      close(fd);
      continue;
    }
    char pid[32];
    const int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) || write(fd, pid, (size_t)n) != n) {
      /* the pid is only a hint for the message above */
    }
    run.lockfd = fd;
    return DM_OK;
  }
  return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s': cannot take the lock %s", shown,
                      run.lock);
}

dm_status dm_run_open(const char *dir, char *staging, size_t n)
{
  if (run.active) return dm_error_set(DM_ERR_SYSTEM, "a run is already open");
  if (!dir || !*dir) return dm_error_set(DM_ERR_INPUT, "option -output_dir: empty path");
  if (strlen(dir) >= PATH_MAX - 64)
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: path too long");
  memset(&run, 0, sizeof run);
  run.lockfd = -1;
  snprintf(run.user, sizeof run.user, "%.*s", (int)sizeof run.user - 1, dir);
  /* PARENT and BASE of the folder; trailing slashes, '.' and symbolic links
   * resolved so that the exchange renames the real folder */
  char tmp[PATH_MAX], parent[PATH_MAX], base[PATH_MAX];
  snprintf(tmp, sizeof tmp, "%s", dir);
  size_t len = strlen(tmp);
  while (len > 1 && tmp[len - 1] == '/') tmp[--len] = '\0';
  struct stat sb;
  const int exists = !stat(tmp, &sb);
  if (!exists && !lstat(tmp, &sb))
    return dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: '%s' is a symbolic link to a missing folder", dir);
  if (exists && !S_ISDIR(sb.st_mode))
    return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s' exists and is not a directory",
                        dir);
  if (exists) {
    char real[PATH_MAX];
    if (!realpath(tmp, real))
      return dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s': %s", dir, strerror(errno));
    snprintf(tmp, sizeof tmp, "%s", real);
  }
  char *slash = strrchr(tmp, '/');
  if (!slash)
    snprintf(parent, sizeof parent, "."), snprintf(base, sizeof base, "%s", tmp);
  else {
    snprintf(base, sizeof base, "%s", slash + 1);
    if (slash == tmp)
      snprintf(parent, sizeof parent, "/");
    else
      *slash = '\0', snprintf(parent, sizeof parent, "%s", tmp);
  }
  if (!base[0] || !strcmp(base, ".") || !strcmp(base, ".."))
    return dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: '%s' cannot be replaced as a whole; name a folder "
                        "of its own",
                        dir);
  dm_status st = make_parents(parent);
  if (st) goto fail;
  char rparent[PATH_MAX];
  if (!realpath(parent, rparent)) {
    st = dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s': %s", parent, strerror(errno));
    goto fail;
  }
  if (access(rparent, W_OK)) {
    st = dm_error_set(DM_ERR_INPUT, "option -output_dir: '%s' is not writable", rparent);
    goto fail;
  }
  if ((size_t)snprintf(run.final, sizeof run.final, "%s/%s", strcmp(rparent, "/") ? rparent : "",
                       base) >= sizeof run.final ||
      (size_t)snprintf(run.lock, sizeof run.lock, "%s/.%s.lock", rparent, base) >=
          sizeof run.lock ||
      (size_t)snprintf(run.staging, sizeof run.staging, "%s/.%s.staging-XXXXXX", rparent, base) >=
          sizeof run.staging) {
    st = dm_error_set(DM_ERR_INPUT, "option -output_dir: path too long");
    goto fail;
  }
  if (exists) {
    struct stat ps;
    char bad[256];
    if (stat(rparent, &ps) || ps.st_dev != sb.st_dev) {
      st = dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: '%s' is a mount point; demorph replaces its output "
                        "folder as a whole, so name a folder inside it",
                        dir);
      goto fail;
    }
    /* the folder a run replaces must not hold the shell that started it:
     * `-output_dir .`, `..`, the current folder by absolute path or through
     * a symbolic link (the shell would be left in a deleted folder) */
    char cwd[PATH_MAX];
    const size_t nf = strlen(run.final);
    if (getcwd(cwd, sizeof cwd) && !strncmp(cwd, run.final, nf) &&
        (cwd[nf] == '\0' || cwd[nf] == '/')) {
      st = dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: '%s' is the current folder or holds it; demorph "
                        "replaces its output folder as a whole, so name a folder of its own "
                        "(e.g. -output_dir results)",
                        dir);
      goto fail;
    }
    if (foreign_entry(run.final, bad, sizeof bad)) {
      st = dm_error_set(DM_ERR_INPUT,
                        "option -output_dir: '%s' holds '%s', which demorph did not write; its "
                        "contents are replaced at the end of a run, so give a new or empty folder "
                        "(or one a demorph run wrote)",
                        dir, bad);
      goto fail;
    }
  }
  if ((st = take_lock(dir))) goto fail;
  /* staging folders of runs that were killed (SIGKILL, power loss) */
  DIR *d = opendir(rparent);
  if (d) {
    char pre[PATH_MAX];
    if ((size_t)snprintf(pre, sizeof pre, ".%s.staging-", base) >= sizeof pre) pre[0] = '\0';
    struct dirent *e;
    while ((e = readdir(d)))
      if (pre[0] && !strncmp(e->d_name, pre, strlen(pre))) {
        char p[PATH_MAX];
        if ((size_t)snprintf(p, sizeof p, "%s/%s", rparent, e->d_name) < sizeof p) {
          remove_tree(p, 0);
          /* said once per folder: the previous run into DIR was killed */
          fprintf(stderr,
                  "demorph: note: removed %s, the unfinished files of a run into '%s' that was "
                  "killed (SIGKILL or power loss); its previous results were not touched\n",
                  p, dir);
        }
      }
    closedir(d);
  }
  if (!mkdtemp(run.staging)) {
    st = dm_error_set(DM_ERR_INPUT, "option -output_dir: cannot create a folder in '%s': %s",
                      rparent, strerror(errno));
    release_lock();
    goto fail;
  }
  run.active = run.owner = 1;
  if (staging) snprintf(staging, n, "%s", run.staging);
  return DM_OK;
fail:
  remove_created();
  return st;
}

void dm_run_adopt(const char *dir, const char *staging)
{
  memset(&run, 0, sizeof run);
  run.lockfd = -1;
  snprintf(run.user, sizeof run.user, "%s", dir);
  snprintf(run.staging, sizeof run.staging, "%s", staging);
  run.active = 1;
}

const char *dm_run_dir(const char *dir)
{
  return run.active && dir && !strcmp(dir, run.user) ? run.staging : dir;
}

int dm_run_active(void)
{
  return run.active && run.owner;
}

/* Append the run's section to summary.txt (every command then has one):
 * status, exit code, the options it left unused, the files it wrote. */
static dm_status write_run_section(const char *cmd, int code, const char *unused)
{
  char p[PATH_MAX];
  if (pjoin(p, sizeof p, run.staging, "summary.txt"))
    return dm_error_set(DM_ERR_SYSTEM, "path too long");
  const int had = !access(p, F_OK);
  FILE *f = fopen(p, "a"); /* creates summary.txt if the command wrote none: the listing below
                              then holds it */
  if (!f) return dm_error_set(DM_ERR_SYSTEM, "cannot write '%s': %s", p, strerror(errno));
  time_t now = time(NULL);
  char date[64];
  strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&now));
  if (!had) fprintf(f, "demorph %s\n", cmd);
  fprintf(f, "\n[run]\ncommand: %s\nrun_date: %s\nrun_status: %s\nexit_code: %d\n", cmd, date,
          code ? "stopped (exit 3: the last converged state, see status above)" : "complete", code);
  fprintf(f, "unused_options: %s\n", unused && *unused ? unused : "(none)");
  fprintf(f, "files:");
  DIR *d = opendir(run.staging);
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (e->d_name[0] != '.') fprintf(f, " %s", e->d_name);
  if (d) closedir(d);
  fprintf(f, "\n");
  const int bad = ferror(f) != 0;
  if ((fclose(f) != 0) | bad)
    return dm_error_set(DM_ERR_SYSTEM, "write error on '%s' (disk full?)", p);
  return DM_OK;
}

dm_status dm_run_commit(const char *cmd, int code, const char *unused)
{
  if (!dm_run_active()) return DM_OK;
  dm_status st = write_run_section(cmd, code, unused);
  if (st) {
    dm_run_discard();
    return st;
  }
  chmod(run.staging, 0755);
  struct stat sb;
  if (stat(run.final, &sb)) {
    if (rename(run.staging, run.final)) {
      st = dm_error_set(DM_ERR_SYSTEM, "cannot move the results into '%s': %s", run.user,
                        strerror(errno));
      dm_run_discard();
      return st;
    }
  } else {
#ifdef SYS_renameat2
    /* one atomic exchange; the old results end up in the staging name */
    if (syscall(SYS_renameat2, AT_FDCWD, run.staging, AT_FDCWD, run.final, 2 /*EXCHANGE*/))
#endif
    {
      char old[PATH_MAX];
      if ((size_t)snprintf(old, sizeof old, "%s.old", run.staging) >= sizeof old ||
          rename(run.final, old) || rename(run.staging, run.final)) {
        st = dm_error_set(DM_ERR_SYSTEM, "cannot move the results into '%s': %s", run.user,
                          strerror(errno));
        if (access(run.final, F_OK)) rename(old, run.final);
        dm_run_discard();
        return st;
      }
      rename(old, run.staging);
    }
    remove_tree(run.staging, 0);
  }
  release_lock();
  run.active = 0;
  return DM_OK;
}

void dm_run_discard(void)
{
  if (!run.active) return;
  if (run.owner) {
    remove_tree(run.staging, 0);
    release_lock();
    remove_created();
  }
  run.active = 0;
}

/* Async-signal-safe clean-up: the staging folder is flat, so unlinkat over
 * getdents64 entries and one rmdir remove it; then the lock. */
static void on_signal(int sig)
{
  if (run.active && run.owner) {
    const int fd = open(run.staging, O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
      char buf[4096];
      for (;;) { /* until the folder is read through, however many files */
        const long n = syscall(SYS_getdents64, fd, buf, sizeof buf);
        if (n <= 0) break;
        for (long off = 0; off < n;) {
          /* struct linux_dirent64: ino 8, off 8, reclen 2, type 1, name */
          unsigned short reclen;
          memcpy(&reclen, buf + off + 16, sizeof reclen);
          const char *name = buf + off + 19;
          if (strcmp(name, ".") && strcmp(name, "..")) unlinkat(fd, name, 0);
          off += reclen;
        }
      }
      close(fd);
    }
    rmdir(run.staging);
    if (run.lockfd >= 0) unlink(run.lock);
    remove_created();
  }
  static const char msg[] = "demorph: interrupted; the output folder is left as it was\n";
  if (write(2, msg, sizeof msg - 1) < 0) {
    /* nothing more to do in a signal handler */
  }
  _exit(128 + sig);
}

void dm_run_catch_signals(void)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
}
