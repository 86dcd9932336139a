/* Helpers shared by the mesh generators. Internal. */
#ifndef DEMORPH_MESH_INTERNAL_H
#define DEMORPH_MESH_INTERNAL_H

/* Cell sizes for [a, b]: grow from ha (at a) and hb (at b) by the ratio g
 * up to hmax, scaled to fill the interval exactly. *out is allocated (free
 * it); returns the count, -1 out of memory, -2 more than limit cells. */
int dm_mesh_gap_cells(double a, double b, double ha, double hb, double hmax, double g, int limit,
                      double **out);

#endif
