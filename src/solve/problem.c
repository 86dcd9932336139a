/* The actuator problem: the boundary conditions (supports, mirror planes,
 * electrode channels), the prescribed referential field, the materials and
 * the nondimensionalisation of a dm_sim (the solver's set-up is in
 * solver_setup.c, what is read off a solution in src/post/). */
#include "demorph/simulate.h"

#include "demorph/fem.h"
#include "solve_internal.h"

#include <math.h>
#include <petscdmplex.h>
#include <stdio.h>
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

/* The prescribed referential field per unit applied voltage (nondimensional)
 * at a reference point: in the layer holding the point, between electrodes
 * on both of its faces that cover the point's radius, G = (phi_top -
 * phi_bottom) / t0 along the layer normal; zero elsewhere (passive layers,
 * beyond an electrode's edge, the rings). */
typedef struct {
  const dm_actuator *a;
  double L, imp, dim;
  const dm_meshopts *mo; /* 3D: the imperfection's lift of the reference sheet */
} field_ctx;

/* the 3D imperfection's lift at a reference point (nondimensional) */
static PetscReal sheet_lift(const PetscReal X[], void *ctx)
{
  const field_ctx *f = ctx;
  return dm_meshopts_lift(f->mo, f->a->radius / f->L, X[0], X[1]) / f->L;
}

/* the channels of the electrodes on the bottom (ch[0]) and top (ch[1])
 * faces of the layer holding X that cover its radius, -1 for none */
static PetscErrorCode field_channels(const PetscReal X[], void *ctx, PetscInt ch[2])
{
  const field_ctx *f = ctx;
  const dm_actuator *a = f->a;
  const int dim = (int)f->dim;
  const double r = dim == 3 ? hypot(X[0], X[1]) * f->L : X[0] * f->L;
  const double Rn = a->radius / f->L;
  double Z = X[dim - 1];
  if (dim == 2) Z -= f->imp * (1 - pow(X[0] / Rn, 2)); /* the bump of the reference shape */
  if (dim == 3 && f->mo) Z -= sheet_lift(X, ctx);      /* the layer index below the lift */
  const int layer = (int)floor(Z);
  /* polygon zones (3D): the zone of the point, once */
  const int zone = a->masks && dim == 3 ? dm_zonemask_zone(a->masks, X[0] * f->L, X[1] * f->L) : 0;
  ch[0] = ch[1] = -1;
  for (int k = 0; k < a->n_electrodes; k++) {
    const dm_electrode *e = &a->electrodes[k];
    /* a mask zone within its outer bound, the electrode radius */
    if (e->mask_zone ? e->mask_zone != zone || r > e->r_outer : r > e->r_outer || r < e->r_inner)
      continue;
    if (e->interface == layer) ch[0] = e->channel;
    if (e->interface == layer + 1) ch[1] = e->channel;
  }
  if (ch[0] < 0 || ch[1] < 0) ch[0] = ch[1] = -1;
  return 0;
}

/* the field per unit applied voltage at X (the channels' scales) */
static PetscErrorCode prescribed_field(const PetscReal X[], void *ctx, PetscReal G[3])
{
  const field_ctx *f = ctx;
  PetscInt ch[2];
  G[0] = G[1] = G[2] = 0;
  PetscCall(field_channels(X, ctx, ch));
  if (ch[0] >= 0) G[(int)f->dim - 1] = f->a->channel_scale[ch[1]] - f->a->channel_scale[ch[0]];
  return 0;
}

PetscErrorCode DemorphSimReferenceField(const dm_sim *s, const dm_actuator *a, const PetscReal X[],
                                        PetscReal G[3])
{
  field_ctx fc = {a ? a : &s->act, s->L, s->dim == 2 ? s->mesh.imperfection / s->L : 0, s->dim,
                  s->dim == 3 ? &s->mesh : NULL};
  return prescribed_field(X, &fc, G);
}

/* The layer interfaces (nondimensional heights: the layer index) across
 * which the size of the prescribed field changes at some radius: where the
 * fused loop integrates a cell layer by layer. The field's sign alternates
 * between active layers with no jump of the ideal dielectric's energy, which
 * depends on G only through G (x) G. Radii sampled between the electrodes'
 * edges, where the field is constant in r. */
static PetscErrorCode field_jumps(const field_ctx *f, PetscReal z[], PetscInt *n)
{
  const dm_actuator *a = f->a;
  field_ctx flat = *f; /* layer indices of the flat sheet */
  flat.mo = NULL, flat.imp = 0;
  double rb[2 * DM_MAX_LAYERS + 4];
  int nr = 0;
  PetscFunctionBeginUser;
  rb[nr++] = 0, rb[nr++] = a->radius;
  for (int k = 0; k < a->n_electrodes && nr + 2 <= (int)(sizeof rb / sizeof rb[0]); k++)
    rb[nr++] = a->electrodes[k].r_inner, rb[nr++] = a->electrodes[k].r_outer;
  *n = 0;
  if (a->masks) {
    /* polygon zones: the size of the field in layer l of zone z from its
     * electrodes alone (no geometry), a jump where it changes */
    for (int l = 1; l < a->layers; l++) {
      PetscBool jump = PETSC_FALSE;
      for (int zn = 1; zn <= dm_zonemask_count(a->masks) && !jump; zn++) {
        double g[2] = {0, 0};
        for (int s = 0; s < 2; s++) {
          int lo = -1, hi = -1;
          for (int k = 0; k < a->n_electrodes; k++) {
            const dm_electrode *e = &a->electrodes[k];
            if (e->mask_zone != zn) continue;
            if (e->interface == l - 1 + s) lo = e->channel;
            if (e->interface == l + s) hi = e->channel;
          }
          if (lo >= 0 && hi >= 0) g[s] = fabs(a->channel_scale[hi] - a->channel_scale[lo]);
        }
        jump = fabs(g[0] - g[1]) > 1e-12;
      }
      if (jump) z[(*n)++] = l;
    }
    PetscFunctionReturn(0);
  }
  for (int l = 1; l < a->layers; l++) {
    PetscBool jump = PETSC_FALSE;
    for (int i = 0; i < nr && !jump; i++)
      for (int j = 0; j < nr && !jump; j++) {
        /* midpoints of every pair of breakpoints: covers each interval */
        const double r = 0.5 * (rb[i] + rb[j]) / f->L;
        if (r > a->radius / f->L) continue;
        /* the height is the last coordinate: (r, z) in 2D, (x, y, z) in 3D */
        const int d = (int)f->dim;
        PetscReal Xb[3] = {r, 0, 0}, Xt[3] = {r, 0, 0};
        Xb[d - 1] = l - 0.5, Xt[d - 1] = l + 0.5;
        PetscReal Gb[3], Gt[3];
        PetscCall(prescribed_field(Xb, (void *)&flat, Gb));
        PetscCall(prescribed_field(Xt, (void *)&flat, Gt));
        jump = PetscAbsReal(PetscAbsReal(Gb[2]) - PetscAbsReal(Gt[2])) > 1e-12;
      }
    if (jump) z[(*n)++] = l;
  }
  PetscFunctionReturn(0);
}

/* The zero displacement conditions (supports, mirror planes) of a run. The
 * direct solver removes their unknowns from the system (DMAddBoundary:
 * section constraints, the smallest matrix); the iterative one keeps them as
 * identity rows (DemorphFESetIdentityRows, once the fused loop is set up),
 * so every node keeps its dim unknowns: the matrix has block size dim and
 * GAMG aggregates whole nodes against the rigid-body modes (with a mirror
 * plane fixing one component of a node, the removed unknowns left nodes of
 * 1 and 2 unknowns and GAMG stalled at 1e-4). */
typedef struct {
  PetscInt n;
  struct {
    PetscInt value, ncomp, comps[3];
  } c[8];
} ubc_list;

static PetscErrorCode zero_u(const dm_sim *s, ubc_list *l, DMLabel bc, const char *name,
                             PetscInt value, PetscInt ncomp, const PetscInt comps[])
{
  PetscFunctionBeginUser;
  if (strcmp(s->mesh.solver, "iterative")) {
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, name, bc, 1, &value, 0, ncomp, comps,
                            (void (*)(void))bc_zero, NULL, NULL, NULL));
    PetscFunctionReturn(0);
  }
  PetscCheck(l->n < 8 && ncomp <= 3, PETSC_COMM_SELF, PETSC_ERR_PLIB, "too many conditions");
  l->c[l->n].value = value, l->c[l->n].ncomp = ncomp;
  for (PetscInt k = 0; k < ncomp; k++) l->c[l->n].comps[k] = comps[k];
  l->n++;
  PetscFunctionReturn(0);
}

static PetscErrorCode zero_u_rows(const dm_sim *s, const ubc_list *l, DMLabel bc)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < l->n; k++)
    PetscCall(DemorphFESetIdentityRows(s->dm, bc, 1, &l->c[k].value, l->c[k].ncomp, l->c[k].comps));
  PetscFunctionReturn(0);
}

static PetscErrorCode sim_scales(const dm_actuator *a, const dm_meshopts *mo, dm_sim *s)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  s->act = *a;
  s->mesh = *mo;
  const dm_params pe = dm_material_params(&a->elastomer);
  s->L = a->layer_thickness;
  s->S = pe.mu;
  s->V0 = a->layer_thickness * sqrt(pe.mu / pe.eps);
  s->dim = mo->dimension == 3 ? 3 : 2;
  s->prescribed = dm_meshopts_prescribed(mo);
  s->quadrants = s->dim == 3 ? dm_meshopts_quadrants(mo) : 0;
  /* -solver auto: the direct solver unless it would not fit in memory */
  if (mo->solver[0]) dm_meshopts_choose_solver(a, &s->mesh);
  PetscFunctionReturn(0);
}

static PetscErrorCode sim_distribute(dm_sim *s)
{
  DM dist = NULL;
  PetscFunctionBeginUser;
  PetscCall(DMSetFromOptions(s->dm));
  PetscCall(DMPlexDistribute(s->dm, 0, NULL, &dist));
  if (dist) {
    PetscCall(DMDestroy(&s->dm));
    s->dm = dist;
  }
  PetscFunctionReturn(0);
}

/* one essential condition on phi per voltage channel, its value s->chat[c]
 * (channel 0 is ground), so that channels can be driven independently */
static PetscErrorCode electrode_bcs(dm_sim *s, DMLabel bc, PetscInt field)
{
  const dm_actuator *a = &s->act;
  PetscInt *ids;
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(a->n_electrodes + 1, &ids));
  for (int c = 0; c < a->n_channels; c++) {
    PetscInt ne = 0;
    char name[32];
    for (int k = 0; k < a->n_electrodes; k++)
      if (a->electrodes[k].channel == c) ids[ne++] = 100 + k;
    if (!ne) continue;
    snprintf(name, sizeof name, c ? "channel_%d" : "ground", c);
    PetscCall(DMAddBoundary(s->dm, DM_BC_ESSENTIAL, name, bc, ne, ids, field, 0, NULL,
                            (void (*)(void))bc_volt, NULL, &s->chat[c], NULL));
  }
  PetscCall(PetscFree(ids));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimCreate(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *mo,
                                dm_sim *s)
{
  PetscFunctionBeginUser;
  if (mo->dimension == 3) {
    int nseg = 0;
    dm_segment *seg = NULL;
    dm_pattern pat;
    /* the concentric -rings_* pattern */
    PetscCheck(!dm_pattern_from_rings(a, &pat), comm, PETSC_ERR_ARG_WRONG, "%s",
               dm_error_message());
    const dm_status st = dm_pattern_segments(&pat, 0.25 * mo->inplane_size, &nseg, &seg);
    dm_pattern_free(&pat);
    PetscCheck(!st, comm, PETSC_ERR_ARG_WRONG, "%s", dm_error_message());
    PetscCall(DemorphSimCreateSegments(comm, a, mo, nseg, seg, s));
    free(seg);
    PetscFunctionReturn(0);
  }
  PetscCall(sim_scales(a, mo, s));
  PetscCall(DemorphMeshCreateAxisym(comm, a, mo, s->L, &s->dm, &s->ncells));
  PetscCall(sim_distribute(s));
  /* nondimensional materials: 0 elastomer, 1 rings */
  const dm_params pe = dm_material_params(&a->elastomer);
  const dm_params ps = dm_material_params(&a->stiffener_material);
  const dm_params p[2] = {{1.0, pe.kappa / pe.mu, pe.jlim, pe.c2 / pe.mu, 1.0},
                          {ps.mu / pe.mu, ps.kappa / pe.mu, ps.jlim, 0.0, ps.eps / pe.eps}};
  const dm_model *m[2] = {dm_model_find(a->elastomer.model), dm_model_find("neohookean")};
  PetscCall(DemorphFESetUp(s->dm, DM_FE_AXISYMMETRIC, 2, s->prescribed ? PETSC_FALSE : PETSC_TRUE,
                           m[0], &p[0]));
  PetscCall(DemorphFESetMaterials(s->dm, "material", 2, m, p));
  DMLabel bc;
  ubc_list ul = {0};
  PetscCall(DMGetLabel(s->dm, "bc", &bc));
  const PetscInt c0 = 0, c1 = 1;
  PetscCall(zero_u(s, &ul, bc, "axis", 1, 1, &c0));
  if (!strcmp(mo->support, "clamped"))
    PetscCall(zero_u(s, &ul, bc, "clamped_rim", 4, 0, NULL));
  else
    PetscCall(zero_u(s, &ul, bc, "rim_z", 3, 1, &c1));
  if (!s->prescribed) {
    PetscCall(electrode_bcs(s, bc, 1));
    PetscCall(DMPlexSetSNESLocalFEM(s->dm, NULL, NULL, NULL));
    PetscCall(DemorphFESetFusedAssembly(s->dm));
  } else {
    field_ctx *fc;
    PetscCall(PetscNew(&fc));
    fc->a = &s->act, fc->L = s->L, fc->imp = mo->imperfection / s->L, fc->dim = 2;
    /* with a stack layout the cells span several layers: those that a jump
     * of the field crosses are integrated layer by layer */
    PetscReal zsplit[DM_MAX_LAYERS + 1];
    PetscInt nsplit = 0;
    if (dm_meshopts_stacked(mo)) PetscCall(field_jumps(fc, zsplit, &nsplit));
    /* the field from the channel potentials at each assembly: the inverse
     * design sets each zone's channel (s->chat) on its own */
    const dm_fe_fused_opts fo = {prescribed_field, fc,     &s->vhat, 0,    NULL, 0,
                                 nsplit,           zsplit, 0,        NULL, NULL, field_channels,
                                 s->chat};
    PetscCall(DemorphFESetFusedAssemblyEx(s->dm, &fo));
    PetscCall(PetscFree(fc));
  }
  PetscCall(zero_u_rows(s, &ul, bc));
  PetscCall(DemorphSimSolverSetUp(comm, s));
  PetscFunctionReturn(0);
}

/* Stiffener segments as embedded lines of the (partial) disk: clipped to
 * the solved quadrants, a segment on a mirror plane carries half its area
 * (its image carries the other half). Lines at the centroid height above
 * the top face (below the bottom face for a bottom-face stiffener),
 * nondimensional. */
static PetscErrorCode segments_to_lines(const dm_sim *s, int nseg, const dm_segment *seg,
                                        PetscInt *nl, dm_fe_line **lines)
{
  const dm_params pe = dm_material_params(&s->act.elastomer);
  const double L = s->L, ztop = s->act.layers;
  const int clipx = s->quadrants == 1, clipy = s->quadrants <= 2;
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(nseg + 1, lines));
  *nl = 0;
  for (int k = 0; k < nseg; k++) {
    double t0 = 0, t1 = 1;
    const double *p0 = seg[k].x0, *p1 = seg[k].x1, tol = 1e-9 * s->act.radius;
    double w = 1;
    /* clip p0 + t (p1 - p0) to x >= 0 and y >= 0 where mirrored */
    for (int d = 0; d < 2; d++) {
      if (!(d == 0 ? clipx : clipy)) continue;
      const double a0 = p0[d], a1 = p1[d];
      if (fabs(a0) < tol && fabs(a1) < tol) {
        w *= 0.5; /* on the mirror plane */
        continue;
      }
      if (a0 < -tol && a1 < -tol)
        t0 = 1, t1 = 0;
      else if (a0 < -tol)
        t0 = fmax(t0, a0 / (a0 - a1));
      else if (a1 < -tol)
        t1 = fmin(t1, a0 / (a0 - a1));
    }
    if (t1 - t0 < 1e-12) continue;
    dm_fe_line *ln = &(*lines)[(*nl)++];
    for (int d = 0; d < 2; d++) {
      ln->x0[d] = (p0[d] + t0 * (p1[d] - p0[d])) / L;
      ln->x1[d] = (p0[d] + t1 * (p1[d] - p0[d])) / L;
    }
    ln->x0[2] = ln->x1[2] =
        seg[k].face == DM_FACE_BOTTOM ? -seg[k].centroid / L : ztop + seg[k].centroid / L;
    ln->area = w * seg[k].area / (L * L);
    ln->model = dm_model_find("neohookean");
    ln->params =
        (dm_params){seg[k].shear_modulus / pe.mu, 100 * seg[k].shear_modulus / pe.mu, 0, 0, 0};
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimCreateSegments(MPI_Comm comm, const dm_actuator *a, const dm_meshopts *mo,
                                        int nseg, const dm_segment *seg, dm_sim *s)
{
  PetscFunctionBeginUser;
  PetscCheck(mo->dimension == 3, comm, PETSC_ERR_ARG_WRONG, "stiffener segments need 3D");
  PetscCall(sim_scales(a, mo, s));
  /* the layered stack shares a cell between the bottom passive layer and the
   * active block; lines below the bottom face take F from that cell, across
   * the field's jump (a coarse bottom-ring case came out 1.4 % high), so
   * with bottom-face stiffeners the default stack is the conforming one
   * (an explicit -mesh_stack_layout is kept) */
  PetscBool given, bottom = PETSC_FALSE;
  PetscCall(PetscOptionsHasName(NULL, NULL, "-mesh_stack_layout", &given));
  for (int k = 0; k < nseg; k++) bottom = bottom || seg[k].face == DM_FACE_BOTTOM;
  /* the same with the imperfection: the lifted cells are not flat, and only
   * flat cells are integrated layer by layer */
  if ((bottom || mo->imperfection_amplitude != 0) && !given)
    PetscCall(PetscStrncpy(s->mesh.stack_layout, "conforming", sizeof s->mesh.stack_layout));
  PetscCall(DemorphMeshCreateDisk3D(comm, a, &s->mesh, s->L, &s->dm, &s->ncells));
  PetscCall(sim_distribute(s));
  const dm_params pe = dm_material_params(&a->elastomer);
  const dm_params p = {1.0, pe.kappa / pe.mu, pe.jlim, pe.c2 / pe.mu, 1.0};
  PetscCall(DemorphFESetUp(s->dm, DM_FE_3D, 2, s->prescribed ? PETSC_FALSE : PETSC_TRUE,
                           dm_model_find(a->elastomer.model), &p));
  DMLabel bc;
  ubc_list ul = {0};
  PetscCall(DMGetLabel(s->dm, "bc", &bc));
  const PetscInt c0 = 0, c1 = 1, c2 = 2, c01[2] = {0, 1};
  /* mirrors (label values 1, 2), then what is left of the rigid motions in
   * plane (5 the centre, 6 the rim on y = 0); 3, 4 the rim's bottom edge
   * and its face */
  if (s->quadrants == 1) PetscCall(zero_u(s, &ul, bc, "mirror_x", 1, 1, &c0));
  if (s->quadrants <= 2) PetscCall(zero_u(s, &ul, bc, "mirror_y", 2, 1, &c1));
  if (s->quadrants == 2) PetscCall(zero_u(s, &ul, bc, "centre_x", 5, 1, &c0));
  if (s->quadrants == 4) {
    PetscCall(zero_u(s, &ul, bc, "centre_xy", 5, 2, c01));
    PetscCall(zero_u(s, &ul, bc, "rim_y", 6, 1, &c1));
  }
  if (!strcmp(mo->support, "clamped"))
    PetscCall(zero_u(s, &ul, bc, "clamped_rim", 4, 0, NULL));
  else if (!strcmp(mo->support, "centre")) {
    /* the rim free: the bottom centre held in z and, where no mirror holds
     * the tilts, one (half) or two (whole disk) bottom rim points in z. A
     * statically determinate support of a sheet under no load but its own
     * actuation carries no reaction: the shape is the free sheet's */
    PetscCall(zero_u(s, &ul, bc, "centre_z", 5, 1, &c2));
    if (s->quadrants >= 2) PetscCall(zero_u(s, &ul, bc, "rim_x_z", 6, 1, &c2));
    if (s->quadrants == 4) PetscCall(zero_u(s, &ul, bc, "rim_y_z", 7, 1, &c2));
  } else
    PetscCall(zero_u(s, &ul, bc, "rim_z", 3, 1, &c2));
  if (!s->prescribed) PetscCall(electrode_bcs(s, bc, 1));
  if (!strcmp(s->mesh.solver, "iterative") && s->prescribed)
    PetscCall(DemorphFEOrderColumns(s->dm, &s->colbs));
  PetscCall(DMPlexSetSNESLocalFEM(s->dm, NULL, NULL, NULL));
  dm_fe_line *lines = NULL;
  PetscCall(segments_to_lines(s, nseg, seg, &s->nlines, &lines));
  field_ctx fc = {&s->act, s->L, 0, 3, &s->mesh};
  PetscReal zsplit[DM_MAX_LAYERS + 1];
  PetscInt nsplit = 0;
  PetscCall(field_jumps(&fc, zsplit, &nsplit));
  const dm_fe_fused_opts fo = {
      prescribed_field, &fc,  &s->vhat,   s->nlines, lines,          a->layers - 0.25, nsplit,
      zsplit,           0.25, sheet_lift, &fc,       field_channels, s->chat};
  PetscCall(DemorphFESetFusedAssemblyEx(s->dm, &fo));
  PetscCall(PetscFree(lines));
  PetscCall(zero_u_rows(s, &ul, bc));
  PetscCall(DemorphSimSolverSetUp(comm, s));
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
