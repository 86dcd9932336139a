#include "demorph/simulate.h"

#include "demorph/fem.h"

#include <math.h>
#include <petscdmplex.h>
#include <petscviewer.h>
#include <stdlib.h>
#include <string.h>

static PetscErrorCode bc_zero(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  for (PetscInt c = 0; c < Nc; c++) u[c] = 0.0;
  return 0;
}

static PetscErrorCode bc_volt(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                              PetscScalar *u, void *ctx)
{
  u[0] = *(const PetscReal *)ctx;
  return 0;
}

/* Solver defaults the user can override with -snes_* / -ksp_* / -pc_*: plain
 * Newton steps (the saddle point defeats backtracking on |F|^2, PHYSICS.md),
 * a direct solver that pivots (MUMPS), and an absolute floor so a converged
 * state is not refused for round-off. */
static PetscErrorCode set_default(const char *name, const char *value)
{
  PetscBool set;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, name, &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, name, value));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimCreate(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *mo,
                                dm_sim *s)
{
  DM dist = NULL;
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  s->act = *a;
  s->mesh = *mo;
  const dm_params pe = dm_material_params(&a->elastomer);
  s->L = a->layer_thickness;
  s->S = pe.mu;
  s->V0 = a->layer_thickness * sqrt(pe.mu / pe.eps);
  PetscCall(DemorphMeshCreateAxisym(comm, a, mo, s->L, &s->dm, &s->ncells));
  PetscCall(DMSetFromOptions(s->dm));
  PetscCall(DMPlexDistribute(s->dm, 0, NULL, &dist));
  if (dist) {
    PetscCall(DMDestroy(&s->dm));
    s->dm = dist;
  }
  /* nondimensional materials: 0 elastomer, 1 rings */
  const dm_params ps = dm_material_params(&a->stiffener_material);
  const dm_params p[2] = {{1.0, pe.kappa / pe.mu, pe.jlim, pe.c2 / pe.mu, 1.0},
                          {ps.mu / pe.mu, ps.kappa / pe.mu, ps.jlim, 0.0, ps.eps / pe.eps}};
  const dm_model *m[2] = {dm_model_find(a->elastomer.model), dm_model_find("neohookean")};
  PetscCall(DemorphFESetUp2D(s->dm, DM_FE_AXISYMMETRIC, 2, m[0], &p[0]));
  PetscCall(DemorphFESetMaterials(s->dm, "material", 2, m, p));
  DMLabel bc;
  PetscCall(DMGetLabel(s->dm, "bc", &bc));
  const PetscInt axis = 1, corner = 3, c0 = 0, c1 = 1;
  PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "axis", bc, 1, &axis, 0, 1, &c0,
                          (void (*)(void))bc_zero, NULL, NULL, NULL));
  if (!strcmp(mo->support, "clamped")) {
    const PetscInt edge = 4;
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "clamped_rim", bc, 1, &edge, 0, 0, NULL,
                            (void (*)(void))bc_zero, NULL, NULL, NULL));
  } else
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, "rim_z", bc, 1, &corner, 0, 1, &c1,
                            (void (*)(void))bc_zero, NULL, NULL, NULL));
  /* one essential condition per voltage channel, its value s->chat[c]
   * (channel 0 is ground), so that channels can be driven independently */
  PetscInt *ids;
  PetscCall(PetscMalloc1(a->n_electrodes + 1, &ids));
  for (int c = 0; c < a->n_channels; c++) {
    PetscInt ne = 0;
    char name[32];
    for (int k = 0; k < a->n_electrodes; k++)
      if (a->electrodes[k].channel == c) ids[ne++] = 100 + k;
    if (!ne) continue;
    snprintf(name, sizeof name, c ? "channel_%d" : "ground", c);
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, name, bc, ne, ids, 1, 0, NULL,
                            (void (*)(void))bc_volt, NULL, &s->chat[c], NULL));
  }
  PetscCall(PetscFree(ids));
  PetscCall(DMPlexSetSNESLocalFEM(s->dm, NULL, NULL, NULL));
  PetscCall(DemorphFESetFusedAssembly(s->dm));
  PetscCall(set_default("-snes_linesearch_type", "basic"));
  PetscCall(set_default("-ksp_type", "preonly"));
  PetscCall(set_default("-pc_type", "lu"));
  PetscCall(set_default("-pc_factor_mat_solver_type", "mumps"));
  PetscCall(set_default("-snes_atol", "1e-9"));
  PetscCall(set_default("-snes_rtol", "1e-9"));
  PetscCall(set_default("-snes_stol", "1e-12"));
  PetscCall(set_default("-snes_max_it", "25"));
  PetscCall(SNESCreate(comm, &s->snes));
  PetscCall(SNESSetDM(s->snes, s->dm));
  PetscCall(SNESSetFromOptions(s->snes));
  PetscCall(DMCreateGlobalVector(s->dm, &s->u));
  PetscCall(PetscObjectSetName((PetscObject)s->u, "solution"));
  PetscCall(VecSet(s->u, 0.0));
  PetscCall(VecGetSize(s->u, &s->ndofs));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimDestroy(dm_sim *s)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&s->u));
  PetscCall(SNESDestroy(&s->snes));
  PetscCall(DMDestroy(&s->dm));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimSetVoltage(dm_sim *s, double volts)
{
  s->vhat = volts / s->V0;
  for (int c = 0; c < s->act.n_channels; c++) s->chat[c] = s->act.channel_scale[c] * s->vhat;
  return 0;
}

/* Vertices on rank 0 as rows (R, Z, u_r, u_z), nondimensional: all of them,
 * or those with value 1 of the vertex label `only`. */
static PetscErrorCode gather_vertices(dm_sim *s, const char *only, PetscInt *n, PetscReal **rows)
{
  Vec loc, coords;
  PetscSection sec, csec;
  DM cdm;
  const PetscScalar *U, *X;
  PetscMPIInt rank, size;
  MPI_Comm comm;
  PetscInt vs, ve;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetComm((PetscObject)s->dm, &comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(DMGetLocalVector(s->dm, &loc));
  PetscCall(DMPlexInsertBoundaryValues(s->dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
  PetscCall(DMGlobalToLocal(s->dm, s->u, INSERT_VALUES, loc));
  PetscCall(DMGetLocalSection(s->dm, &sec));
  PetscCall(DMGetCoordinateDM(s->dm, &cdm));
  PetscCall(DMGetCoordinatesLocal(s->dm, &coords));
  PetscCall(DMGetLocalSection(cdm, &csec));
  PetscCall(DMPlexGetDepthStratum(s->dm, 0, &vs, &ve));
  DMLabel lab = NULL;
  if (only) PetscCall(DMGetLabel(s->dm, only, &lab));
  PetscReal *mine;
  PetscInt nm = 0;
  PetscCall(PetscMalloc1(4 * (ve - vs) + 1, &mine));
  PetscCall(VecGetArrayRead(loc, &U));
  PetscCall(VecGetArrayRead(coords, &X));
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt uo, xo, val = 1;
    if (lab) PetscCall(DMLabelGetValue(lab, v, &val));
    if (val != 1) continue;
    PetscCall(PetscSectionGetFieldOffset(sec, v, 0, &uo));
    PetscCall(PetscSectionGetOffset(csec, v, &xo));
    mine[4 * nm] = X[xo], mine[4 * nm + 1] = X[xo + 1];
    mine[4 * nm + 2] = U[uo], mine[4 * nm + 3] = U[uo + 1];
    nm++;
  }
  PetscCall(VecRestoreArrayRead(coords, &X));
  PetscCall(VecRestoreArrayRead(loc, &U));
  PetscCall(DMRestoreLocalVector(s->dm, &loc));
  PetscMPIInt cnt = (PetscMPIInt)(4 * nm), *counts = NULL, *displ = NULL;
  if (!rank) PetscCall(PetscMalloc2(size, &counts, size, &displ));
  PetscCallMPI(MPI_Gather(&cnt, 1, MPI_INT, counts, 1, MPI_INT, 0, comm));
  PetscInt tot = 0;
  *rows = NULL;
  if (!rank) {
    for (PetscMPIInt q = 0; q < size; q++) displ[q] = (PetscMPIInt)tot, tot += counts[q];
    PetscCall(PetscMalloc1(tot + 1, rows));
  }
  PetscCallMPI(MPI_Gatherv(mine, cnt, MPIU_REAL, *rows, counts, displ, MPIU_REAL, 0, comm));
  if (!rank) PetscCall(PetscFree2(counts, displ));
  PetscCall(PetscFree(mine));
  *n = tot / 4;
  PetscFunctionReturn(0);
}

static int cmp_r(const void *a, const void *b)
{
  const PetscReal x = ((const PetscReal *)a)[0], y = ((const PetscReal *)b)[0];
  return (x > y) - (x < y);
}

PetscErrorCode DemorphSimTopSurface(dm_sim *s, PetscInt *n, PetscReal **r, PetscReal **z,
                                    PetscReal *apex)
{
  PetscInt nv = 0;
  PetscReal *rows = NULL, ap = 0;
  PetscFunctionBeginUser;
  PetscCall(gather_vertices(s, "top", &nv, &rows));
  *n = 0, *r = *z = NULL;
  if (rows) {
    qsort(rows, (size_t)nv, 4 * sizeof(PetscReal), cmp_r);
    PetscCall(PetscMalloc2(nv + 1, r, nv + 1, z));
    PetscInt k = 0;
    for (PetscInt i = 0; i < nv; i++) {
      if (k && rows[4 * i] - rows[4 * (i - 1)] < 1e-9) continue; /* shared vertices */
      (*r)[k] = (rows[4 * i] + rows[4 * i + 2]) * s->L;
      (*z)[k] = (rows[4 * i + 1] + rows[4 * i + 3]) * s->L;
      k++;
    }
    const PetscReal zedge = k ? (*z)[k - 1] : 0;
    for (PetscInt i = 0; i < k; i++) (*z)[i] -= zedge;
    ap = k ? (*z)[0] : 0;
    *n = k;
    PetscCall(PetscFree(rows));
  }
  PetscCallMPI(MPI_Bcast(&ap, 1, MPIU_REAL, 0, PetscObjectComm((PetscObject)s->dm)));
  *apex = ap;
  PetscFunctionReturn(0);
}

/* vertex lookup by reference position: rows sorted by (Z, R) */
static int cmp_zr(const void *a, const void *b)
{
  const PetscReal *x = a, *y = b;
  if (x[1] < y[1] - 1e-9) return -1;
  if (x[1] > y[1] + 1e-9) return 1;
  return (x[0] > y[0]) - (x[0] < y[0]);
}

static const PetscReal *find_vertex(const PetscReal *rows, PetscInt n, PetscReal R, PetscReal Z)
{
  const PetscReal key[4] = {R, Z, 0, 0};
  PetscInt lo = 0, hi = n - 1;
  while (lo <= hi) {
    const PetscInt mid = (lo + hi) / 2;
    const int c = cmp_zr(key, rows + 4 * mid);
    if (!c || (fabs(rows[4 * mid] - R) < 1e-9 && fabs(rows[4 * mid + 1] - Z) < 1e-9))
      return rows + 4 * mid;
    if (c < 0)
      hi = mid - 1;
    else
      lo = mid + 1;
  }
  return NULL;
}

/* Principal log strains of F = (F_rr, F_rz, F_zr, F_zz, F_tt) ordered by
 * direction: e[0] radial (the in-plane principal direction closer to the
 * deformed radial line F e_R), e[1] hoop, e[2] thickness. */
static void principal(const double F[5], double e[3])
{
  /* left Cauchy-Green b = F F^T (current frame), its eigenpairs */
  const double b11 = F[0] * F[0] + F[1] * F[1], b12 = F[0] * F[2] + F[1] * F[3],
               b22 = F[2] * F[2] + F[3] * F[3];
  const double tr = b11 + b22, det = b11 * b22 - b12 * b12,
               disc = sqrt(fmax(0.25 * tr * tr - det, 0));
  const double l1 = 0.5 * tr + disc, l2 = fmax(0.5 * tr - disc, 1e-300);
  /* eigenvector of l1 against the deformed radial line F e_R */
  double v1r = b12, v1z = l1 - b11;
  if (fabs(v1r) + fabs(v1z) < 1e-14) v1r = 1, v1z = 0;
  const double c1 = fabs(v1r * F[0] + v1z * F[2]) / (hypot(v1r, v1z) * hypot(F[0], F[2]));
  e[0] = 0.5 * log(c1 >= M_SQRT1_2 ? l1 : l2);
  e[1] = log(F[4]);
  e[2] = 0.5 * log(c1 >= M_SQRT1_2 ? l2 : l1);
}

/* All vertices on rank 0 as (R, Z, u_r, u_z) rows with the (known)
 * imperfection removed from Z, so that the mesh rows are flat, sorted by
 * (Z, R) for find_vertex. Other ranks: *rows = NULL. */
static PetscErrorCode section_rows(dm_sim *s, PetscInt *nv, PetscReal **rows)
{
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)s->dm), &rank));
  PetscCall(gather_vertices(s, NULL, nv, rows));
  if (rank) {
    PetscCall(PetscFree(*rows));
    PetscFunctionReturn(0);
  }
  const PetscReal Rn = s->act.radius / s->L, imp = s->mesh.imperfection / s->L;
  for (PetscInt i = 0; i < *nv; i++) (*rows)[4 * i + 1] -= imp * (1 - pow((*rows)[4 * i] / Rn, 2));
  qsort(*rows, (size_t)*nv, 4 * sizeof(PetscReal), cmp_zr);
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimMidplaneStrains(dm_sim *s, PetscInt *n, PetscReal **r, PetscReal **e)
{
  PetscInt nv = 0;
  PetscReal *rows;
  PetscFunctionBeginUser;
  PetscCall(section_rows(s, &nv, &rows));
  *n = 0, *r = *e = NULL;
  if (!rows) PetscFunctionReturn(0);
  /* strains from neighbouring vertices of the mid-plane row */
  const dm_actuator *a = &s->act;
  const int pb = a->electrodes[0].interface;
  const PetscInt le = s->mesh.layer_elements;
  const PetscReal dz = 1.0 / le, zmid = pb + 0.5 * (a->n_electrodes - 1);
  /* the mid-plane row, or the row just below it */
  const PetscReal zrow = floor(zmid * le + 1e-9) / le;
  PetscInt cnt = 0;
  for (PetscInt i = 0; i < nv; i++)
    if (fabs(rows[4 * i + 1] - zrow) < 1e-9) cnt++;
  PetscCall(PetscMalloc2(cnt + 1, r, 3 * cnt + 3, e));
  PetscInt k = 0, first = -1;
  for (PetscInt i = 0; i < nv; i++)
    if (fabs(rows[4 * i + 1] - zrow) < 1e-9) {
      if (first < 0) first = i;
    }
  for (PetscInt i = first; i >= 0 && i < first + cnt; i++) {
    const PetscReal *c = rows + 4 * i;
    const PetscReal *L = i > first ? c - 4 : NULL, *Rt = i < first + cnt - 1 ? c + 4 : NULL;
    const PetscReal *up = find_vertex(rows, nv, c[0], zrow + dz),
                    *dn = find_vertex(rows, nv, c[0], zrow - dz);
    if ((!L && !Rt) || (!up && !dn)) continue;
    const PetscReal *a0 = L ? L : c, *a1 = Rt ? Rt : c, *b0 = dn ? dn : c, *b1 = up ? up : c;
    const PetscReal dR = a1[0] - a0[0], dZ = b1[1] - b0[1];
    /* F = d(x)/d(X) by differences of the deformed positions */
    const PetscReal Frr = 1 + (a1[2] - a0[2]) / dR, Fzr = (a1[3] - a0[3]) / dR;
    const PetscReal Frz = (b1[2] - b0[2]) / dZ, Fzz = 1 + (b1[3] - b0[3]) / dZ;
    const PetscReal Ftt = c[0] > 1e-12 ? 1 + c[2] / c[0] : Frr;
    const double Fv[5] = {Frr, Frz, Fzr, Fzz, Ftt};
    principal(Fv, &(*e)[3 * k]);
    (*r)[k] = (c[0] + c[2]) * s->L;
    k++;
  }
  *n = k;
  PetscCall(PetscFree(rows));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimWriteVTU(dm_sim *s, const char *path)
{
  DM odm;
  Vec loc, out;
  PetscViewer vw;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(s->dm, &loc));
  PetscCall(DMPlexInsertBoundaryValues(s->dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
  PetscCall(DMGlobalToLocal(s->dm, s->u, INSERT_VALUES, loc));
  PetscCall(DemorphFEOutputFields(s->dm, loc, s->L, s->S, s->V0, &odm, &out));
  PetscCall(DMRestoreLocalVector(s->dm, &loc));
  PetscCall(PetscViewerVTKOpen(PetscObjectComm((PetscObject)s->dm), path, FILE_MODE_WRITE, &vw));
  PetscCall(VecView(out, vw));
  PetscCall(PetscViewerDestroy(&vw));
  PetscCall(VecDestroy(&out));
  PetscCall(DMDestroy(&odm));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimStrainMap(dm_sim *s, PetscInt nx, PetscInt ny, PetscReal *width,
                                   PetscReal *height, PetscReal **maps)
{
  PetscInt nv = 0;
  PetscReal *rows;
  PetscFunctionBeginUser;
  PetscCall(section_rows(s, &nv, &rows));
  *maps = NULL;
  const dm_actuator *a = &s->act;
  const PetscInt le = s->mesh.layer_elements, nz = a->layers * le;
  const PetscReal Rn = a->radius / s->L;
  *width = a->radius, *height = a->layers * s->L;
  if (!rows) PetscFunctionReturn(0);
  /* the bottom row gives the radial node positions (sorted) */
  PetscInt nr = 0;
  while (nr < nv && fabs(rows[4 * nr + 1]) < 1e-9) nr++;
  PetscCall(PetscMalloc1(3 * nx * ny, maps));
  for (PetscInt i = 0; i < nx; i++)
    for (PetscInt j = 0; j < ny; j++) {
      const PetscReal R = Rn * (i + 0.5) / nx, Z = (PetscReal)a->layers * (j + 0.5) / ny;
      /* the stack cell (ir, iz) holding (R, Z) and its corner vertices */
      PetscInt lo = 0, hi = nr - 1;
      while (hi - lo > 1) {
        const PetscInt mid = (lo + hi) / 2;
        if (rows[4 * mid] <= R)
          lo = mid;
        else
          hi = mid;
      }
      const PetscInt iz = PetscMin((PetscInt)floor(Z * le), nz - 1);
      const PetscReal R0 = rows[4 * lo], R1 = rows[4 * hi], Z0 = (PetscReal)iz / le,
                      Z1 = (PetscReal)(iz + 1) / le;
      const PetscReal *v00 = find_vertex(rows, nv, R0, Z0), *v10 = find_vertex(rows, nv, R1, Z0),
                      *v01 = find_vertex(rows, nv, R0, Z1), *v11 = find_vertex(rows, nv, R1, Z1);
      PetscReal *e = &(*maps)[0];
      if (!v00 || !v10 || !v01 || !v11) {
        for (int k = 0; k < 3; k++) e[k * nx * ny + i * ny + j] = NAN;
        continue;
      }
      /* bilinear displacement in the cell: its gradient and value at (R, Z) */
      const PetscReal x = (R - R0) / (R1 - R0), y = (Z - Z0) / (Z1 - Z0);
      double du[2][2], ur = 0;
      for (int c = 0; c < 2; c++) {
        const double a00 = v00[2 + c], a10 = v10[2 + c], a01 = v01[2 + c], a11 = v11[2 + c];
        du[c][0] = ((1 - y) * (a10 - a00) + y * (a11 - a01)) / (R1 - R0);
        du[c][1] = ((1 - x) * (a01 - a00) + x * (a11 - a10)) / (Z1 - Z0);
        if (!c) ur = (1 - x) * (1 - y) * a00 + x * (1 - y) * a10 + (1 - x) * y * a01 + x * y * a11;
      }
      const double F[5] = {1 + du[0][0], du[0][1], du[1][0], 1 + du[1][1], 1 + ur / R};
      double ev[3];
      principal(F, ev);
      for (int k = 0; k < 3; k++) e[k * nx * ny + i * ny + j] = ev[k];
    }
  PetscCall(PetscFree(rows));
  PetscFunctionReturn(0);
}

typedef struct {
  dm_sim *s;
  PetscInt n, cap;
  double *v, *z;
  PetscBool progress;
} curve_ctx;

static PetscErrorCode curve_load(void *ctx, PetscReal v)
{
  return DemorphSimSetVoltage(((curve_ctx *)ctx)->s, v);
}

static PetscErrorCode curve_accept(void *ctx, PetscReal v, PetscInt its, Vec u)
{
  curve_ctx *c = ctx;
  PetscInt n;
  PetscReal *r, *z, apex;
  PetscFunctionBeginUser;
  PetscCall(DemorphSimTopSurface(c->s, &n, &r, &z, &apex));
  PetscCall(PetscFree2(r, z));
  if (c->n == c->cap) {
    c->cap = c->cap ? 2 * c->cap : 64;
    PetscCall(PetscRealloc(sizeof(double) * c->cap, &c->v));
    PetscCall(PetscRealloc(sizeof(double) * c->cap, &c->z));
  }
  c->v[c->n] = v, c->z[c->n] = PetscAbsReal(apex), c->n++;
  if (c->progress)
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)c->s->dm),
                          "V = %8.2f V  Newton %2d  apex = %8.4f mm\n", (double)v, (int)its,
                          1e3 * PetscAbsReal(apex)));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimApexCurve(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *mo,
                                   const dm_continuation *cont, PetscReal vtop, PetscBool progress,
                                   PetscInt *n, double **v, double **apex, PetscReal *reached)
{
  dm_sim s;
  curve_ctx c = {&s, 0, 0, NULL, NULL, progress};
  PetscBool ok;
  PetscFunctionBeginUser;
  PetscCall(DemorphSimCreate(comm, a, mo, &s));
  PetscCall(curve_accept(&c, 0.0, 0, s.u));
  PetscCall(DemorphContinuationRun(s.snes, s.u, cont, 0.0, vtop, 0, NULL, curve_load, curve_accept,
                                   &c, reached, &ok));
  PetscCall(DemorphSimDestroy(&s));
  *n = c.n, *v = c.v, *apex = c.z;
  PetscFunctionReturn(0);
}
