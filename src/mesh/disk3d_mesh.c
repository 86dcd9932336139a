/* Hexahedral mesh of the actuator disk extruded through the stack.
 *
 * In plane a structured O-grid (mapped mesh): a square around the centre,
 * rings that blend from the square to circles, then circles out to the rim,
 * with a circle of nodes on every electrode edge (the prescribed field jumps
 * there) and the radial size graded down to -mesh_edge_size around it. The
 * stiffeners are embedded curve elements (fem.h), so the in-plane mesh need
 * not follow them: one mesh serves every pattern. Through the thickness
 * (prescribed field) elements span the bottom passive layer and the active
 * block, the field's jumps integrated layer by layer, with the top passive
 * layer its own element (layered, the default), or element boundaries lie on
 * the passive/active interfaces (conforming); with the coupled potential on
 * every layer interface (the electrodes are boundaries of the potential).
 * Built for a quarter (x, y >= 0), a half (y >= 0) or the whole disk. */
#include "demorph/mesh.h"
#include "stack.h"

#include <math.h>
#include <petscdmplex.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* radii of the node circles from r0 to the rim: graded to the edge size at
 * the electrode edge re, at most h elsewhere */
static int ring_radii(double r0, double hc, double re, double R, double h, double he, double *rr,
                      int cap)
{
  double *sz = NULL;
  int n = 0;
  rr[n++] = r0;
  int k = dm_mesh_gap_cells(r0, re, hc, he, h, 1.3, cap / 2, &sz);
  for (int i = 0; i < k && n < cap; i++) rr[n] = rr[n - 1] + sz[i], n++;
  free(sz);
  if (k <= 0) return -1;
  rr[n - 1] = re;
  if (R > re * (1 + 1e-12)) {
    k = dm_mesh_gap_cells(re, R, he, h, h, 1.3, cap / 2, &sz);
    for (int i = 0; i < k && n < cap; i++) rr[n] = rr[n - 1] + sz[i], n++;
    free(sz);
    if (k <= 0) return -1;
    rr[n - 1] = R;
  }
  return n;
}

typedef struct {
  double x, y;
  int id;
} pt2;

static int cmp_pt(const void *a, const void *b)
{
  const pt2 *p = a, *q = b;
  const double s = 1e-7;
  const long px = lround(p->x / s), qx = lround(q->x / s), py = lround(p->y / s),
             qy = lround(q->y / s);
  if (px != qx) return px < qx ? -1 : 1;
  return (py > qy) - (py < qy);
}

/* Q2 nodes of the cells on 2 NZ + 1 planes, 3 or 4 fields: a lower bound
 * of the 3D mesh's unknowns */
static double mesh3d_unknowns(const dm_actuator *a, const dm_meshopts *o, double cells2d)
{
  const double nzmin = dm_meshopts_prescribed(o) ? o->stack_elements : a->layers;
  return (dm_meshopts_prescribed(o) ? 3 : 4) * 4 * cells2d * (2 * nzmin + 1);
}

/* bytes per unknown of a whole run, lower bounds from the peak RSS measured
 * (docs/performance.md): MUMPS 18-19 kB on the 75k and 226k unknown quarters,
 * GMRES + GAMG 12 kB on 38k unknowns (growing linearly) */
static double solver_bytes(const char *solver)
{
  return !strcmp(solver, "iterative") ? 12e3 : 18e3;
}

double dm_meshopts_memory(const dm_meshopts *o)
{
  if (o->solver_memory > 0) return o->solver_memory;
  return (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
}

/* the 3D mesh's in-plane cells (the O-grid of DemorphMeshCreateDisk3D) */
static double mesh3d_cells2d(const dm_actuator *a, const dm_meshopts *o)
{
  const double R = a->radius, h = o->inplane_size, he = o->edge_size;
  double re = a->electrode_radius;
  for (int k = 0; k < a->n_electrodes; k++) re = fmin(re, a->electrodes[k].r_outer);
  const int m = PetscMax(2, (int)ceil(M_PI * R / (4 * h)));
  const double sq = 0.22 * R;
  double *rr = malloc(sizeof(double) * 4096);
  if (!rr) return 0;
  const int nring = ring_radii(sq, fmin(sq / m, h), re, R, h, he, rr, 4096);
  free(rr);
  return nring > 1 ? (double)dm_meshopts_quadrants(o) * ((double)m * m + (nring - 1) * 2.0 * m) : 0;
}

void dm_meshopts_choose_solver(const dm_actuator *a, dm_meshopts *o)
{
  if (strcmp(o->solver, "auto")) {
    snprintf(o->solver_reason, sizeof o->solver_reason, "-solver %.32s", o->solver);
    return;
  }
  if (o->dimension != 3) {
    snprintf(o->solver, sizeof o->solver, "direct");
    snprintf(o->solver_reason, sizeof o->solver_reason, "auto: the axisymmetric problem");
    return;
  }
  const double n = mesh3d_unknowns(a, o, mesh3d_cells2d(a, o)), have = dm_meshopts_memory(o);
  const int direct = !(have > 0) || solver_bytes("direct") * n <= have;
  snprintf(o->solver, sizeof o->solver, "%s", direct ? "direct" : "iterative");
  snprintf(o->solver_reason, sizeof o->solver_reason,
           direct ? "auto: the direct solver fits (about %.3g unknowns, %.3g GB of %.3g GB)"
                  : "auto: the direct solver would need %.3g GB for about %.3g unknowns, more "
                    "than the %.3g GB available",
           direct ? n : solver_bytes("direct") * n / 1e9,
           direct ? solver_bytes("direct") * n / 1e9 : n, have / 1e9);
}

/* The quarter O-grid: the centre square of half side sq ((m+1)^2 vertices),
 * then the node circles rr[1..nring-1] (2m+1 vertices each) that blend from
 * the square to circles by rb. Vertices (m) in *qxp (2 per vertex, *nqp of
 * them), quadrilaterals in *qcp (4 per cell, *nqcp of them); allocated. */
static void quarter_grid(int m, double sq, double rb, const double *rr, int nring, double **qxp,
                         int *nqp, int **qcp, int *nqcp)
{
  /* quarter vertices: square (m+1)^2, then rings 1..nring-1 of 2m+1 */
  const int nsq = (m + 1) * (m + 1), nq = nsq + (nring - 1) * (2 * m + 1);
  double *qx = malloc(sizeof(double) * 2 * (size_t)nq);
  for (int i = 0; i <= m; i++)
    for (int j = 0; j <= m; j++)
      qx[2 * (i * (m + 1) + j)] = sq * i / m, qx[2 * (i * (m + 1) + j) + 1] = sq * j / m;
  /* index of ring i (0 = the square's boundary), arc node j */
  const int nj = 2 * m + 1;
#define RV(i, j)                                                                                   \
  ((i) == 0 ? ((j) <= m ? m * (m + 1) + (j) : (2 * m - (j)) * (m + 1) + m)                         \
            : nsq + ((i)-1) * nj + (j))
  for (int i = 1; i < nring; i++)
    for (int j = 0; j < nj; j++) {
      const double th = 0.5 * M_PI * j / (2 * m), rho = rr[i];
      const double Sx = j <= m ? sq : sq * (2 * m - j) / m, Sy = j <= m ? sq * j / m : sq;
      const double beta = fmin(1.0, (rho - sq) / (rb - sq));
      const int v = RV(i, j);
      qx[2 * v] = (1 - beta) * Sx * rho / sq + beta * rho * cos(th);
      qx[2 * v + 1] = (1 - beta) * Sy * rho / sq + beta * rho * sin(th);
      if (j == 0) qx[2 * v + 1] = 0;
      if (j == 2 * m) qx[2 * v] = 0;
    }
  const int nqc = m * m + (nring - 1) * 2 * m;
  int *qc = malloc(sizeof(int) * 4 * (size_t)nqc), c = 0;
  for (int i = 0; i < m; i++)
    for (int j = 0; j < m; j++) {
      int *q = &qc[4 * c++];
      q[0] = i * (m + 1) + j, q[1] = (i + 1) * (m + 1) + j, q[2] = (i + 1) * (m + 1) + j + 1,
      q[3] = i * (m + 1) + j + 1;
    }
  for (int i = 0; i + 1 < nring; i++)
    for (int j = 0; j < 2 * m; j++) {
      int *q = &qc[4 * c++];
      q[0] = RV(i, j), q[1] = RV(i + 1, j), q[2] = RV(i + 1, j + 1), q[3] = RV(i, j + 1);
    }
#undef RV
  *qxp = qx, *nqp = nq, *qcp = qc, *nqcp = nqc;
}

/* The solved quadrants (1, 2 or 4) as rotated copies of the quarter's nq
 * vertices qx, shared vertices merged: *xy2p the n2 distinct in-plane
 * vertices, *mapp the merged index of quadrant k's vertex v at k nq + v;
 * allocated. */
static void merge_quadrants(int nquad, const double *qx, int nq, double **xy2p, int *n2p,
                            int **mapp)
{
  pt2 *all = malloc(sizeof(pt2) * (size_t)nquad * nq);
  for (int k = 0; k < nquad; k++)
    for (int v = 0; v < nq; v++) {
      const double x = qx[2 * v], y = qx[2 * v + 1];
      pt2 *p = &all[k * nq + v];
      p->x = k == 0 ? x : k == 1 ? -y : k == 2 ? -x : y;
      p->y = k == 0 ? y : k == 1 ? x : k == 2 ? -y : -x;
      p->id = k * nq + v;
    }
  qsort(all, (size_t)nquad * nq, sizeof(pt2), cmp_pt);
  int *map = malloc(sizeof(int) * (size_t)nquad * nq), n2 = 0;
  double *xy2 = malloc(sizeof(double) * 2 * (size_t)nquad * nq);
  for (int i = 0; i < nquad * nq; i++) {
    if (!i || cmp_pt(&all[i], &all[i - 1])) {
      xy2[2 * n2] = all[i].x, xy2[2 * n2 + 1] = all[i].y;
      n2++;
    }
    map[all[i].id] = n2 - 1;
  }
  free(all);
  *xy2p = xy2, *n2p = n2, *mapp = map;
}

/* Labels from the flat geometry: bc (1 mirror x = 0, 2 mirror y = 0, 3 the
 * rim's bottom edge, 4 the rim, 5 the bottom centre, 6 the bottom rim on
 * +x of y = 0, 7 the bottom rim on +y of x = 0, 100 + k electrode k), top and bottom face vertices,
 * the material (0 everywhere: the stiffeners are embedded lines). */
static PetscErrorCode label_disk(DM dm, const dm_actuator *a, int nquad, double length)
{
  const double t = a->layer_thickness, R = a->radius;
  PetscFunctionBeginUser;
  /* labels from geometry, on every point whose closure vertices all satisfy
   * the condition (faces, edges, vertices: the Q2 nodes on them) */
  DMLabel lbc, ltop, lbot, lmat;
  PetscCall(DMCreateLabel(dm, "bc"));
  PetscCall(DMCreateLabel(dm, "top"));
  PetscCall(DMCreateLabel(dm, "bottom"));
  PetscCall(DMCreateLabel(dm, "material"));
  PetscCall(DMGetLabel(dm, "bc", &lbc));
  PetscCall(DMGetLabel(dm, "top", &ltop));
  PetscCall(DMGetLabel(dm, "bottom", &lbot));
  PetscCall(DMGetLabel(dm, "material", &lmat));
  Vec coords;
  PetscSection csec;
  const PetscScalar *X;
  DM cdm;
  PetscInt pstart, pend, vs, ve, cs, ce;
  PetscCall(DMGetCoordinateDM(dm, &cdm));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMGetLocalSection(cdm, &csec));
  PetscCall(DMPlexGetChart(dm, &pstart, &pend));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cs, &ce));
  for (PetscInt p = cs; p < ce; p++) PetscCall(DMLabelSetValue(lmat, p, 0));
  PetscCall(VecGetArrayRead(coords, &X));
  const double tol = 1e-6 * t / length, Rn = R / length, zt = a->layers * t / length;
  for (PetscInt p = pstart; p < pend; p++) {
    if (p >= cs && p < ce) continue;
    PetscInt ncl, *cl = NULL;
    int onx = 1, ony = 1, rimb = 1, rim = 1, top = 1, nvx = 0, el[DM_MAX_LAYERS + 1];
    /* electrode labels hold the coupled potential's conditions: none for
     * polygon zones (prescribed field only) */
    const int nel = a->masks ? 0 : PetscMin(a->n_electrodes, DM_MAX_LAYERS + 1);
    for (int k = 0; k < nel; k++) el[k] = 1;
    PetscCall(DMPlexGetTransitiveClosure(dm, p, PETSC_TRUE, &ncl, &cl));
    for (PetscInt j = 0; j < ncl; j++) {
      const PetscInt q = cl[2 * j];
      PetscInt off;
      if (q < vs || q >= ve) continue;
      PetscCall(PetscSectionGetOffset(csec, q, &off));
      const double x = X[off], y = X[off + 1], z = X[off + 2], r = hypot(x, y);
      onx &= fabs(x) < tol, ony &= fabs(y) < tol;
      rim &= fabs(r - Rn) < 1e-6 * Rn;
      rimb &= fabs(r - Rn) < 1e-6 * Rn && fabs(z) < tol;
      top &= fabs(z - zt) < tol;
      for (int k = 0; k < nel; k++) {
        const double zi = a->electrodes[k].interface * t / length;
        el[k] &= fabs(z - zi) < tol && r <= a->electrodes[k].r_outer / length * (1 + 1e-9) &&
                 r >= a->electrodes[k].r_inner / length * (1 - 1e-9) - tol;
      }
      nvx++;
    }
    PetscCall(DMPlexRestoreTransitiveClosure(dm, p, PETSC_TRUE, &ncl, &cl));
    if (!nvx) continue;
    if (onx && nquad == 1) PetscCall(DMLabelSetValue(lbc, p, 1));
    if (ony && nquad <= 2) PetscCall(DMLabelSetValue(lbc, p, 2));
    if (rimb) PetscCall(DMLabelSetValue(lbc, p, 3));
    if (rim) PetscCall(DMLabelSetValue(lbc, p, 4));
    if (top && p >= vs && p < ve) PetscCall(DMLabelSetValue(ltop, p, 1));
    if (p >= vs && p < ve) {
      PetscInt off;
      PetscCall(PetscSectionGetOffset(csec, p, &off));
      if (fabs(X[off + 2]) < tol) PetscCall(DMLabelSetValue(lbot, p, 1));
    }
    if (p >= vs && p < ve && onx && ony) {
      PetscInt off;
      PetscCall(PetscSectionGetOffset(csec, p, &off));
      if (fabs(X[off + 2]) < tol) PetscCall(DMLabelSetValue(lbc, p, 5)); /* bottom centre */
    }
    if (p >= vs && p < ve && ony && rimb) {
      PetscInt off;
      PetscCall(PetscSectionGetOffset(csec, p, &off));
      if (X[off] > 0) PetscCall(DMLabelSetValue(lbc, p, 6)); /* bottom rim on +x */
    }
    if (p >= vs && p < ve && onx && rimb) {
      PetscInt off;
      PetscCall(PetscSectionGetOffset(csec, p, &off));
      if (X[off + 1] > 0) PetscCall(DMLabelSetValue(lbc, p, 7)); /* bottom rim on +y */
    }
    for (int k = 0; k < nel; k++)
      if (el[k]) PetscCall(DMLabelSetValue(lbc, p, 100 + k));
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  PetscFunctionReturn(0);
}

/* The imperfection's lift of the reference sheet (after the labels) */
static PetscErrorCode lift_sheet(DM dm, const dm_meshopts *o, double Rn, double length)
{
  PetscFunctionBeginUser;
  /* the imperfection, after the labels (which read the flat heights): every
   * vertex column lifted by w(x, y), so that the sheet keeps its thickness
   * and the cells their in-plane map (a point's reference coordinates in a
   * cell are those of the flat cell at the same x, y and height above the
   * lifted bottom face) */
  if (o->imperfection_amplitude != 0) {
    Vec gc;
    PetscScalar *G;
    PetscInt n;
    PetscCall(DMGetCoordinates(dm, &gc));
    PetscCall(VecGetLocalSize(gc, &n));
    PetscCall(VecGetArray(gc, &G));
    for (PetscInt i = 0; i + 2 < n; i += 3)
      G[i + 2] += dm_meshopts_lift(o, Rn, PetscRealPart(G[i]), PetscRealPart(G[i + 1])) / length;
    PetscCall(VecRestoreArray(gc, &G));
    PetscCall(DMSetCoordinates(dm, gc));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphMeshCreateDisk3D(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *o,
                                       double length, DM *dm, PetscInt *ncells)
{
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const double R = a->radius, h = o->inplane_size, he = o->edge_size;
  double re = a->electrode_radius;
  for (int k = 0; k < a->n_electrodes; k++) re = fmin(re, a->electrodes[k].r_outer);
  /* quarter O-grid: m cells along each side of the centre square, 2 m along
   * each quarter circle (rim cells about h long) */
  const int m = PetscMax(2, (int)ceil(M_PI * R / (4 * h)));
  const double sq = 0.22 * R, rb = 2 * sq; /* square half side; blend ends at rb */
  double *rr = malloc(sizeof(double) * 4096);
  const int nring = ring_radii(sq, fmin(sq / m, h), re, R, h, he, rr, 4096);
  PetscCheck(nring > 1, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "3D mesh: too many radial cells (raise -mesh_inplane_size / -mesh_edge_size)");
  {
    /* refuse a mesh the chosen solver cannot hold before building it (tiny
     * sizes ran for minutes, then out of memory): Q2 nodes of the quadrants'
     * cells on 2 NZ + 1 planes, 3 or 4 fields, and the 18-19 kB per unknown
     * MUMPS took on the 75k and 226k unknown quarters (docs/performance.md);
     * NZ and the bytes per unknown are lower bounds, so only a mesh that
     * cannot fit is refused */
    const double cells2d =
        (double)dm_meshopts_quadrants(o) * ((double)m * m + (nring - 1) * 2.0 * m);
    const double unknowns = mesh3d_unknowns(a, o, cells2d),
                 need = solver_bytes(o->solver) * unknowns, have = dm_meshopts_memory(o);
    if (have > 0 && need > have) {
      free(rr);
      SETERRQ(comm, PETSC_ERR_USER_INPUT,
              "options -mesh_inplane_size %g m, -mesh_edge_size %g m: the 3D mesh would have "
              "%.3g in-plane cells and about %.3g unknowns, which need about %.3g GB with the "
              "%s solver, more than the %.3g GB available (-solver_memory, default the "
              "machine's memory); raise the sizes or solve a symmetric design with -symmetry "
              "half or quarter",
              h, he, cells2d, unknowns, need / 1e9, o->solver, have / 1e9);
    }
  }
  double *qx;
  int *qc, nq, nqc;
  quarter_grid(m, sq, rb, rr, nring, &qx, &nq, &qc, &nqc);
  /* quadrants by rotation (orientation kept), shared vertices merged */
  const int nquad = dm_meshopts_quadrants(o);
  double *xy2;
  int *map, n2;
  merge_quadrants(nquad, qx, nq, &xy2, &n2, &map);
  /* through the thickness: z levels (m) */
  double zl[DM_MAX_LAYERS * 16 + 2];
  const int nz = dm_mesh_stack_levels(a, o, dm_meshopts_stacked(o) ? 0 : 1, zl);
  const int NZ = nz - 1, nv = n2 * nz, nc = nquad * nqc * NZ;
  double *xyz = malloc(sizeof(double) * 3 * (size_t)nv);
  int *cells = malloc(sizeof(int) * 8 * (size_t)nc);
  for (int k = 0; k < nz; k++)
    for (int v = 0; v < n2; v++) {
      xyz[3 * (k * n2 + v)] = xy2[2 * v] / length;
      xyz[3 * (k * n2 + v) + 1] = xy2[2 * v + 1] / length;
      xyz[3 * (k * n2 + v) + 2] = zl[k] / length;
    }
  int c = 0;
  for (int k = 0; k < NZ; k++)
    for (int qd = 0; qd < nquad; qd++)
      for (int e = 0; e < nqc; e++) {
        int *hx = &cells[8 * c++], b[4];
        for (int i = 0; i < 4; i++) b[i] = map[qd * nq + qc[4 * e + i]];
        /* PETSc's hexahedron: bottom face clockwise seen from above (its
         * normal points out of the cell), top face counter-clockwise */
        hx[0] = k * n2 + b[0], hx[1] = k * n2 + b[3], hx[2] = k * n2 + b[2], hx[3] = k * n2 + b[1];
        for (int i = 0; i < 4; i++) hx[4 + i] = (k + 1) * n2 + b[i];
      }
  PetscCall(DMPlexCreateFromCellListPetsc(comm, 3, rank ? 0 : nc, rank ? 0 : nv, 8, PETSC_TRUE,
                                          cells, 3, xyz, dm));
  free(rr), free(qx), free(qc), free(map), free(xy2), free(xyz), free(cells);
  PetscCall(label_disk(*dm, a, nquad, length));
  PetscCall(lift_sheet(*dm, o, R / length, length));
  if (ncells) *ncells = nc;
  PetscFunctionReturn(0);
}
