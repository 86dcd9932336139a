/* The BLAS and LAPACK this process really runs on. MUMPS does its dense
 * frontal work in BLAS, so the same binary is 1.4x (2D) to 3.4x (3D) slower on
 * Debian's reference BLAS than on OpenBLAS: timings mean nothing without it. */
#ifndef DEMORPH_BLAS_H
#define DEMORPH_BLAS_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One line naming the loaded BLAS and LAPACK (library, resolved file,
 * OpenBLAS version, core and threads where it tells), e.g.
 * "OpenBLAS 0.3.21 serial (Haswell, 1 thread) /usr/lib/.../libblas.so.3;
 * LAPACK /usr/lib/.../liblapack.so.3". Writes at most n bytes into buf. */
void dm_blas_describe(char *buf, size_t n);

/* "blas: <dm_blas_describe>" as one line of summary.txt. */
void dm_blas_print(FILE *out);

/* Threading policy: one BLAS thread per process (MPI ranks x BLAS threads
 * must not oversubscribe the cores) unless the user chose a count through
 * OPENBLAS_NUM_THREADS, GOTO_NUM_THREADS or OMP_NUM_THREADS. A no-op for a
 * serial or non-OpenBLAS library. */
void dm_blas_apply_thread_policy(void);

#ifdef __cplusplus
}
#endif
#endif
