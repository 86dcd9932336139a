/* Shared by the height-map sources (internal). */
#ifndef DEMORPH_SCAN_INTERNAL_H
#define DEMORPH_SCAN_INTERNAL_H

/* Solve the n x n system A x = b in place (partial pivoting), x in b;
 * 0 if regular. For the few unknowns of local fits and the plane. */
int dm_scan_solve_small(int n, double *A, double *b);

#endif
