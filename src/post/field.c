/* The true electric field of a solved state and the breakdown margin
 * (field.h): evaluated at the fused loop's quadrature points
 * (DemorphFEFusedPoints) through the model's kernel (dm_model_true_field). */
#include "demorph/field.h"

#include "demorph/fem.h"
#include "demorph/output.h"
#include "demorph/plot.h"
#include "demorph/vtu.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define OFF(f) offsetof(dm_breakdown_opts, f)
static const dm_optspec breakdown_specs[] = {
    {"elastomer_breakdown_field", DM_OPT_REAL, OFF(Eb), "0", "V/m", NULL,
     "electrical breakdown field Eb of the elastomer at its reference area (0: none; "
     "the true field and, with Eb, the margin Eb / |E| are reported)"},
    {"elastomer_breakdown_exponent", DM_OPT_REAL, OFF(exponent), "0", "-", NULL,
     "stretch dependence Eb(lambda_area) = Eb lambda_area^a (empirical; 0: constant)"},
    {"field_edge_distance", DM_OPT_REAL, OFF(edge_distance), "0", "m", NULL,
     "coupled field: the reported maximum excludes points closer than this to an electrode "
     "edge, where the field is singular (0: half a layer thickness)"},
};
const dm_optgroup dm_breakdown_options = {"Electric field and breakdown", breakdown_specs,
                                          sizeof breakdown_specs / sizeof breakdown_specs[0]};

dm_status dm_breakdown_check(const dm_breakdown_opts *o)
{
  if (!(o->Eb >= 0) || !isfinite(o->Eb))
    return dm_error_set(DM_ERR_INPUT,
                        "option -elastomer_breakdown_field: must be >= 0 V/m (got %g)", o->Eb);
  if (!(o->exponent >= -2 && o->exponent <= 4))
    return dm_error_set(DM_ERR_INPUT,
                        "option -elastomer_breakdown_exponent: must be in [-2, 4] (got %g)",
                        o->exponent);
  if (!(o->edge_distance >= 0) || !isfinite(o->edge_distance))
    return dm_error_set(DM_ERR_INPUT, "option -field_edge_distance: must be >= 0 m (got %g)",
                        o->edge_distance);
  return DM_OK;
}

double dm_breakdown_field(const dm_breakdown_opts *o, double area)
{
  if (!(o->Eb > 0)) return 0;
  return o->exponent == 0 ? o->Eb : o->Eb * pow(area, o->exponent);
}

void dm_field_where(char *buf, size_t n, int dim, const double X[3], int layer)
{
  if (dim == 3)
    snprintf(buf, n, "x = %.3f mm, y = %.3f mm, z = %.4f mm, layer %d", 1e3 * X[0], 1e3 * X[1],
             1e3 * X[2], layer + 1);
  else
    snprintf(buf, n, "r = %.3f mm, z = %.4f mm, layer %d", 1e3 * X[0], 1e3 * X[1], layer + 1);
}

void dm_breakdown_track_init(dm_breakdown_track *t)
{
  memset(t, 0, sizeof *t);
  t->min_margin = INFINITY;
  t->first_V = NAN;
}

int dm_breakdown_track_add(dm_breakdown_track *t, const dm_field_report *f)
{
  t->nstates++;
  t->dim = f->dim;
  if (f->Emax > t->Emax) t->Emax = f->Emax, t->Emax_V = f->volts;
  if (!isfinite(f->margin)) return 0;
  if (f->margin < t->min_margin) t->min_margin = f->margin, t->min_margin_V = f->volts;
  if (f->margin < 1 && !t->exceeded) {
    t->exceeded = 1;
    t->first_V = f->volts, t->first_E = f->Emax, t->first_layer = f->margin_layer;
    memcpy(t->first_X, f->Xmargin, sizeof t->first_X);
    return 1;
  }
  return 0;
}

void dm_field_report_print(FILE *f, const dm_field_report *r, const dm_breakdown_opts *o)
{
  char w[160];
  dm_field_where(w, sizeof w, r->dim, r->X, r->layer);
  fprintf(f, "true_field_voltage_V: %g\n", r->volts);
  fprintf(f, "true_field_max_V_per_m: %.6g at %s (reference position)\n", r->Emax, w);
  fprintf(f,
          "true_field_max_state: lambda_3 %.5f, area stretch %.5f, layer nominal V/t_l %.6g V/m, "
          "nominal / lambda_3 %.6g V/m\n",
          r->lambda3, r->area, r->nominal, r->lambda3 > 0 ? r->nominal / r->lambda3 : 0.0);
  if (r->coupled) {
    dm_field_where(w, sizeof w, r->dim, r->Xpeak, r->peak_layer);
    fprintf(f,
            "true_field_edge_exclusion_m: %g (the maximum above is over points at least this far "
            "from every electrode edge)\n",
            r->edge_distance);
    fprintf(f, "true_field_peak_V_per_m: %.6g at %s, %.3g um from an electrode edge%s\n", r->Epeak,
            w, 1e6 * r->peak_edge_dist,
            r->peak_edge_dist < r->edge_distance
                ? " (singular electrode edge: this value depends on the mesh)"
                : "");
  }
  if (r->coupled) {
    fprintf(f, "# near electrode edges: min_distance_um true_field_max_V_per_m "
               "ratio_to_local_V_over_t_lambda3 where\n");
    for (int k = 0; k < 4; k++)
      if (r->edgeE[k] > 0) {
        dm_field_where(w, sizeof w, r->dim, r->edgeX[k], 0);
        *strrchr(w, ',') = '\0'; /* the layer index is not tracked here */
        fprintf(f, "%g %.6g %.4f %s\n", 1e6 * DM_FIELD_EDGE_D[k], r->edgeE[k], r->edgeRatio[k], w);
      }
  }
  fprintf(f, "# layer true_field_max_V_per_m lambda_3 nominal_V_per_m\n");
  for (int l = 0; l < r->nlayers; l++)
    if (r->layer_nominal[l] > 0 || r->layer_E[l] > 0)
      fprintf(f, "%d %.6g %.5f %.6g\n", l + 1, r->layer_E[l], r->layer_l3[l], r->layer_nominal[l]);
  if (o && o->Eb > 0) {
    dm_field_where(w, sizeof w, r->dim, r->Xmargin, r->margin_layer);
    fprintf(f, "breakdown_field_V_per_m: %g (exponent %g of the area stretch)\n", o->Eb,
            o->exponent);
    fprintf(f, "breakdown_margin: %.4f at %s\n", r->margin, w);
  }
}

void dm_breakdown_track_print(FILE *f, const dm_breakdown_track *t, const dm_breakdown_opts *o)
{
  fprintf(f, "true_field_max_over_run_V_per_m: %.6g at %g V\n", t->Emax, t->Emax_V);
  if (!o || !(o->Eb > 0)) return;
  fprintf(f, "breakdown_margin_min: %.4f at %g V\n", t->min_margin, t->min_margin_V);
  if (t->exceeded) {
    char w[160];
    dm_field_where(w, sizeof w, t->dim, t->first_X, t->first_layer);
    fprintf(f, "breakdown: exceeded at %g V, %s (|E| = %.4g V/m)\n", t->first_V, w, t->first_E);
  } else
    fprintf(f, "breakdown: not exceeded\n");
}

/* ---------------------------------------------------------------------- */

/* row of field_<V>V.csv: the point of largest |E| of one cell in one layer */
enum {
  R_X = DM_FIELD_X,
  R_Y = DM_FIELD_X + 1,
  R_Z = DM_FIELD_X + 2,
  R_x = DM_FIELD_x,
  R_LAYER = DM_FIELD_LAYER,
  R_E = DM_FIELD_E,
  R_L3 = DM_FIELD_L3,
  R_AREA = DM_FIELD_AREA,
  R_NOM = DM_FIELD_NOMINAL,
  R_DEDGE = DM_FIELD_EDGE,
  R_MARGIN = DM_FIELD_MARGIN,
  R_MEAN = DM_FIELD_MEAN,
  R_N = DM_FIELD_NCOL
};

typedef struct {
  dm_sim *s;
  dm_actuator *act; /* s->act with the channels' potentials as their scales */
  const dm_breakdown_opts *o;
  dm_field_report *r;
  double scale, vnom; /* |e| to V/m; nominal per unit G */
  int ne;
  double er[2 * DM_MAX_ELECTRODES + 2], ez[2 * DM_MAX_ELECTRODES + 2]; /* edges, m */
  double eside[2 * DM_MAX_ELECTRODES + 2]; /* -1: the electrode lies inside (outer edge) */
  /* rows, when collected */
  int collect;
  PetscInt cell;
  double cur[DM_MAX_LAYERS][R_N];
  int used[DM_MAX_LAYERS];
  double wsum[DM_MAX_LAYERS], esum[DM_MAX_LAYERS]; /* the cell's weighted |E| per layer */
  double *rows;
  size_t nrows, cap;
  int bad;
} field_ctx;

static void flush_rows(field_ctx *c)
{
  for (int l = 0; l < DM_MAX_LAYERS; l++) {
    if (!c->used[l]) continue;
    c->used[l] = 0;
    c->cur[l][R_MEAN] = c->wsum[l] > 0 ? c->esum[l] / c->wsum[l] : c->cur[l][R_E];
    c->wsum[l] = c->esum[l] = 0;
    if (c->nrows == c->cap) {
      c->cap = c->cap ? 2 * c->cap : 1024;
      double *nr = realloc(c->rows, sizeof(double) * R_N * c->cap);
      if (!nr) {
        c->bad = 1;
        return;
      }
      c->rows = nr;
    }
    memcpy(c->rows + R_N * c->nrows++, c->cur[l], sizeof c->cur[l]);
  }
}

static PetscErrorCode at_point(void *ctx, const dm_fe_point *pt)
{
  field_ctx *c = ctx;
  dm_sim *s = c->s;
  dm_field_report *r = c->r;
  const int dim = s->dim;
  PetscFunctionBeginUser;
  /* the elastomer (nondimensional shear modulus 1); the rings hold no field
   * that could break down the sheet */
  if (pt->p->mu != 1.0) PetscFunctionReturn(0);
  const double G[3] = {pt->G[0], pt->G[1], dim == 3 ? pt->G[2] : 0.0};
  const double N[3] = {0, dim == 2 ? 1.0 : 0.0, dim == 3 ? 1.0 : 0.0};
  double E[3], Eabs, area;
  if (dm_model_true_field(pt->F, G, N, E, &Eabs, &area)) PetscFunctionReturn(0);
  double J = pt->F[0] * (pt->F[4] * pt->F[8] - pt->F[5] * pt->F[7]) -
             pt->F[1] * (pt->F[3] * pt->F[8] - pt->F[5] * pt->F[6]) +
             pt->F[2] * (pt->F[3] * pt->F[7] - pt->F[4] * pt->F[6]);
  const double l3 = J / area;
  Eabs *= c->scale;
  /* the flat reference position (the imperfection removed), m */
  const double L = s->L;
  double Zf = pt->X[dim - 1];
  if (dim == 2)
    Zf -= s->mesh.imperfection / L * (1 - pow(pt->X[0] * L / s->act.radius, 2));
  else if (s->mesh.imperfection_amplitude != 0)
    Zf -= dm_meshopts_lift(&s->mesh, s->act.radius / L, pt->X[0], pt->X[1]) / L;
  int layer = (int)floor(Zf);
  if (layer < 0) layer = 0;
  if (layer >= s->act.layers) layer = s->act.layers - 1;
  const double rr = dim == 3 ? hypot(pt->X[0], pt->X[1]) * L : pt->X[0] * L;
  double dedge = INFINITY;
  int kedge = -1;
  for (int k = 0; k < c->ne; k++) {
    const double d = hypot(rr - c->er[k], Zf * L - c->ez[k]);
    if (d < dedge) dedge = d, kedge = k;
  }
  PetscReal G0[3];
  PetscCall(DemorphSimReferenceField(s, c->act, pt->X, G0));
  const double nom = fabs(G0[dim - 1]) * c->vnom;
  const double Xm[3] = {pt->X[0] * L, dim == 3 ? pt->X[1] * L : Zf * L, dim == 3 ? Zf * L : 0};
  const double Eb = dm_breakdown_field(c->o, area);
  const double margin = Eb > 0 && Eabs > 0 ? Eb / Eabs : INFINITY;
  if (Eabs > r->Epeak) {
    r->Epeak = Eabs, r->peak_layer = layer, r->peak_edge_dist = dedge;
    memcpy(r->Xpeak, Xm, sizeof Xm);
  }
  if (r->coupled && dedge < 8 * s->act.layer_thickness) {
    /* against the layer's V / (t_l lambda_3) on the electrode's side of
     * the nearest edge (beyond it, in the fringe, the nominal field is 0) */
    double nin = nom;
    if (!(nin > 0) && kedge >= 0 && rr > 0) {
      const double rin = c->er[kedge] + c->eside[kedge] * 1e-9 * s->act.radius, f = rin / rr;
      PetscReal Xi[3] = {pt->X[0] * f, dim == 3 ? pt->X[1] * f : pt->X[1], dim == 3 ? pt->X[2] : 0};
      PetscCall(DemorphSimReferenceField(s, c->act, Xi, G0));
      nin = fabs(G0[dim - 1]) * c->vnom;
    }
    for (int k = 0; k < 4 && nin > 0; k++)
      if (dedge >= DM_FIELD_EDGE_D[k] && Eabs > r->edgeE[k]) {
        r->edgeE[k] = Eabs, r->edgeRatio[k] = Eabs * l3 / nin;
        memcpy(r->edgeX[k], Xm, sizeof Xm);
      }
  }
  const int away = !r->coupled || dedge >= r->edge_distance;
  if (away) {
    if (Eabs > r->Emax) {
      r->Emax = Eabs, r->layer = layer, r->lambda3 = l3, r->area = area, r->nominal = nom;
      memcpy(r->X, Xm, sizeof Xm);
      for (int i = 0; i < 3; i++) r->x[i] = (i < dim ? pt->X[i] + pt->u[i] : 0) * L;
    }
    if (Eabs > r->layer_E[layer]) r->layer_E[layer] = Eabs, r->layer_l3[layer] = l3;
    if (margin < r->margin) {
      r->margin = margin, r->margin_layer = layer;
      memcpy(r->Xmargin, Xm, sizeof Xm);
    }
  }
  if (nom > r->layer_nominal[layer]) r->layer_nominal[layer] = nom;
  if (!c->collect) PetscFunctionReturn(0);
  if (pt->cell != c->cell) flush_rows(c), c->cell = pt->cell;
  double *row = c->cur[layer];
  c->wsum[layer] += pt->w, c->esum[layer] += pt->w * Eabs;
  if (!c->used[layer] || Eabs > row[R_E]) {
    c->used[layer] = 1;
    for (int i = 0; i < 3; i++) row[R_X + i] = Xm[i];
    for (int i = 0; i < 3; i++) row[R_x + i] = (i < dim ? pt->X[i] + pt->u[i] : 0) * L;
    row[R_LAYER] = layer, row[R_E] = Eabs, row[R_L3] = l3, row[R_AREA] = area, row[R_NOM] = nom;
    row[R_DEDGE] = dedge, row[R_MARGIN] = margin;
  }
  PetscFunctionReturn(0);
}

/* the value and the n doubles data of the rank with the largest (sign 1)
 * or smallest (-1) value, on every rank */
static PetscErrorCode reduce_loc(MPI_Comm comm, int sign, double *val, double *data, int n)
{
  struct {
    double v;
    int rank;
  } in, out;
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  in.v = sign * *val, in.rank = rank;
  PetscCallMPI(MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm));
  *val = sign * out.v;
  PetscCallMPI(MPI_Bcast(data, n, MPI_DOUBLE, out.rank, comm));
  PetscFunctionReturn(0);
}

/* -log_view: the field passes (one per accepted state) */
static PetscLogEvent field_event(void)
{
  static PetscLogEvent ev = -1;
  if (ev < 0) PetscLogEventRegister("DemorphField", DM_CLASSID, &ev);
  return ev;
}

static PetscErrorCode field_eval(dm_sim *s, Vec U, const dm_breakdown_opts *o, dm_field_report *r,
                                 field_ctx *c)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)s->dm);
  PetscFunctionBeginUser;
  memset(r, 0, sizeof *r);
  r->volts = s->vhat * s->V0, r->dim = s->dim, r->coupled = !s->prescribed;
  r->edge_distance = o->edge_distance > 0 ? o->edge_distance : 0.5 * s->act.layer_thickness;
  r->margin = INFINITY, r->nlayers = s->act.layers;
  /* the nominal field from the channels' potentials (a design sets them
   * one by one; simulate as channel_scale x the voltage) */
  PetscCall(PetscNew(&c->act));
  *c->act = s->act;
  for (int k = 0; k < s->act.n_channels; k++) c->act->channel_scale[k] = s->chat[k];
  c->s = s, c->o = o, c->r = r, c->scale = s->V0 / s->L, c->vnom = s->V0 / s->L;
  c->cell = -1;
  /* electrode edges inside the sheet: where the coupled field is singular */
  const dm_actuator *a = &s->act;
  const double tol = 1e-9 * a->radius;
  for (int k = 0; k < a->n_electrodes; k++) {
    const dm_electrode *e = &a->electrodes[k];
    if (e->mask_zone) continue; /* polygon zones: prescribed field only, no fringing solved */
    const double z = e->interface * a->layer_thickness;
    if (e->r_inner > tol) c->er[c->ne] = e->r_inner, c->eside[c->ne] = 1, c->ez[c->ne++] = z;
    if (e->r_outer < a->radius - tol)
      c->er[c->ne] = e->r_outer, c->eside[c->ne] = -1, c->ez[c->ne++] = z;
  }
  PetscCall(PetscLogEventBegin(field_event(), 0, 0, 0, 0));
  const PetscErrorCode ierr = DemorphFEFusedPoints(s->dm, U ? U : s->u, at_point, c);
  PetscCall(PetscLogEventEnd(field_event(), 0, 0, 0, 0));
  PetscCall(PetscFree(c->act));
  PetscCall(ierr);
  if (c->collect) flush_rows(c);
  PetscCheck(!c->bad, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  /* over the ranks */
  {
    double d[13];
    memcpy(d, r->X, 3 * sizeof(double)), memcpy(d + 3, r->x, 3 * sizeof(double));
    d[6] = r->lambda3, d[7] = r->area, d[8] = r->nominal, d[9] = r->layer;
    PetscCall(reduce_loc(comm, 1, &r->Emax, d, 10));
    memcpy(r->X, d, 3 * sizeof(double)), memcpy(r->x, d + 3, 3 * sizeof(double));
    r->lambda3 = d[6], r->area = d[7], r->nominal = d[8], r->layer = (int)d[9];
    memcpy(d, r->Xpeak, 3 * sizeof(double));
    d[3] = r->peak_edge_dist, d[4] = r->peak_layer;
    PetscCall(reduce_loc(comm, 1, &r->Epeak, d, 5));
    memcpy(r->Xpeak, d, 3 * sizeof(double));
    r->peak_edge_dist = d[3], r->peak_layer = (int)d[4];
    memcpy(d, r->Xmargin, 3 * sizeof(double));
    d[3] = r->margin_layer;
    {
      double m = isfinite(r->margin) ? r->margin : 1e300; /* no Eb: infinite everywhere */
      PetscCall(reduce_loc(comm, -1, &m, d, 4));
      r->margin = m >= 1e300 ? INFINITY : m;
    }
    memcpy(r->Xmargin, d, 3 * sizeof(double));
    r->margin_layer = (int)d[3];
    for (int k = 0; k < 4; k++) {
      double e4[4] = {r->edgeRatio[k], r->edgeX[k][0], r->edgeX[k][1], r->edgeX[k][2]};
      PetscCall(reduce_loc(comm, 1, &r->edgeE[k], e4, 4));
      r->edgeRatio[k] = e4[0], r->edgeX[k][0] = e4[1], r->edgeX[k][1] = e4[2],
      r->edgeX[k][2] = e4[3];
    }
    for (int l = 0; l < r->nlayers; l++) {
      double v = r->layer_E[l], l3 = r->layer_l3[l];
      PetscCall(reduce_loc(comm, 1, &v, &l3, 1));
      r->layer_E[l] = v, r->layer_l3[l] = l3;
    }
    PetscCallMPI(
        MPI_Allreduce(MPI_IN_PLACE, r->layer_nominal, r->nlayers, MPI_DOUBLE, MPI_MAX, comm));
  }
  r->loaded_layer = 0;
  for (int l = 1; l < r->nlayers; l++)
    if (r->layer_E[l] > r->layer_E[r->loaded_layer]) r->loaded_layer = l;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimField(dm_sim *s, Vec U, const dm_breakdown_opts *o, dm_field_report *r)
{
  field_ctx *c;
  PetscFunctionBeginUser;
  PetscCall(PetscNew(&c));
  const PetscErrorCode ierr = field_eval(s, U, o, r, c);
  free(c->rows);
  PetscCall(PetscFree(c));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* NaN pixels take a neighbour's value, pass by pass (the rows are one per
 * cell and layer: coarser than the pixels in places) */
static void fill_gaps(double *z, int nx, int ny)
{
  const size_t N = (size_t)nx * ny;
  double *t = malloc(sizeof(double) * N);
  if (!t) return;
  for (int pass = 0; pass < 400; pass++) {
    int left = 0;
    memcpy(t, z, sizeof(double) * N);
    for (int i = 0; i < nx; i++)
      for (int j = 0; j < ny; j++) {
        const size_t k = (size_t)i * ny + j;
        if (!isnan(t[k])) continue;
        double v = NAN;
        if (i > 0 && !isnan(t[k - ny])) v = t[k - ny];
        if (i + 1 < nx && !isnan(t[k + ny])) v = t[k + ny];
        if (j > 0 && !isnan(t[k - 1])) v = t[k - 1];
        if (j + 1 < ny && !isnan(t[k + 1])) v = t[k + 1];
        z[k] = v;
        left += isnan(v);
      }
    if (!left) break;
  }
  free(t);
}

static dm_status write_outputs(dm_sim *s, const dm_field_report *r, const double *rows,
                               size_t nrows, const char *dir, int plots, char names[][128],
                               int *nnames)
{
  char name[128];
  dm_outfile o;
  const int d3 = s->dim == 3;
  snprintf(name, sizeof name, "field_%gV.csv", r->volts);
  dm_status st = dm_outfile_open(&o, dir, name, 1);
  if (st) return st;
  fprintf(o.f,
          "%s,layer,true_field_V_per_m,lambda_3,area_stretch,nominal_field_V_per_m,"
          "edge_distance_mm,breakdown_margin,true_field_cell_mean_V_per_m\n",
          d3 ? "X_mm,Y_mm,Z_mm,x_mm,y_mm,z_mm" : "R_mm,Z_mm,r_mm,z_mm");
  for (size_t i = 0; i < nrows; i++) {
    const double *w = rows + R_N * i;
    if (d3)
      fprintf(o.f, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", 1e3 * w[R_X], 1e3 * w[R_Y], 1e3 * w[R_Z],
              1e3 * w[R_x], 1e3 * w[R_x + 1], 1e3 * w[R_x + 2]);
    else
      fprintf(o.f, "%.6f,%.6f,%.6f,%.6f", 1e3 * w[R_X], 1e3 * w[R_Y], 1e3 * w[R_x],
              1e3 * w[R_x + 1]);
    fprintf(o.f, ",%d,%.10g,%.10g,%.10g,%.10g,", (int)w[R_LAYER] + 1, w[R_E], w[R_L3], w[R_AREA],
            w[R_NOM]);
    if (isfinite(w[R_DEDGE])) fprintf(o.f, "%.6f", 1e3 * w[R_DEDGE]);
    fprintf(o.f, ",");
    /* no margin where there is (next to) no field */
    if (isfinite(w[R_MARGIN]) && w[R_MARGIN] < 1e9) fprintf(o.f, "%.6g", w[R_MARGIN]);
    fprintf(o.f, ",%.10g\n", w[R_MEAN]);
  }
  if ((st = dm_outfile_commit(&o))) return st;
  snprintf(names[(*nnames)++], 128, "%s", name);
  /* the rows as a point cloud at their current positions */
  {
    const int n = (int)nrows;
    double *xyz = malloc(sizeof(double) * (3 * nrows + 1)),
           *v = malloc(sizeof(double) * (5 * nrows + 1));
    if (!xyz || !v) {
      free(xyz), free(v);
      return dm_error_set(DM_ERR_SYSTEM, "out of memory");
    }
    for (int i = 0; i < n; i++) {
      const double *w = rows + R_N * i;
      for (int k = 0; k < 3; k++) xyz[3 * i + k] = w[R_x + k];
      v[i] = w[R_E], v[n + i] = w[R_L3], v[2 * n + i] = w[R_LAYER] + 1, v[3 * n + i] = w[R_NOM],
      v[4 * n + i] = isfinite(w[R_MARGIN]) ? w[R_MARGIN] : -1;
    }
    const dm_vtu_array pd[5] = {{"true_field_V_per_m", 1, v},
                                {"lambda_3", 1, v + n},
                                {"layer", 1, v + 2 * n},
                                {"nominal_field_V_per_m", 1, v + 3 * n},
                                {"breakdown_margin", 1, v + 4 * n}};
    const dm_vtu_grid g = {n, xyz, n, NULL, 5, 0, pd, NULL, "voltage_V", r->volts, DM_VTU_AUTO};
    snprintf(name, sizeof name, "field_%gV.vtu", r->volts);
    st = dm_vtu_write(dir, name, &g);
    free(xyz), free(v);
    if (st) return st;
    snprintf(names[(*nnames)++], 128, "%s", name);
  }
  if (!plots || !nrows) return DM_OK;
  /* the map: 2D the undeformed cross-section, 3D the most loaded layer */
  const double R = s->act.radius, H = s->act.layers * s->act.layer_thickness;
  int nx, ny;
  double x0, x1, y0, y1;
  if (!d3) {
    nx = 500, ny = 10 * s->act.layers + 1, x0 = 0, x1 = R, y0 = 0, y1 = H;
  } else {
    /* the solved part: a quadrant, the half y >= 0 or the whole disk */
    x0 = s->quadrants == 1 ? 0 : -R, y0 = s->quadrants == 4 ? -R : 0, x1 = y1 = R;
    nx = (int)(300 * (x1 - x0) / R) + 1, ny = (int)(300 * (y1 - y0) / R) + 1;
  }
  const size_t N = (size_t)nx * ny;
  double *z = malloc(sizeof(double) * 2 * N);
  if (!z) return dm_error_set(DM_ERR_SYSTEM, "out of memory");
  double *zr = z + N; /* 2D: |E| over the layer's nominal V / t_l */
  for (size_t k = 0; k < 2 * N; k++) z[k] = NAN;
  if (!d3) {
    /* each pixel from the rows of its own layer (the layer interfaces stay
     * sharp where the field jumps), linear in R between the two rows
     * around it */
    size_t *idx = malloc(sizeof(size_t) * (nrows + 1));
    if (!idx) {
      free(z);
      return dm_error_set(DM_ERR_SYSTEM, "out of memory");
    }
    for (int l = 0; l < s->act.layers; l++) {
      size_t m = 0;
      for (size_t i = 0; i < nrows; i++)
        if ((int)rows[R_N * i + R_LAYER] == l) idx[m++] = i;
      if (!m) continue;
      /* insertion sort by R (one row per cell: a few hundred) */
      for (size_t i = 1; i < m; i++)
        for (size_t k = i; k > 0 && rows[R_N * idx[k - 1] + R_X] > rows[R_N * idx[k] + R_X]; k--) {
          const size_t t = idx[k];
          idx[k] = idx[k - 1], idx[k - 1] = t;
        }
      for (int j = 0; j < ny; j++) {
        const double Z = H * j / (ny - 1);
        const int lj = (int)fmin(floor(Z / s->act.layer_thickness), s->act.layers - 1);
        if (lj != l) continue;
        size_t q = 0;
        for (int i = 0; i < nx; i++) {
          const double X = R * i / (nx - 1);
          while (q + 1 < m && rows[R_N * idx[q + 1] + R_X] <= X) q++;
          const double *w0 = rows + R_N * idx[q], *w1 = q + 1 < m ? rows + R_N * idx[q + 1] : w0;
          double t = w1[R_X] > w0[R_X] ? (X - w0[R_X]) / (w1[R_X] - w0[R_X]) : 0;
          t = fmin(fmax(t, 0), 1);
          /* no blending across an electrode's edge (nominal field on one side) */
          if ((w0[R_NOM] > 0) != (w1[R_NOM] > 0)) t = t < 0.5 ? 0 : 1;
          /* the cells' means: their maxima jump between a layer's faces */
          z[(size_t)i * ny + j] = 1e-6 * ((1 - t) * w0[R_MEAN] + t * w1[R_MEAN]);
          const double r0 = w0[R_NOM] > 0 ? w0[R_MEAN] / w0[R_NOM] : NAN,
                       r1 = w1[R_NOM] > 0 ? w1[R_MEAN] / w1[R_NOM] : NAN;
          zr[(size_t)i * ny + j] = t == 0 ? r0 : t == 1 ? r1 : (1 - t) * r0 + t * r1;
        }
      }
    }
    free(idx);
  } else {
    for (size_t i = 0; i < nrows; i++) {
      const double *w = rows + R_N * i;
      /* the electroded part: its own colour range shows the thinning */
      if ((int)w[R_LAYER] != r->loaded_layer || !(w[R_NOM] > 0)) continue;
      const int ix = (int)lround((w[R_X] - x0) / (x1 - x0) * (nx - 1)),
                iy = (int)lround((w[R_Y] - y0) / (y1 - y0) * (ny - 1));
      if (ix < 0 || ix >= nx || iy < 0 || iy >= ny) continue;
      double *p = &z[(size_t)ix * ny + iy];
      const double v = 1e-6 * w[R_E];
      if (isnan(*p) || v > *p) *p = v;
    }
    fill_gaps(z, nx, ny);
    /* blank where the layer has no field (beyond its electrodes, the disk) */
    const double L = s->L;
    for (int i = 0; i < nx; i++)
      for (int j = 0; j < ny; j++) {
        const double px = x0 + (x1 - x0) * i / (nx - 1), py = y0 + (y1 - y0) * j / (ny - 1);
        PetscReal X[3] = {px / L, py / L, r->loaded_layer + 0.5}, G[3];
        if (s->mesh.imperfection_amplitude != 0)
          X[2] += dm_meshopts_lift(&s->mesh, R / L, X[0], X[1]) / L;
        if (hypot(px, py) > R || DemorphSimReferenceField(s, NULL, X, G) || G[2] == 0)
          z[(size_t)i * ny + j] = NAN;
      }
  }
  char title[256], t2[160];
  snprintf(name, sizeof name, "field_%gV.png", r->volts);
  if (d3) {
    /* the colour range of the bulk: edge peaks are clipped (marked on the
     * colour bar) */
    double lo = INFINITY;
    for (size_t k = 0; k < N; k++)
      if (!isnan(z[k])) lo = fmin(lo, z[k]);
    dm_mapopts mo = {lo, 1e-6 * r->Emax, 1, 1};
    if (!(mo.zmax > mo.zmin)) mo.zmax = NAN, mo.zmin = NAN;
    snprintf(title, sizeof title, "True field |E|, electroded layer %d, %g kV (max %.2f V/#gmm)",
             r->loaded_layer + 1, 1e-3 * r->volts, 1e-6 * r->Emax);
    st = dm_plot_map(dir, name, title, "x (mm)", "y (mm)", "|E| (V/#gmm)", nx, ny, 1e3 * x0,
                     1e3 * x1, 1e3 * y0, 1e3 * y1, z, &mo);
  } else {
    snprintf(title, sizeof title, "True field |E| at %g kV (max %.1f V/#gmm at r = %.2f mm)",
             1e-3 * r->volts, 1e-6 * r->Emax, 1e3 * r->X[0]);
    snprintf(t2, sizeof t2, "|E| / (V/t#dl#u) in the active layers (thinning, fringing)");
    const char *titles[2] = {title, t2}, *zl[2] = {"|E| (V/#gmm)", "ratio"};
    const double *zz[2] = {z, zr};
    st = dm_plot_maps(dir, name, 2, titles, "R (mm, undeformed)", "Z (mm)", zl, nx, ny, 0, 1e3 * R,
                      0, 1e3 * H, zz, NULL);
  }
  free(z);
  if (!st) snprintf(names[(*nnames)++], 128, "%s", name);
  return st;
}

PetscErrorCode DemorphSimFieldRows(dm_sim *s, const dm_breakdown_opts *o, dm_field_report *r,
                                   size_t *nrows, double **rows)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)s->dm);
  PetscMPIInt rank, size;
  field_ctx *c;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscNew(&c));
  c->collect = 1;
  PetscErrorCode ierr = field_eval(s, NULL, o, r, c);
  /* the rows onto rank 0 */
  double *all = NULL;
  size_t ntot = 0;
  if (!ierr) {
    int cnt = (int)(R_N * c->nrows), *counts = NULL, *displ = NULL;
    if (!rank) counts = malloc(sizeof(int) * size), displ = malloc(sizeof(int) * size);
    ierr = MPI_Gather(&cnt, 1, MPI_INT, counts, 1, MPI_INT, 0, comm);
    if (!rank && !ierr) {
      for (int q = 0; q < size; q++) displ[q] = (int)ntot, ntot += (size_t)counts[q];
      all = malloc(sizeof(double) * (ntot + 1));
    }
    if (!ierr)
      ierr = MPI_Gatherv(c->rows, cnt, MPI_DOUBLE, all, counts, displ, MPI_DOUBLE, 0, comm);
    free(counts), free(displ);
  }
  free(c->rows);
  PetscCall(PetscFree(c));
  PetscCall(ierr);
  PetscCheck(rank || all, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  *nrows = ntot / R_N, *rows = all;
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimFieldZones(dm_sim *s, Vec U, const dm_breakdown_opts *o, int nz,
                                    const double *edge, double *E, double *area)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)s->dm);
  field_ctx *c;
  dm_field_report r;
  PetscFunctionBeginUser;
  PetscCall(PetscNew(&c));
  c->collect = 1;
  PetscErrorCode ierr = field_eval(s, U, o, &r, c);
  for (int i = 0; i < nz; i++) E[i] = 0, area[i] = 1;
  for (size_t k = 0; !ierr && k < c->nrows; k++) {
    const double *w = c->rows + R_N * k;
    /* the zone's active layers, away from the (singular) electrode edges */
    if (!(w[R_NOM] > 0) || (r.coupled && w[R_DEDGE] < r.edge_distance)) continue;
    const double rr = s->dim == 3 ? hypot(w[R_X], w[R_Y]) : w[R_X];
    for (int i = 0; i < nz; i++)
      if (rr >= edge[i] && rr < edge[i + 1] && w[R_E] > E[i]) E[i] = w[R_E], area[i] = w[R_AREA];
  }
  free(c->rows);
  PetscCall(PetscFree(c));
  PetscCall(ierr);
  for (int i = 0; i < nz; i++) PetscCall(reduce_loc(comm, 1, &E[i], &area[i], 1));
  PetscFunctionReturn(0);
}

PetscErrorCode DemorphSimFieldWrite(dm_sim *s, const dm_breakdown_opts *o, const char *dir,
                                    int plots, char names[][128], int *nnames)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)s->dm);
  PetscMPIInt rank;
  dm_field_report r;
  double *rows;
  size_t nrows;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(DemorphSimFieldRows(s, o, &r, &nrows, &rows));
  int err = 0;
  if (!rank) {
    err = write_outputs(s, &r, rows, nrows, dir, plots, names, nnames) != DM_OK;
    free(rows);
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "field outputs in %s: %s", dir, dm_error_message());
  PetscFunctionReturn(0);
}
