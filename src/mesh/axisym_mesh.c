/* Structured-by-columns quad mesh of the actuator's (r, z) cross-section.
 * Radial breakpoints at every ring edge, the electrode edge and the rim;
 * inside a ring `ring_elements` equal cells, in the gaps cells grow
 * geometrically from the neighbouring sizes up to radial_size (without
 * rings from a quarter of it at the outer electrode edge). Rings are
 * stacks of cells above the sheet whose top follows the cross-section. */
#include "demorph/mesh.h"
#include "stack.h"

#include <petscdmplex.h>
#include <stdlib.h>
#include <string.h>

static int cmp_d(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Height of a ring's top above the sheet at offset s from its centre. */
static double ring_height(const dm_stiffener *st, double s)
{
  const double w = st->width, H = st->height;
  if (st->profile == DM_PROFILE_RECTANGLE) return H;
  /* circular segment of chord w and height H; the edge keeps 15 % of H so
   * that the edge cells stay quadrilaterals (documented approximation) */
  const double rho = (0.25 * w * w + H * H) / (2 * H);
  const double h = sqrt(fmax(rho * rho - s * s, 0)) - (rho - H);
  return fmax(h, 0.15 * H);
}

/* The radial breakpoints of the section, sorted, without repeats: the
 * axis, the rim, every ring edge and electrode (zone) edge. *bp is
 * allocated (free it; NULL: out of memory). */
static int radial_breakpoints(const dm_actuator *a, double **bpp)
{
  const int nb_max = 4 * a->n_stiffeners + 2 * a->n_electrodes + a->zone_radii.n + 8;
  double *bp = malloc(sizeof(double) * (size_t)nb_max);
  *bpp = bp;
  if (!bp) return 0;
  int nb = 0;
  bp[nb++] = 0, bp[nb++] = a->radius, bp[nb++] = a->electrode_radius;
  for (int k = 0; k < a->n_stiffeners; k++) {
    bp[nb++] = a->stiffeners[k].radius - 0.5 * a->stiffeners[k].width;
    bp[nb++] = a->stiffeners[k].radius + 0.5 * a->stiffeners[k].width;
  }
  for (int k = 0; k < a->n_electrodes; k++) /* electrode (zone) edges */
    bp[nb++] = a->electrodes[k].r_inner, bp[nb++] = a->electrodes[k].r_outer;
  for (int k = 0; k < a->zone_radii.n; k++) /* zones without electrodes too: one mesh */
    bp[nb++] = a->zone_radii.v[k];
  qsort(bp, (size_t)nb, sizeof(double), cmp_d);
  int nu = 0;
  for (int i = 0; i < nb; i++)
    if (!nu || bp[i] - bp[nu - 1] > 1e-9 * a->radius) bp[nu++] = bp[i];
  return nu;
}

/* The radial nodes between the nu breakpoints bp: equal cells inside a
 * ring, graded cells in the gaps. *rnp is allocated (free it), *nrp nodes.
 * Returns 0, -1 out of memory, -2 more than DM_MESH_MAX_RADIAL cells. */
static int radial_nodes(const dm_actuator *a, const dm_meshopts *o, const double *bp, int nu,
                        double **rnp, int *nrp)
{
  /* which segments lie inside a ring */
  const double hring = a->n_stiffeners ? a->rings_width / o->ring_elements : o->radial_size;
  /* radial nodes, grown as the gaps are filled; a mesh past these bounds is
   * an input error naming the options that size it */
  int cap = 1024, nr = 0, fail = 0;
  double *rn = malloc(sizeof(double) * (size_t)cap);
  *rnp = rn, *nrp = 0;
  if (!rn) return -1;
  rn[nr++] = 0;
  for (int s = 0; s + 1 < nu && !fail; s++) {
    const double x0 = bp[s], x1 = bp[s + 1], mid = 0.5 * (x0 + x1);
    int inring = 0;
    for (int k = 0; k < a->n_stiffeners; k++)
      if (fabs(mid - a->stiffeners[k].radius) < 0.5 * a->stiffeners[k].width) inring = 1;
    int n;
    double *sz = NULL;
    const int room = DM_MESH_MAX_RADIAL - (nr - 1);
    if (inring && o->ring_edge_size > 0 && o->ring_edge_size < hring) {
      /* graded from both edges, where the stiff ring's corners make the
       * strain singular, to the ring's own size in its middle */
      n = dm_mesh_gap_cells(x0, x1, o->ring_edge_size, o->ring_edge_size, hring, o->grading, room,
                            &sz);
    } else if (inring) {
      const double nd = ceil((x1 - x0) / hring - 1e-6);
      n = nd > room ? -2 : (int)nd;
      sz = n > 0 ? malloc(sizeof(double) * (size_t)n) : NULL;
      if (n > 0 && !sz) n = -1;
      for (int i = 0; i < n; i++) sz[i] = (x1 - x0) / n;
    } else {
      /* without rings, cells shrink to a quarter towards the outer
       * electrode edge, where the field is singular: with electrodes to the
       * rim that is the free edge, whose compressed corner had one spurious
       * unstable mode on 0.25 mm cells at the end of the Gent disk's
       * stiffening branch (none on 0.125 mm cells; docs/bifurcation.md) */
      const double he = o->radial_size / 4;
      const int e0 = !a->n_stiffeners && fabs(x0 - a->electrode_radius) < 1e-9 * a->radius,
                e1 = !a->n_stiffeners && fabs(x1 - a->electrode_radius) < 1e-9 * a->radius;
      const double hr = o->ring_edge_size > 0 ? PetscMin(o->ring_edge_size, hring) : hring;
      const double ha = e0 ? he : s == 0 ? o->radial_size : hr, hb = e1 ? he : hr;
      n = dm_mesh_gap_cells(x0, x1, PetscMin(ha, o->radial_size), PetscMin(hb, o->radial_size),
                            o->radial_size, o->grading, room, &sz);
    }
    if (n < 0) {
      fail = n;
      break;
    }
    if (nr + n > cap) {
      while (nr + n > cap) cap *= 2;
      double *nrn = realloc(rn, sizeof(double) * (size_t)cap);
      if (!nrn) {
        free(sz);
        fail = -1;
        break;
      }
      rn = nrn;
    }
    for (int i = 0; i < n; i++) rn[nr] = rn[nr - 1] + sz[i], nr++;
    rn[nr - 1] = x1;
    free(sz);
  }
  *rnp = rn, *nrp = nr;
  return fail;
}

/* The section's cells: the sheet's NR x NZ grid on the radial nodes rn and
 * the node levels zl, then nh rows of ring cells above the cells under a
 * ring footprint, their top following the ring's profile. Vertex
 * coordinates (m, the imperfection's bump added) in *xyp, cells (4 vertex
 * indices) in *cellsp, the material per cell (0 elastomer, 1 ring) in
 * *matp; counts in *nvp, *ncp. The arrays are allocated (free them). */
static PetscErrorCode section_cells(const dm_actuator *a, const dm_meshopts *o, const double *rn,
                                    int NR, const double *zl, int NZ, double **xyp, int **cellsp,
                                    int **matp, int *nvp, int *ncp)
{
  PetscFunctionBeginUser;
  /* vertex grid of the sheet, then ring vertices above it */
  int nv = (NR + 1) * (NZ + 1), ncell = NR * NZ;
  const int nh = o->ring_height_elements;
  int *ring_of = malloc(sizeof(int) * (size_t)NR); /* ring of a top cell, -1 none */
  for (int i = 0; i < NR; i++) {
    ring_of[i] = -1;
    const double mid = 0.5 * (rn[i] + rn[i + 1]);
    for (int k = 0; k < a->n_stiffeners; k++)
      if (fabs(mid - a->stiffeners[k].radius) < 0.5 * a->stiffeners[k].width) ring_of[i] = k;
  }
  /* ring vertex rows: for each radial node under a ring footprint */
  int *rv = malloc(sizeof(int) * (size_t)(NR + 1) * nh);
  for (int i = 0; i <= NR; i++) {
    const int under = (i < NR && ring_of[i] >= 0) || (i > 0 && ring_of[i - 1] >= 0);
    for (int k = 0; k < nh; k++) rv[i * nh + k] = under ? nv++ : -1;
  }
  for (int i = 0; i < NR; i++)
    if (ring_of[i] >= 0) ncell += nh;
  int *cells = malloc(sizeof(int) * 4 * (size_t)ncell);
  double *xy = malloc(sizeof(double) * 2 * (size_t)nv);
  int *mat = malloc(sizeof(int) * (size_t)ncell);
  const double ztop = a->layers * a->layer_thickness;
  for (int j = 0; j <= NZ; j++)
    for (int i = 0; i <= NR; i++) {
      const int v = j * (NR + 1) + i;
      xy[2 * v] = rn[i], xy[2 * v + 1] = zl[j];
    }
  for (int i = 0; i <= NR; i++) {
    if (rv[i * nh] < 0) continue;
    /* the ring this node belongs to (either neighbouring cell) */
    const int k = (i < NR && ring_of[i] >= 0) ? ring_of[i] : ring_of[i - 1];
    const double h = ring_height(&a->stiffeners[k], rn[i] - a->stiffeners[k].radius);
    for (int q = 0; q < nh; q++) {
      const int v = rv[i * nh + q];
      xy[2 * v] = rn[i], xy[2 * v + 1] = ztop + h * (q + 1) / nh;
    }
  }
  int c = 0;
  for (int j = 0; j < NZ; j++)
    for (int i = 0; i < NR; i++) {
      const int v0 = j * (NR + 1) + i;
      cells[4 * c] = v0, cells[4 * c + 1] = v0 + 1, cells[4 * c + 2] = v0 + NR + 2,
                cells[4 * c + 3] = v0 + NR + 1;
      mat[c++] = 0;
    }
  for (int i = 0; i < NR; i++) {
    if (ring_of[i] < 0) continue;
    for (int q = 0; q < nh; q++) {
      const int b0 = q ? rv[i * nh + q - 1] : NZ * (NR + 1) + i;
      const int b1 = q ? rv[(i + 1) * nh + q - 1] : NZ * (NR + 1) + i + 1;
      cells[4 * c] = b0, cells[4 * c + 1] = b1, cells[4 * c + 2] = rv[(i + 1) * nh + q],
                cells[4 * c + 3] = rv[i * nh + q];
      mat[c++] = 1;
    }
  }
  /* imperfection: a stress-free bump of the reference shape */
  for (int v = 0; v < nv; v++) {
    const double r = xy[2 * v] / a->radius;
    xy[2 * v + 1] += o->imperfection * (1 - r * r);
  }
  free(ring_of), free(rv);
  *xyp = xy, *cellsp = cells, *matp = mat, *nvp = nv, *ncp = ncell;
  PetscFunctionReturn(0);
}

/* The labels of the section from its geometry: material per cell; bc on
 * edges (1 axis, 2 bottom face, 4 rim, 100 + k electrode k) and vertices
 * (3 the rim's bottom corner); top and bottom face vertices. */
static PetscErrorCode label_section(DM dm, const dm_actuator *a, const dm_meshopts *o,
                                    double length, const int *mat)
{
  const double ztop = a->layers * a->layer_thickness;
  PetscFunctionBeginUser;
  /* labels from geometry (vertex numbering is kept: cell c's point is c) */
  DMLabel lmat, lbc, ltop, lbot;
  PetscCall(DMCreateLabel(dm, "material"));
  PetscCall(DMCreateLabel(dm, "bc"));
  PetscCall(DMCreateLabel(dm, "top"));
  PetscCall(DMCreateLabel(dm, "bottom"));
  PetscCall(DMGetLabel(dm, "material", &lmat));
  PetscCall(DMGetLabel(dm, "bc", &lbc));
  PetscCall(DMGetLabel(dm, "top", &ltop));
  PetscCall(DMGetLabel(dm, "bottom", &lbot));
  PetscInt cs, ce, es, ee, vs, ve;
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cs, &ce));
  PetscCall(DMPlexGetDepthStratum(dm, 1, &es, &ee));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
  for (PetscInt p = cs; p < ce; p++) PetscCall(DMLabelSetValue(lmat, p, mat[p - cs]));
  Vec coords;
  PetscSection cs_;
  const PetscScalar *X;
  DM cdm;
  PetscCall(DMGetCoordinateDM(dm, &cdm));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMGetLocalSection(cdm, &cs_));
  PetscCall(VecGetArrayRead(coords, &X));
  const double tol = 1e-6 * a->layer_thickness / length, Rn = a->radius / length;
  for (PetscInt e = es; e < ee; e++) {
    const PetscInt *cone;
    PetscInt off0, off1;
    PetscCall(DMPlexGetCone(dm, e, &cone));
    PetscCall(PetscSectionGetOffset(cs_, cone[0], &off0));
    PetscCall(PetscSectionGetOffset(cs_, cone[1], &off1));
    const double r0 = X[off0], z0 = X[off0 + 1], r1 = X[off1], z1 = X[off1 + 1];
    const double rm = 0.5 * (r0 + r1);
    /* reference z without the imperfection bump */
    const double b0 = o->imperfection / length * (1 - pow(r0 / Rn, 2)),
                 b1 = o->imperfection / length * (1 - pow(r1 / Rn, 2));
    const double zr0 = z0 - b0, zr1 = z1 - b1;
    if (fabs(r0) < tol && fabs(r1) < tol) PetscCall(DMLabelSetValue(lbc, e, 1));
    if (fabs(zr0) < tol && fabs(zr1) < tol) PetscCall(DMLabelSetValue(lbc, e, 2));
    if (fabs(r0 - Rn) < tol && fabs(r1 - Rn) < tol) PetscCall(DMLabelSetValue(lbc, e, 4));
    for (int k = 0; k < a->n_electrodes; k++) {
      const double zi = a->electrodes[k].interface * a->layer_thickness / length;
      if (fabs(zr0 - zi) < tol && fabs(zr1 - zi) < tol &&
          rm <= a->electrodes[k].r_outer / length + tol &&
          rm >= a->electrodes[k].r_inner / length - tol)
        PetscCall(DMLabelSetValue(lbc, e, 100 + k));
    }
  }
  const double zt = ztop / length;
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(cs_, v, &off));
    const double r = X[off], z = X[off + 1] - o->imperfection / length * (1 - pow(X[off] / Rn, 2));
    if (fabs(z - zt) < tol) PetscCall(DMLabelSetValue(ltop, v, 1));
    if (fabs(z) < tol) PetscCall(DMLabelSetValue(lbot, v, 1));
    if (fabs(z) < tol && fabs(r - Rn) < tol) PetscCall(DMLabelSetValue(lbc, v, 3));
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphMeshCreateAxisym(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *o,
                                       double length, DM *dm, PetscInt *ncells)
{
  PetscMPIInt rank;
  double *bp = NULL, *rn = NULL;
  int nr = 0;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const int nu = radial_breakpoints(a, &bp);
  int fail = bp ? radial_nodes(a, o, bp, nu, &rn, &nr) : -1;
  PetscCheck(bp && rn, comm, PETSC_ERR_MEM, "out of memory building the mesh");
  /* node levels through the sheet: every layer's interfaces with the
   * coupled potential; with the prescribed field the per-layer rows too,
   * unless a stack layout is asked for (dm_mesh_stack_levels) */
  double zl[DM_MAX_LAYERS * 16 + 2];
  const int NZ = dm_mesh_stack_levels(a, o, dm_meshopts_stacked(o) ? 0 : o->layer_elements, zl) - 1;
  if (!fail && (double)(nr - 1) * NZ > DM_MESH_MAX_CELLS) fail = -2;
  if (fail) {
    free(bp), free(rn);
    PetscCheck(fail != -1, comm, PETSC_ERR_MEM, "out of memory building the mesh");
    /* formatted here: PETSc's printf appends a '.' to %g */
    char msg[512];
    snprintf(msg, sizeof msg,
             "options -mesh_radial_size %g m, -mesh_grading %g, -mesh_ring_elements %d, "
             "-mesh_layer_elements %d: the mesh would need more than %d radial cells or %d "
             "cells in all; use coarser values",
             o->radial_size, o->grading, o->ring_elements, o->layer_elements, DM_MESH_MAX_RADIAL,
             DM_MESH_MAX_CELLS);
    SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s", msg);
  }
  const int NR = nr - 1; /* radial cells */
  double *xy;
  int *cells, *mat, nv, ncell;
  PetscCall(section_cells(a, o, rn, NR, zl, NZ, &xy, &cells, &mat, &nv, &ncell));
  for (int v = 0; v < 2 * nv; v++) xy[v] /= length;
  PetscCall(DMPlexCreateFromCellListPetsc(comm, 2, rank ? 0 : ncell, rank ? 0 : nv, 4, PETSC_TRUE,
                                          cells, 2, xy, dm));
  PetscCall(label_section(*dm, a, o, length, mat));
  free(bp), free(rn), free(cells), free(xy), free(mat);
  if (ncells) *ncells = NR;
  PetscFunctionReturn(0);
}
