/* Which BLAS/LAPACK is loaded: Debian selects libblas.so.3 through its
 * alternatives system, so the link line says nothing; the loader's list of
 * objects (dl_iterate_phdr) and OpenBLAS's own query functions do. */
#define _GNU_SOURCE
#include "demorph/blas.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The file that provides a symbol, resolved through links (Debian's
 * alternatives are symbolic links): the library that really runs it. */
static void provider(const char *symbol, char *out, size_t n)
{
  Dl_info info;
  void *p = dlsym(RTLD_DEFAULT, symbol);
  if (!p || !dladdr(p, &info) || !info.dli_fname) {
    snprintf(out, n, "?");
    return;
  }
  char *real = realpath(info.dli_fname, NULL);
  snprintf(out, n, "%s", real ? real : info.dli_fname);
  free(real);
}

/* OpenBLAS's query functions, looked up at run time: the reference BLAS has
 * none of them and demorph must run on either. */
typedef char *(*str_fn)(void);
typedef int (*int_fn)(void);
typedef void (*set_fn)(int);

static void *sym(const char *name)
{
  return dlsym(RTLD_DEFAULT, name);
}

void dm_blas_describe(char *buf, size_t n)
{
  char blas[4096], lapack[4096], kind[512];
  provider("dgemm_", blas, sizeof blas); /* MUMPS's dense kernel */
  provider("dgetrf_", lapack, sizeof lapack);
  str_fn config = (str_fn)sym("openblas_get_config");
  str_fn core = (str_fn)sym("openblas_get_corename");
  int_fn threads = (int_fn)sym("openblas_get_num_threads");
  int_fn parallel = (int_fn)sym("openblas_get_parallel");
  if (config && strstr(blas, "openblas")) {
    /* e.g. "OpenBLAS 0.3.21 NO_LAPACKE DYNAMIC_ARCH NO_AFFINITY Haswell SINGLE_THREADED" */
    const int par = parallel ? parallel() : -1, nt = threads ? threads() : 1;
    snprintf(kind, sizeof kind, "%s (%s, core %s, %d thread%s)", config(),
             par == 0   ? "serial"
             : par == 1 ? "pthreads"
             : par == 2 ? "OpenMP"
                        : "threading unknown",
             core ? core() : "?", nt, nt == 1 ? "" : "s");
  } else if (strstr(blas, "/blas/")) {
    snprintf(kind, sizeof kind, "reference BLAS (netlib, unoptimised)");
  } else {
    snprintf(kind, sizeof kind, "BLAS");
  }
  snprintf(buf, n, "%s %s; LAPACK %s", kind, blas, lapack);
}

void dm_blas_apply_thread_policy(void)
{
  static const char *vars[] = {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"};
  for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
    if (getenv(vars[i]) && *getenv(vars[i])) return; /* the user decided */
  set_fn set = (set_fn)sym("openblas_set_num_threads");
  if (set) set(1);
}

void dm_blas_print(FILE *out)
{
  char buf[9000];
  dm_blas_describe(buf, sizeof buf);
  fprintf(out, "blas: %s\n", buf);
}
