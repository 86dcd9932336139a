/* A dm_sim's solution as a VTU file: every field of the 2D coupled model
 * (dm_vtu_write), the displacement of the 3D and prescribed-field models
 * (PETSc's VTK viewer on a Q1 copy of the mesh). */
#include "demorph/simulate.h"

#include "demorph/fem.h"
#include "demorph/field.h"
#include "demorph/output.h"
#include "demorph/vtu.h"

#include <limits.h>
#include <petscdmplex.h>
#include <petscviewer.h>
#include <stdio.h>
#include <stdlib.h>
#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

/* The true field's cell arrays (DemorphSimFieldCells) as a local PETSc
 * vector of three cell fields on a copy of s->dm's topology, for PETSc's
 * VTU viewer */
static PetscErrorCode field_cell_vec(dm_sim *s, const dm_breakdown_opts *o, DM *fdm, Vec *fv)
{
  PetscSection sec;
  PetscInt cs, ce, ps, pe;
  PetscReal *E, *l3, *mg;
  PetscScalar *F;
  Vec loc;
  static const char *const names[3] = {"true_field_V_per_m", "lambda_3", "breakdown_margin"};
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(s->dm, 0, &cs, &ce));
  PetscCall(PetscMalloc3(ce - cs + 1, &E, ce - cs + 1, &l3, ce - cs + 1, &mg));
  PetscCall(DemorphSimFieldCells(s, o, E, l3, mg));
  PetscCall(DMClone(s->dm, fdm));
  PetscCall(PetscSectionCreate(PetscObjectComm((PetscObject)s->dm), &sec));
  PetscCall(PetscSectionSetNumFields(sec, 3));
  for (int f = 0; f < 3; f++) {
    PetscCall(PetscSectionSetFieldName(sec, f, names[f]));
    PetscCall(PetscSectionSetFieldComponents(sec, f, 1));
  }
  PetscCall(DMPlexGetChart(s->dm, &ps, &pe));
  PetscCall(PetscSectionSetChart(sec, ps, pe));
  for (PetscInt c = cs; c < ce; c++) {
    PetscCall(PetscSectionSetDof(sec, c, 3));
    for (int f = 0; f < 3; f++) PetscCall(PetscSectionSetFieldDof(sec, c, f, 1));
  }
  PetscCall(PetscSectionSetUp(sec));
  PetscCall(DMSetLocalSection(*fdm, sec));
  PetscCall(PetscSectionDestroy(&sec));
  /* a local vector: PETSc's VTU writer takes local vectors (cells are not
   * shared between ranks) */
  PetscCall(DMCreateLocalVector(*fdm, &loc));
  PetscCall(PetscObjectSetName((PetscObject)loc, ""));
  PetscCall(VecGetArray(loc, &F));
  for (PetscInt c = cs; c < ce; c++)
    F[3 * (c - cs)] = E[c - cs], F[3 * (c - cs) + 1] = l3[c - cs], F[3 * (c - cs) + 2] = mg[c - cs];
  PetscCall(VecRestoreArray(loc, &F));
  *fv = loc;
  PetscCall(PetscFree3(E, l3, mg));
  PetscFunctionReturn(0);
}

/* 3D and the prescribed field: the displacement (m) at the vertices on a Q1
 * copy of the mesh in metres, the true field per cell */
static PetscErrorCode write_vtu_u(dm_sim *s, const dm_breakdown_opts *bo, const char *path)
{
  DM odm;
  PetscFE fe;
  Vec loc, out, X, Xs;
  PetscViewer vw;
  MPI_Comm comm = PetscObjectComm((PetscObject)s->dm);
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(s->dm, &loc));
  PetscCall(DMPlexInsertBoundaryValues(s->dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
  PetscCall(DMGlobalToLocal(s->dm, s->u, INSERT_VALUES, loc));
  PetscCall(DMClone(s->dm, &odm));
  PetscCall(PetscFECreateLagrange(comm, s->dim, s->dim, PETSC_FALSE, 1, PETSC_DETERMINE, &fe));
  PetscCall(PetscObjectSetName((PetscObject)fe, "displacement_m"));
  PetscCall(DMSetField(odm, 0, NULL, (PetscObject)fe));
  PetscCall(PetscFEDestroy(&fe));
  PetscCall(DMCreateDS(odm));
  PetscCall(DMCreateGlobalVector(odm, &out));
  PetscCall(PetscObjectSetName((PetscObject)out, ""));
  {
    /* vertex values of the Q2 field are its vertex dofs */
    PetscSection ls, os;
    const PetscScalar *U;
    PetscScalar *O;
    PetscInt vs, ve;
    Vec oloc;
    PetscCall(DMGetLocalVector(odm, &oloc));
    PetscCall(DMGetLocalSection(s->dm, &ls));
    PetscCall(DMGetLocalSection(odm, &os));
    PetscCall(DMPlexGetDepthStratum(s->dm, 0, &vs, &ve));
    PetscCall(VecGetArrayRead(loc, &U));
    PetscCall(VecGetArray(oloc, &O));
    for (PetscInt v = vs; v < ve; v++) {
      PetscInt uo, oo;
      PetscCall(PetscSectionGetFieldOffset(ls, v, 0, &uo));
      PetscCall(PetscSectionGetOffset(os, v, &oo));
      for (int d = 0; d < s->dim; d++) O[oo + d] = U[uo + d] * s->L;
    }
    PetscCall(VecRestoreArray(oloc, &O));
    PetscCall(VecRestoreArrayRead(loc, &U));
    PetscCall(DMLocalToGlobal(odm, oloc, INSERT_VALUES, out));
    PetscCall(DMRestoreLocalVector(odm, &oloc));
  }
  PetscCall(DMRestoreLocalVector(s->dm, &loc));
  /* coordinates in metres on the copy only */
  PetscCall(DMGetCoordinatesLocal(odm, &X));
  PetscCall(VecDuplicate(X, &Xs));
  PetscCall(VecCopy(X, Xs));
  PetscCall(VecScale(Xs, s->L));
  PetscCall(DMSetCoordinatesLocal(odm, Xs));
  PetscCall(VecDestroy(&Xs));
  DM fdm;
  Vec fv;
  PetscCall(field_cell_vec(s, bo, &fdm, &fv));
  {
    /* the same coordinates (m) as the displacement's copy */
    Vec Xf;
    PetscCall(VecDuplicate(X, &Xf));
    PetscCall(VecCopy(X, Xf));
    PetscCall(VecScale(Xf, s->L));
    PetscCall(DMSetCoordinatesLocal(fdm, Xf));
    PetscCall(VecDestroy(&Xf));
  }
  PetscCall(PetscViewerVTKOpen(comm, path, FILE_MODE_WRITE, &vw));
  PetscCall(VecView(out, vw));
  /* on its own DM (cell dofs): added as VecView would, without the check
   * that every vector shares the first one's DM (the topology is the same);
   * the viewer drops a reference of each vector and of the first DM only
   * (the displacement's), so only the vector gets one (ASan-checked) */
  PetscCall(PetscObjectReference((PetscObject)fv));
  PetscCall(PetscViewerVTKAddField(vw, (PetscObject)fdm, DMPlexVTKWriteAll, PETSC_DEFAULT,
                                   PETSC_VTK_CELL_FIELD, PETSC_FALSE, (PetscObject)fv));
  PetscCall(PetscViewerDestroy(&vw));
  PetscCall(VecDestroy(&fv));
  PetscCall(DMDestroy(&fdm));
  PetscCall(VecDestroy(&out));
  PetscCall(DMDestroy(&odm));
  PetscFunctionReturn(0);
}

/* Concatenate every rank's n[rank] * k values on rank 0 (*all, PetscFree). */
static PetscErrorCode gather_reals(MPI_Comm comm, PetscInt n, const PetscReal *mine,
                                   PetscReal **all, PetscInt *ntot)
{
  PetscMPIInt rank, size, cnt = (PetscMPIInt)n, *counts = NULL, *displ = NULL;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  if (!rank) PetscCall(PetscMalloc2(size, &counts, size, &displ));
  PetscCallMPI(MPI_Gather(&cnt, 1, MPI_INT, counts, 1, MPI_INT, 0, comm));
  *all = NULL, *ntot = 0;
  if (!rank) {
    for (PetscMPIInt q = 0; q < size; q++) displ[q] = (PetscMPIInt)*ntot, *ntot += counts[q];
    PetscCall(PetscMalloc1(*ntot + 1, all));
  }
  PetscCallMPI(MPI_Gatherv(mine, cnt, MPIU_REAL, *all, counts, displ, MPIU_REAL, 0, comm));
  if (!rank) PetscCall(PetscFree2(counts, displ));
  PetscFunctionReturn(0);
}

/* Columns of one row of the VTU gathered per rank: points (x, y, z, u_x,
 * u_y, u_z, phi) and cells (4 local point indices, E (3), sigma (9), 3
 * principal log strains, material). */
enum { VP = 7, VC = 4 + 3 + 9 + 3 + 1 + 3 };

PetscErrorCode DemorphSimWriteVTU(dm_sim *s, const char *dir, const char *name, double volts)
{
  return DemorphSimWriteVTUField(s, NULL, dir, name, volts);
}

PetscErrorCode DemorphSimWriteVTUField(dm_sim *s, const dm_breakdown_opts *bo, const char *dir,
                                       const char *name, double volts)
{
  DM odm;
  Vec loc, out, oloc, coords;
  PetscSection osec, csec;
  const PetscScalar *O, *X;
  MPI_Comm comm;
  PetscMPIInt rank;
  PetscInt vs, ve, cs, ce;
  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetComm((PetscObject)s->dm, &comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (s->dim == 3 || s->prescribed) {
    /* 3D and the prescribed field: the displacement on a Q1 copy (PETSc's
     * writer; the 2D coupled file below has every field) */
    /* rank 0 reserves the file in the run's (staged) output folder; every
     * rank writes through PETSc's collective viewer to that name */
    dm_outfile o;
    char tmp[PATH_MAX] = "";
    int bad = 0;
    if (!rank) {
      bad = dm_outfile_open(&o, dir, name, 0) != DM_OK;
      /* PETSc's viewer picks its format from the extension */
      if (!bad) bad = snprintf(tmp, sizeof tmp, "%s.vtu", o.tmp) >= (int)sizeof tmp;
    }
    PetscCallMPI(MPI_Bcast(&bad, 1, MPI_INT, 0, comm));
    PetscCheck(!bad, comm, PETSC_ERR_FILE_OPEN, "%s", dm_error_message());
    PetscCallMPI(MPI_Bcast(tmp, (PetscMPIInt)sizeof tmp, MPI_CHAR, 0, comm));
    PetscCall(write_vtu_u(s, bo, tmp));
    if (!rank) bad = rename(tmp, o.tmp) != 0 || dm_outfile_commit(&o) != DM_OK;
    PetscCallMPI(MPI_Bcast(&bad, 1, MPI_INT, 0, comm));
    PetscCheck(!bad, comm, PETSC_ERR_FILE_WRITE, "%s", dm_error_message());
    PetscFunctionReturn(0);
  }
  PetscCall(DMGetLocalVector(s->dm, &loc));
  PetscCall(DMPlexInsertBoundaryValues(s->dm, PETSC_TRUE, loc, 0.0, NULL, NULL, NULL));
  PetscCall(DMGlobalToLocal(s->dm, s->u, INSERT_VALUES, loc));
  PetscCall(DemorphFEOutputFields(s->dm, loc, s->L, s->S, s->V0, &odm, &out));
  PetscCall(DMRestoreLocalVector(s->dm, &loc));
  PetscCall(DMGetLocalVector(odm, &oloc));
  PetscCall(DMGlobalToLocal(odm, out, INSERT_VALUES, oloc));
  PetscCall(DMGetLocalSection(odm, &osec));
  PetscCall(DMGetCoordinatesLocal(s->dm, &coords));
  {
    DM cdm;
    PetscCall(DMGetCoordinateDM(s->dm, &cdm));
    PetscCall(DMGetLocalSection(cdm, &csec));
  }
  PetscCall(DMPlexGetDepthStratum(s->dm, 0, &vs, &ve));
  PetscCall(DMPlexGetHeightStratum(s->dm, 0, &cs, &ce));
  PetscReal *P, *C, *fE, *fl3, *fmg;
  PetscCall(PetscMalloc2(VP * (ve - vs) + 1, &P, VC * (ce - cs) + 1, &C));
  PetscCall(PetscMalloc3(ce - cs + 1, &fE, ce - cs + 1, &fl3, ce - cs + 1, &fmg));
  PetscCall(DemorphSimFieldCells(s, bo, fE, fl3, fmg));
  PetscCall(VecGetArrayRead(oloc, &O));
  PetscCall(VecGetArrayRead(coords, &X));
  /* points in metres: the reference mesh is nondimensional (length t0) */
  for (PetscInt v = vs; v < ve; v++) {
    PetscInt xo, uo, po;
    PetscReal *p = P + VP * (v - vs);
    PetscCall(PetscSectionGetOffset(csec, v, &xo));
    PetscCall(PetscSectionGetFieldOffset(osec, v, 0, &uo));
    PetscCall(PetscSectionGetFieldOffset(osec, v, 1, &po));
    p[0] = X[xo] * s->L, p[1] = X[xo + 1] * s->L, p[2] = 0;
    p[3] = O[uo], p[4] = O[uo + 1], p[5] = 0, p[6] = O[po];
  }
  for (PetscInt c = cs; c < ce; c++) {
    PetscInt ncl, *cl = NULL, nv = 0, off[4];
    PetscReal *q = C + VC * (c - cs);
    PetscCall(DMPlexGetTransitiveClosure(s->dm, c, PETSC_TRUE, &ncl, &cl));
    for (PetscInt i = 0; i < ncl && nv < 4; i++)
      if (cl[2 * i] >= vs && cl[2 * i] < ve) q[nv++] = (PetscReal)(cl[2 * i] - vs);
    PetscCall(DMPlexRestoreTransitiveClosure(s->dm, c, PETSC_TRUE, &ncl, &cl));
    PetscCheck(nv == 4, comm, PETSC_ERR_SUP, "VTU output needs quadrilateral cells");
    for (PetscInt f = 0; f < 4; f++) PetscCall(PetscSectionGetFieldOffset(osec, c, 2 + f, &off[f]));
    const PetscScalar *E = O + off[0], *S = O + off[1], *e = O + off[2];
    /* (r, z, theta) as (x, y, z): E = (E_r, E_z, 0); the axisymmetric Cauchy
     * stress (rr, zz, tt, rz) as the full symmetric tensor */
    q[4] = E[0], q[5] = E[1], q[6] = 0;
    const PetscReal T[9] = {S[0], S[3], 0, S[3], S[1], 0, 0, 0, S[2]};
    for (int k = 0; k < 9; k++) q[7 + k] = T[k];
    q[16] = e[0], q[17] = e[1], q[18] = e[2], q[19] = O[off[3]];
    q[20] = fE[c - cs], q[21] = fl3[c - cs], q[22] = fmg[c - cs];
  }
  PetscCall(PetscFree3(fE, fl3, fmg));
  PetscCall(VecRestoreArrayRead(coords, &X));
  PetscCall(VecRestoreArrayRead(oloc, &O));
  PetscCall(DMRestoreLocalVector(odm, &oloc));
  PetscCall(VecDestroy(&out));
  PetscCall(DMDestroy(&odm));
  /* one piece on rank 0: cells' point indices shifted by the points of the
   * ranks before (points on partition boundaries appear once per rank) */
  const PetscReal np = (PetscReal)(ve - vs);
  PetscReal *shift, *PA, *CA, *nps;
  PetscInt ntp, ntc, nr;
  PetscCall(gather_reals(comm, 1, &np, &nps, &nr));
  PetscCall(gather_reals(comm, VP * (ve - vs), P, &PA, &ntp));
  PetscCall(gather_reals(comm, VC * (ce - cs), C, &CA, &ntc));
  const PetscReal nc = (PetscReal)(ce - cs);
  PetscCall(gather_reals(comm, 1, &nc, &shift, &nr));
  PetscCall(PetscFree2(P, C));
  int werr = 0;
  if (!rank) {
    const int npt = (int)(ntp / VP), ncell = (int)(ntc / VC);
    double *xyz = malloc(sizeof(double) * (3 * npt + 1)),
           *u = malloc(sizeof(double) * (3 * npt + 1)), *phi = malloc(sizeof(double) * (npt + 1)),
           *E = malloc(sizeof(double) * (3 * ncell + 1)),
           *sig = malloc(sizeof(double) * (9 * ncell + 1)),
           *ev = malloc(sizeof(double) * (7 * ncell + 1));
    int *quads = malloc(sizeof(int) * (4 * ncell + 1));
    if (xyz && u && phi && E && sig && ev && quads) {
      for (int i = 0; i < npt; i++)
        for (int k = 0; k < 3; k++)
          xyz[3 * i + k] = PA[VP * i + k], u[3 * i + k] = PA[VP * i + 3 + k];
      for (int i = 0; i < npt; i++) phi[i] = PA[VP * i + 6];
      PetscInt base = 0, c = 0;
      for (PetscInt q = 0; q < nr; q++) {
        for (PetscInt j = 0; j < (PetscInt)shift[q]; j++, c++) {
          const PetscReal *row = CA + VC * c;
          for (int k = 0; k < 4; k++) quads[4 * c + k] = (int)(base + row[k]);
          for (int k = 0; k < 3; k++) E[3 * c + k] = row[4 + k];
          for (int k = 0; k < 9; k++) sig[9 * c + k] = row[7 + k];
          for (int k = 0; k < 7; k++) ev[7 * c + k] = row[16 + k];
        }
        base += (PetscInt)nps[q];
      }
      /* scalar strain columns: a 3-component array would pass for a vector */
      double *e3 = malloc(sizeof(double) * (7 * ncell + 1));
      if (e3) {
        for (int k = 0; k < 7; k++)
          for (int i = 0; i < ncell; i++) e3[k * ncell + i] = ev[7 * i + k];
        const dm_vtu_array pd[2] = {{"displacement_m", 3, u}, {"potential_V", 1, phi}};
        /* the true field (|E| in the current configuration, the quantity
         * of the breakdown check: the cell's largest, docs/breakdown.md) */
        const dm_vtu_array cd[9] = {
            {"electric_field_V_per_m", 3, E},          {"cauchy_stress_Pa", 9, sig},
            {"log_strain_inplane_max", 1, e3},         {"log_strain_inplane_min", 1, e3 + ncell},
            {"log_strain_hoop", 1, e3 + 2 * ncell},    {"material", 1, e3 + 3 * ncell},
            {"true_field_V_per_m", 1, e3 + 4 * ncell}, {"lambda_3", 1, e3 + 5 * ncell},
            {"breakdown_margin", 1, e3 + 6 * ncell}};
        const dm_vtu_grid g = {npt, xyz,         ncell, quads,        2, 9, pd,
                               cd,  "voltage_V", volts, s->vtu_format};
        if (dm_vtu_write(dir, name, &g)) werr = PETSC_ERR_FILE_WRITE;
        free(e3);
      } else
        werr = PETSC_ERR_MEM;
    } else
      werr = PETSC_ERR_MEM;
    free(xyz), free(u), free(phi), free(E), free(sig), free(ev), free(quads);
    PetscCall(PetscFree(PA));
    PetscCall(PetscFree(CA));
    PetscCall(PetscFree(nps));
    PetscCall(PetscFree(shift));
  }
  PetscCallMPI(MPI_Bcast(&werr, 1, MPI_INT, 0, comm));
  PetscCheck(!werr, comm, (PetscErrorCode)werr, "cannot write %s/%s: %s", dir, name,
             werr == PETSC_ERR_MEM ? "out of memory" : dm_error_message());
  PetscFunctionReturn(0);
}
