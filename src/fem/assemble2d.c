/* Fused element loop for the 2D (axisymmetric / plane-strain) forms of
 * kernels2d.c: the same weak form, but the model is evaluated once per
 * quadrature point and the element matrix is formed as B^T M B, where M is the
 * 7x7 Hessian of the enthalpy in (F_rr, F_rz, F_zr, F_zz, F_tt, G_r, G_z) and
 * B maps the 27 element dofs (Q2: 9 nodes x (u_r, u_z), then 9 x phi) to those
 * components. PETSc's generic integration calls every g0..g3 kernel of every
 * field pair over all cells in turn, which evaluated the model up to 16 times
 * per point; this loop does it once and skips the zeros of B.
 * Geometry (weights, radii, physical basis gradients) is computed once per DM.
 * test_fem_axisym checks residual and Jacobian against the PetscDS kernels. */
#include "demorph/fem.h"
#include "fem_internal.h"

#include <math.h>
#include <petscdmplex.h>
#include <petscds.h>
#include <petscfe.h>
#include <petscsnes.h>
#include <string.h>

typedef struct {
  PetscInt cs, ce, nq, nb, ndof;
  int axi;
  PetscReal *w;        /* [cell][q] quadrature weight x |det J| x (R or 1) */
  PetscReal *R;        /* [cell][q] radius of the point (axisymmetric) */
  PetscReal *N;        /* [q][b] basis values (reference, the same in every cell) */
  PetscReal *dN;       /* [cell][q][b][2] physical basis gradients */
  PetscInt *mat;       /* [cell] index into models/params */
  PetscInt *lidx;      /* [cell][dof] offsets into the local vector */
  PetscInt *gidx;      /* [cell][dof] global rows, < 0 for constrained dofs */
  const dm_model **mm; /* per material */
  dm_params *pp;
  PetscInt nmat;
  /* essential boundary values evaluated at their nodes (nodal = PETSC_FALSE:
   * PETSc's projection, when the nodes could not be matched) */
  PetscBool nodal;
  PetscInt nbc;
  struct bcnode {
    PetscInt idx, comp, nc;
    PetscErrorCode (*f)(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar *, void *);
    void *ctx;
    PetscReal x[3];
  } * bcn;
  PetscInt ncon, *con; /* constrained local dofs */
  /* Jacobian by COO: all element matrices in one array, summed by PETSc
   * through a map built once per matrix (MatSetValues searched every row) */
  PetscScalar *kvals;
  PetscObjectId coo_id[2];
} fused_ctx;

static PetscErrorCode fused_destroy(void *p)
{
  fused_ctx *fc = p;
  PetscFunctionBeginUser;
  PetscCall(PetscFree5(fc->w, fc->R, fc->N, fc->dN, fc->mat));
  PetscCall(PetscFree2(fc->lidx, fc->gidx));
  PetscCall(PetscFree(fc->con));
  PetscCall(PetscFree(fc->bcn));
  PetscCall(PetscFree(fc->kvals));
  PetscCall(PetscFree2(fc->mm, fc->pp));
  PetscCall(PetscFree(fc));
  PetscFunctionReturn(0);
}

#define NB_MAX 16 /* scalar basis functions per cell (Q2: 9) */

/* One element: coefficients x (closure order: u node-major, then phi) to the
 * element residual fe and, if ke, the element matrix (ndof x ndof, by kinds).
 * Rows of B for node b: u_r -> (F_rr, F_rz, F_tt) = (N_b,R, N_b,Z, N_b/R),
 * u_z -> (F_zr, F_zz), phi -> (G_r, G_z). The products are written out per
 * dof kind over the nodes (contiguous, so the compiler vectorises them)
 * instead of multiplying zeros. Returns 1 when the model is outside its
 * domain at a point. */
static inline __attribute__((always_inline)) int element_nb(const fused_ctx *fc, PetscInt cell,
                                                            const PetscScalar *x, PetscScalar *fe,
                                                            PetscScalar *ke, const PetscInt nb)
{
  const PetscInt nd = 3 * nb, ci = cell - fc->cs;
  const dm_model *m = fc->mm[fc->mat[ci]];
  const dm_params *p = &fc->pp[fc->mat[ci]];
  double fr[NB_MAX], fz[NB_MAX], fp[NB_MAX];
  /* ke is ordered by kinds: K(s, a, t, b), s, t in (r, z, phi), a, b nodes
   * (coo_setup lays the matrix entries out the same way) */
#define K(s, a, t, b) ke[(((s)*nb + (a)) * 3 + (t)) * nb + (b)]
  for (PetscInt b = 0; b < nb; b++) fr[b] = fz[b] = fp[b] = 0.0;
  if (ke) memset(ke, 0, sizeof(PetscScalar) * nd * nd);
  for (PetscInt q = 0; q < fc->nq; q++) {
    const PetscReal *N = &fc->N[q * nb], *dN = &fc->dN[(ci * fc->nq + q) * nb * 2];
    const PetscReal w = fc->w[ci * fc->nq + q], R = fc->R[ci * fc->nq + q];
    double ur = 0, du[4] = {0, 0, 0, 0}, G[2] = {0, 0};
    double gx[NB_MAX], gz[NB_MAX], h[NB_MAX];
    for (PetscInt b = 0; b < nb; b++) {
      const double xr = x[2 * b], xz = x[2 * b + 1], xp = x[2 * nb + b];
      gx[b] = dN[2 * b], gz[b] = dN[2 * b + 1], h[b] = fc->axi ? N[b] / R : 0.0;
      ur += N[b] * xr;
      du[0] += xr * gx[b], du[1] += xr * gz[b];
      du[2] += xz * gx[b], du[3] += xz * gz[b];
      G[0] += xp * gx[b], G[1] += xp * gz[b];
    }
    const double F[5] = {1 + du[0], du[1], du[2], 1 + du[3], fc->axi ? 1 + ur / R : 1.0};
    dm_evalax e;
    if (dm_model_eval_axisym(m, p, F, G, ke ? DM_EVAL_TANGENT : DM_EVAL_STRESS, &e)) return 1;
    const double *P = e.P;
    for (PetscInt b = 0; b < nb; b++) {
      fr[b] += w * (P[0] * gx[b] + P[1] * gz[b] + P[4] * h[b]);
      fz[b] += w * (P[2] * gx[b] + P[3] * gz[b]);
      fp[b] -= w * (e.D[0] * gx[b] + e.D[1] * gz[b]);
    }
    if (!ke) continue;
    /* M = [[A, B], [B^T, -C]]: the enthalpy's Hessian in (F, G), D = -dOmega/dG */
    double M[7][7];
    for (int k = 0; k < 5; k++) {
      for (int l = 0; l < 5; l++) M[k][l] = w * e.A[5 * k + l];
      for (int d = 0; d < 2; d++) M[k][5 + d] = M[5 + d][k] = w * e.B[2 * k + d];
    }
    for (int d = 0; d < 2; d++)
      for (int g = 0; g < 2; g++) M[5 + d][5 + g] = -w * e.C[2 * d + g];
    /* T[t][k][b] = (M B_tb)_k */
    double T[3][7][NB_MAX];
    for (int k = 0; k < 7; k++)
      for (PetscInt b = 0; b < nb; b++) {
        T[0][k][b] = M[k][0] * gx[b] + M[k][1] * gz[b] + M[k][4] * h[b];
        T[1][k][b] = M[k][2] * gx[b] + M[k][3] * gz[b];
        T[2][k][b] = M[k][5] * gx[b] + M[k][6] * gz[b];
      }
    /* the blocks with kind s <= t; the rest by symmetry below */
    for (PetscInt a = 0; a < nb; a++) {
      const double ax = gx[a], az = gz[a], ah = h[a];
      for (int t = 0; t < 3; t++) {
        const double *T0 = T[t][0], *T1 = T[t][1], *T4 = T[t][4];
        double *Kr = &K(0, a, t, 0);
        for (PetscInt b = 0; b < nb; b++) Kr[b] += ax * T0[b] + az * T1[b] + ah * T4[b];
      }
      for (int t = 1; t < 3; t++) {
        const double *T2 = T[t][2], *T3 = T[t][3];
        double *Kz = &K(1, a, t, 0);
        for (PetscInt b = 0; b < nb; b++) Kz[b] += ax * T2[b] + az * T3[b];
      }
      const double *T5 = T[2][5], *T6 = T[2][6];
      double *Kp = &K(2, a, 2, 0);
      for (PetscInt b = 0; b < nb; b++) Kp[b] += ax * T5[b] + az * T6[b];
    }
  }
  if (ke)
    for (int s = 1; s < 3; s++)
      for (int t = 0; t < s; t++)
        for (PetscInt a = 0; a < nb; a++)
          for (PetscInt b = 0; b < nb; b++) K(s, a, t, b) = K(t, b, s, a);
  /* the residual in closure order: u node-major, then phi */
  for (PetscInt b = 0; b < nb; b++)
    fe[2 * b] = fr[b], fe[2 * b + 1] = fz[b], fe[2 * nb + b] = fp[b];
#undef K
  return 0;
}

/* Q2 (9 nodes) and Q1 (4) with the node count a constant, so the node
 * loops have fixed trip counts (unrolled, vectorised) */
static int element(const fused_ctx *fc, PetscInt cell, const PetscScalar *x, PetscScalar *fe,
                   PetscScalar *ke)
{
  switch (fc->nb) {
  case 9: return element_nb(fc, cell, x, fe, ke, 9);
  case 4: return element_nb(fc, cell, x, fe, ke, 4);
  default: return element_nb(fc, cell, x, fe, ke, fc->nb);
  }
}

/* DMPlexInsertBoundaryValues projects every boundary function over its label
 * on each call (rebuilding labels of cells each time): 20 ms here, more than
 * the residual. For Lagrange spaces with one node per mesh point the
 * projection is the value at the node, so the constrained dofs are filled by
 * calling the boundary functions at their nodes directly. */
static PetscErrorCode fused_boundary(DM dm, Vec locX, void *ctx)
{
  fused_ctx *fc = ctx;
  PetscScalar *X, v[16];
  PetscFunctionBeginUser;
  if (!fc->nodal) {
    PetscCall(DMPlexInsertBoundaryValues(dm, PETSC_TRUE, locX, 0.0, NULL, NULL, NULL));
    PetscFunctionReturn(0);
  }
  PetscCall(VecGetArray(locX, &X));
  for (PetscInt i = 0; i < fc->nbc; i++) {
    const struct bcnode *b = &fc->bcn[i];
    PetscCall(b->f(2, 0.0, b->x, b->nc, v, b->ctx));
    X[b->idx] = v[b->comp];
  }
  PetscCall(VecRestoreArray(locX, &X));
  PetscFunctionReturn(0);
}

/* The nodes of the essential boundary conditions: for each labelled point
 * with dofs of the field, the point's centre (vertex, edge midpoint, cell
 * centre: the Q1/Q2 Lagrange nodes). Falls back to the projection unless the
 * nodes cover exactly the section's constrained dofs. */
static PetscErrorCode bc_nodes(DM dm, fused_ctx *fc)
{
  PetscDS ds;
  PetscSection ls, cs;
  Vec coords;
  const PetscScalar *C;
  PetscInt nbd, cap = 64, vs, ve, nloc;
  PetscBool ok = PETSC_TRUE;
  PetscFunctionBeginUser;
  PetscCall(DMGetDS(dm, &ds));
  PetscCall(DMGetLocalSection(dm, &ls));
  PetscCall(DMGetCoordinateSection(dm, &cs));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vs, &ve));
  PetscCall(PetscSectionGetStorageSize(ls, &nloc));
  PetscCall(PetscDSGetNumBoundary(ds, &nbd));
  PetscCall(PetscMalloc1(cap, &fc->bcn));
  PetscCall(VecGetArrayRead(coords, &C));
  for (PetscInt bd = 0; bd < nbd && ok; bd++) {
    DMBoundaryConditionType type;
    DMLabel label;
    PetscInt nv, field, ncomp, nc;
    const PetscInt *values, *comps;
    void (*func)(void);
    void *ctx;
    PetscObject disc;
    PetscCall(PetscDSGetBoundary(ds, bd, NULL, &type, NULL, &label, &nv, &values, &field, &ncomp,
                                 &comps, &func, NULL, &ctx));
    if (type == DM_BC_NATURAL) continue;
    if (type != DM_BC_ESSENTIAL || !func) {
      ok = PETSC_FALSE;
      break;
    }
    PetscCall(PetscDSGetDiscretization(ds, field, &disc));
    PetscCall(PetscFEGetNumComponents((PetscFE)disc, &nc));
    for (PetscInt k = 0; k < nv && ok; k++) {
      IS is;
      const PetscInt *pts;
      PetscInt np;
      PetscCall(DMLabelGetStratumIS(label, values[k], &is));
      if (!is) continue;
      PetscCall(ISGetLocalSize(is, &np));
      PetscCall(ISGetIndices(is, &pts));
      for (PetscInt i = 0; i < np && ok; i++) {
        PetscInt fd, off, ncl, *cl = NULL, nvert = 0;
        PetscReal x[3] = {0, 0, 0};
        PetscCall(PetscSectionGetFieldDof(ls, pts[i], field, &fd));
        if (!fd) continue;
        if (fd != nc) ok = PETSC_FALSE; /* more than one node on the point */
        PetscCall(PetscSectionGetFieldOffset(ls, pts[i], field, &off));
        PetscCall(DMPlexGetTransitiveClosure(dm, pts[i], PETSC_TRUE, &ncl, &cl));
        for (PetscInt j = 0; j < ncl; j++) {
          const PetscInt q = cl[2 * j];
          PetscInt xo;
          if (q < vs || q >= ve) continue;
          PetscCall(PetscSectionGetOffset(cs, q, &xo));
          x[0] += C[xo], x[1] += C[xo + 1], nvert++;
        }
        PetscCall(DMPlexRestoreTransitiveClosure(dm, pts[i], PETSC_TRUE, &ncl, &cl));
        for (PetscInt c = 0; c < (ncomp ? ncomp : nc) && ok; c++) {
          if (fc->nbc == cap) PetscCall(PetscRealloc(sizeof *fc->bcn * (cap *= 2), &fc->bcn));
          struct bcnode *b = &fc->bcn[fc->nbc++];
          b->idx = off + (ncomp ? comps[c] : c), b->comp = ncomp ? comps[c] : c, b->nc = nc;
          b->f = (PetscErrorCode(*)(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar *,
                                    void *))func;
          b->ctx = ctx, b->x[0] = x[0] / nvert, b->x[1] = x[1] / nvert, b->x[2] = 0;
          if (nc > 16 || !nvert) ok = PETSC_FALSE;
        }
      }
      PetscCall(ISRestoreIndices(is, &pts));
      PetscCall(ISDestroy(&is));
    }
  }
  PetscCall(VecRestoreArrayRead(coords, &C));
  /* exactly the constrained dofs, every one of them */
  if (ok) {
    char *mark;
    PetscCall(PetscCalloc1(nloc + 1, &mark));
    for (PetscInt i = 0; i < fc->ncon; i++) mark[fc->con[i]] = 1;
    for (PetscInt i = 0; i < fc->nbc && ok; i++) {
      if (fc->bcn[i].idx < 0 || fc->bcn[i].idx >= nloc || !mark[fc->bcn[i].idx])
        ok = PETSC_FALSE;
      else
        mark[fc->bcn[i].idx] = 2;
    }
    for (PetscInt i = 0; i < fc->ncon && ok; i++) ok = mark[fc->con[i]] == 2;
    PetscCall(PetscFree(mark));
  }
  fc->nodal = ok;
  PetscCall(PetscInfo(dm, "essential boundary values: %s\n",
                      ok ? "evaluated at the nodes" : "projected by PETSc"));
  PetscFunctionReturn(0);
}

static PetscErrorCode fused_residual(DM dm, Vec locX, Vec locF, void *ctx)
{
  const fused_ctx *fc = ctx;
  const PetscScalar *X;
  PetscScalar *Fl, x[3 * NB_MAX], fe[3 * NB_MAX];
  const PetscInt nd = fc->ndof;
  int bad = 0;
  PetscFunctionBeginUser;
  PetscCall(VecZeroEntries(locF));
  PetscCall(VecGetArrayRead(locX, &X));
  PetscCall(VecGetArray(locF, &Fl));
  for (PetscInt c = fc->cs; c < fc->ce && !bad; c++) {
    const PetscInt *li = &fc->lidx[(c - fc->cs) * nd];
    for (PetscInt i = 0; i < nd; i++) x[i] = X[li[i]];
    bad = element(fc, c, x, fe, NULL);
    for (PetscInt i = 0; i < nd; i++) Fl[li[i]] += fe[i];
  }
  PetscCall(VecRestoreArray(locF, &Fl));
  PetscCall(VecRestoreArrayRead(locX, &X));
  /* outside the model's domain (inverted element, Gent lock): a NaN makes
   * SNES report a domain error and the continuation cuts the step back */
  if (bad) PetscCall(VecSet(locF, NAN));
  PetscFunctionReturn(0);
}

/* COO pattern of the element matrices (global rows; constrained < 0, which
 * PETSc ignores), once per matrix object */
static PetscErrorCode coo_setup(fused_ctx *fc, Mat P)
{
  PetscObjectId id;
  const PetscInt nd = fc->ndof, ncell = fc->ce - fc->cs;
  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetId((PetscObject)P, &id));
  if (id == fc->coo_id[0] || id == fc->coo_id[1]) PetscFunctionReturn(0);
  PetscInt *ci, *cj;
  PetscCall(PetscMalloc2(ncell * nd * nd, &ci, ncell * nd * nd, &cj));
  /* element matrices ordered by kinds (see element_nb); the closure puts
   * u node-major (2 a + s), then phi (2 nb + a) */
  const PetscInt nb = fc->nb;
  PetscInt dof[3 * NB_MAX] = {0};
  for (PetscInt k = 0; k < 3; k++)
    for (PetscInt a = 0; a < nb; a++) dof[k * nb + a] = k < 2 ? 2 * a + k : 2 * nb + a;
  for (PetscInt c = 0; c < ncell; c++) {
    const PetscInt *g = &fc->gidx[c * nd];
    for (PetscInt i = 0; i < nd; i++)
      for (PetscInt j = 0; j < nd; j++) {
        ci[(c * nd + i) * nd + j] = g[dof[i]];
        cj[(c * nd + i) * nd + j] = g[dof[j]];
      }
  }
  PetscCall(MatSetPreallocationCOO(P, (PetscCount)ncell * nd * nd, ci, cj));
  PetscCall(PetscFree2(ci, cj));
  if (!fc->kvals) PetscCall(PetscMalloc1(ncell * nd * nd, &fc->kvals));
  fc->coo_id[1] = fc->coo_id[0], fc->coo_id[0] = id;
  PetscFunctionReturn(0);
}

static PetscErrorCode fused_jacobian(DM dm, Vec locX, Mat A, Mat P, void *ctx)
{
  fused_ctx *fc = ctx;
  const PetscScalar *X;
  PetscScalar x[3 * NB_MAX], fe[3 * NB_MAX];
  const PetscInt nd = fc->ndof;
  PetscFunctionBeginUser;
  PetscCall(coo_setup(fc, P));
  PetscCall(VecGetArrayRead(locX, &X));
  for (PetscInt c = fc->cs; c < fc->ce; c++) {
    const PetscInt ci = c - fc->cs, *li = &fc->lidx[ci * nd];
    PetscScalar *ke = &fc->kvals[ci * nd * nd];
    for (PetscInt i = 0; i < nd; i++) x[i] = X[li[i]];
    /* outside the domain: a poisoned element (SNES then fails the step) */
    if (element(fc, c, x, fe, ke))
      for (PetscInt i = 0; i < nd * nd; i++) ke[i] = NAN;
  }
  PetscCall(VecRestoreArrayRead(locX, &X));
  PetscCall(MatSetValuesCOO(P, fc->kvals, INSERT_VALUES));
  if (A != P) {
    PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphFESetFusedAssembly(DM dm)
{
  fused_ctx *fc;
  PetscDS ds;
  PetscFE fe[2];
  PetscQuadrature quad;
  PetscTabulation T;
  const PetscReal *qw;
  PetscInt nc, nconst, qdim, qnc, cdim;
  const PetscScalar *cst;
  Vec aux;
  MPI_Comm comm;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetComm((PetscObject)dm, &comm));
  PetscCall(DMGetDS(dm, &ds));
  PetscCall(PetscDSGetDiscretization(ds, 0, (PetscObject *)&fe[0]));
  PetscCall(PetscDSGetDiscretization(ds, 1, (PetscObject *)&fe[1]));
  PetscCall(PetscFEGetNumComponents(fe[1], &nc));
  PetscCall(DMGetCoordinateDim(dm, &cdim));
  PetscCheck(nc == 1 && cdim == 2, comm, PETSC_ERR_ARG_WRONG, "fused assembly is 2D: u, phi");
  PetscCall(PetscNew(&fc));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &fc->cs, &fc->ce));
  PetscCall(PetscFEGetDimension(fe[1], &fc->nb));
  PetscCall(PetscFEGetQuadrature(fe[1], &quad));
  PetscCall(PetscQuadratureGetData(quad, &qdim, &qnc, &fc->nq, NULL, &qw));
  fc->ndof = 3 * fc->nb;
  PetscCheck(fc->nb <= NB_MAX, comm, PETSC_ERR_SUP, "at most %d basis functions per cell", NB_MAX);
  {
    PetscInt nb0;
    PetscCall(PetscFEGetDimension(fe[0], &nb0));
    PetscCheck(nb0 == 2 * fc->nb, comm, PETSC_ERR_ARG_WRONG, "u and phi need the same space");
  }
  PetscCall(PetscDSGetConstants(ds, &nconst, &cst));
  fc->axi = cst[C_AXI] != 0.0;
  const PetscInt ncell = fc->ce - fc->cs, nq = fc->nq, nb = fc->nb;
  PetscCall(PetscMalloc5(ncell * nq, &fc->w, ncell * nq, &fc->R, nq * nb, &fc->N,
                         ncell * nq * nb * 2, &fc->dN, ncell + 1, &fc->mat));
  PetscCall(PetscFEGetCellTabulation(fe[1], 1, &T));
  for (PetscInt i = 0; i < nq * nb; i++) fc->N[i] = T->T[0][i];
  {
    PetscReal *v, *Jm, *iJ, *dJ;
    PetscCall(PetscMalloc4(nq * 2, &v, nq * 4, &Jm, nq * 4, &iJ, nq, &dJ));
    for (PetscInt c = fc->cs; c < fc->ce; c++) {
      const PetscInt ci = c - fc->cs;
      PetscCall(DMPlexComputeCellGeometryFEM(dm, c, quad, v, Jm, iJ, dJ));
      for (PetscInt q = 0; q < nq; q++) {
        PetscCheck(dJ[q] > 0 && (!fc->axi || v[2 * q] > 0), comm, PETSC_ERR_ARG_WRONG,
                   "cell %d: inverted, or a quadrature point at R <= 0", (int)c);
        fc->R[ci * nq + q] = v[2 * q];
        fc->w[ci * nq + q] = qw[q] * dJ[q] * (fc->axi ? v[2 * q] : 1.0);
        for (PetscInt b = 0; b < nb; b++) {
          const PetscReal *dr = &T->T[1][(q * nb + b) * 2];
          /* dN/dX_i = dN/dxi_j dxi_j/dX_i */
          for (int i = 0; i < 2; i++)
            fc->dN[((ci * nq + q) * nb + b) * 2 + i] =
                dr[0] * iJ[q * 4 + 0 * 2 + i] + dr[1] * iJ[q * 4 + 1 * 2 + i];
        }
      }
    }
    PetscCall(PetscFree4(v, Jm, iJ, dJ));
  }
  /* closure indices once: local offsets (constrained dofs come back as
   * -(off + 1)) and global rows (negative: constrained, MatSetValues skips) */
  PetscCall(PetscMalloc2(ncell * fc->ndof, &fc->lidx, ncell * fc->ndof, &fc->gidx));
  {
    PetscSection ls, gs;
    PetscCall(DMGetLocalSection(dm, &ls));
    PetscCall(DMGetGlobalSection(dm, &gs));
    for (PetscInt c = fc->cs; c < fc->ce; c++) {
      PetscInt n, *idx, *out = &fc->lidx[(c - fc->cs) * fc->ndof];
      for (int pass = 0; pass < 2; pass++) {
        PetscCall(
            DMPlexGetClosureIndices(dm, ls, pass ? gs : ls, c, PETSC_TRUE, &n, &idx, NULL, NULL));
        PetscCheck(n == fc->ndof, comm, PETSC_ERR_PLIB, "cell %d: %d closure dofs, expected %d",
                   (int)c, (int)n, (int)fc->ndof);
        for (PetscInt i = 0; i < n; i++) out[i] = pass || idx[i] >= 0 ? idx[i] : -(idx[i] + 1);
        PetscCall(DMPlexRestoreClosureIndices(dm, ls, pass ? gs : ls, c, PETSC_TRUE, &n, &idx, NULL,
                                              NULL));
        out = &fc->gidx[(c - fc->cs) * fc->ndof];
      }
    }
  }
  /* constrained local dofs, to check the boundary nodes against */
  {
    PetscSection ls;
    PetscInt ps, pe, n = 0;
    PetscCall(DMGetLocalSection(dm, &ls));
    PetscCall(PetscSectionGetChart(ls, &ps, &pe));
    for (PetscInt pt = ps; pt < pe; pt++) {
      PetscInt cd;
      PetscCall(PetscSectionGetConstraintDof(ls, pt, &cd));
      n += cd;
    }
    PetscCall(PetscMalloc1(n + 1, &fc->con));
    for (PetscInt pt = ps; pt < pe; pt++) {
      PetscInt cd, off;
      const PetscInt *ci;
      PetscCall(PetscSectionGetConstraintDof(ls, pt, &cd));
      if (!cd) continue;
      PetscCall(PetscSectionGetOffset(ls, pt, &off));
      PetscCall(PetscSectionGetConstraintIndices(ls, pt, &ci));
      for (PetscInt k = 0; k < cd; k++) fc->con[fc->ncon++] = off + ci[k];
    }
  }
  PetscCall(bc_nodes(dm, fc));
  /* materials: the aux P0 field of DemorphFESetMaterials (one entry per distinct
   * parameter set), else the constants */
  PetscCall(DMGetAuxiliaryVec(dm, NULL, 0, 0, &aux));
  PetscCall(PetscMalloc2(ncell + 1, &fc->mm, ncell + 1, &fc->pp));
  {
    const PetscScalar *A = NULL;
    PetscSection sec = NULL;
    if (aux) {
      DM adm;
      PetscCall(VecGetDM(aux, &adm));
      PetscCall(DMGetLocalSection(adm, &sec));
      PetscCall(VecGetArrayRead(aux, &A));
    }
    for (PetscInt c = fc->cs; c < fc->ce; c++) {
      const PetscScalar *a = cst;
      if (aux) {
        PetscInt off;
        PetscCall(PetscSectionGetOffset(sec, c, &off));
        a = &A[off];
      }
      const dm_model *m = dm_fe_model(a);
      const dm_params p = dm_fe_params(a);
      PetscInt k = 0;
      while (k < fc->nmat &&
             !(fc->mm[k] == m && fc->pp[k].mu == p.mu && fc->pp[k].kappa == p.kappa &&
               fc->pp[k].jlim == p.jlim && fc->pp[k].c2 == p.c2 && fc->pp[k].eps == p.eps))
        k++;
      if (k == fc->nmat) fc->mm[k] = m, fc->pp[k] = p, fc->nmat++;
      fc->mat[c - fc->cs] = k;
    }
    if (aux) PetscCall(VecRestoreArrayRead(aux, &A));
  }
  {
    PetscContainer ct;
    PetscCall(PetscContainerCreate(comm, &ct));
    PetscCall(PetscContainerSetPointer(ct, fc));
    PetscCall(PetscContainerSetUserDestroy(ct, fused_destroy));
    PetscCall(PetscObjectCompose((PetscObject)dm, "demorph_fused", (PetscObject)ct));
    PetscCall(PetscContainerDestroy(&ct));
  }
  PetscCall(DMSNESSetBoundaryLocal(dm, fused_boundary, fc));
  PetscCall(DMSNESSetFunctionLocal(dm, fused_residual, fc));
  PetscCall(DMSNESSetJacobianLocal(dm, fused_jacobian, fc));
  PetscFunctionReturn(0);
}
