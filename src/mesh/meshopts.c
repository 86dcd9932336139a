/* The mesh options of both models (the axisymmetric section's and the 3D
 * disk's), their checks, and the questions the solver asks of them: which
 * electrostatics, which part of the disk, whether the cells span a stack,
 * the 3D imperfection's lift. */
#include "demorph/mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define OFF(f) offsetof(dm_meshopts, f)
static const dm_optspec mesh_specs[] = {
    {"mesh_layer_elements", DM_OPT_INT, OFF(layer_elements), "1", "-", NULL,
     "elements through each elastomer layer"},
    {"mesh_ring_elements", DM_OPT_INT, OFF(ring_elements), "4", "-", NULL,
     "elements across a ring (>= 4)"},
    {"mesh_ring_height_elements", DM_OPT_INT, OFF(ring_height_elements), "2", "-", NULL,
     "elements through a ring's height"},
    {"mesh_radial_size", DM_OPT_REAL, OFF(radial_size), "0.25e-3", "m", NULL,
     "largest radial element size (without rings, a quarter of it at the outer electrode edge)"},
    {"mesh_grading", DM_OPT_REAL, OFF(grading), "1.5", "-", NULL,
     "largest size ratio of neighbouring radial elements (1..4)"},
    {"imperfection", DM_OPT_REAL, OFF(imperfection), "0", "m", NULL,
     "stress-free initial bump (1 - (r/R)^2) of this height, to pick a branch"},
    {"support", DM_OPT_STRING, OFF(support), "rim_z", "-", "rim_z|clamped|centre",
     "outer edge: bottom corner fixed in z (free to rotate and slide), or the whole edge "
     "clamped; centre: the rim free, the bottom centre held in z and the tilts the mirrors "
     "leave by one (half) or two (whole disk) bottom rim points in z: no reactions (3D)"},
};
const dm_optgroup dm_mesh_options = {"Mesh", mesh_specs, sizeof mesh_specs / sizeof mesh_specs[0]};

dm_status dm_meshopts_check(const dm_meshopts *o)
{
  if (o->layer_elements < 1 || o->layer_elements > 16)
    return dm_error_set(DM_ERR_INPUT, "option -mesh_layer_elements: %d is outside 1..16",
                        o->layer_elements);
  if (o->ring_elements < 4 || o->ring_elements > 64)
    return dm_error_set(DM_ERR_INPUT, "option -mesh_ring_elements: %d is outside 4..64",
                        o->ring_elements);
  if (o->ring_height_elements < 1 || o->ring_height_elements > 16)
    return dm_error_set(DM_ERR_INPUT, "option -mesh_ring_height_elements: %d is outside 1..16",
                        o->ring_height_elements);
  if (!(o->radial_size > 0))
    return dm_error_set(DM_ERR_INPUT, "option -mesh_radial_size: must be > 0 m (got %g)",
                        o->radial_size);
  if (!(o->grading >= 1.0 && o->grading <= 4.0))
    return dm_error_set(DM_ERR_INPUT, "option -mesh_grading: %g is outside 1..4", o->grading);
  if (!(o->imperfection == o->imperfection))
    return dm_error_set(DM_ERR_INPUT, "option -imperfection: not a number");
  /* the 2D stack layouts: the cells span several layers; a bumped cell is
   * not flat, and only flat cells are integrated layer by layer */
  if (o->dimension != 3 && dm_options_given("mesh_stack_layout")) {
    if (!dm_meshopts_prescribed(o))
      return dm_error_set(DM_ERR_INPUT, "option -mesh_stack_layout: only with -electrostatics "
                                        "prescribed (the coupled potential needs every layer)");
    /* the layered stack's cells across the passive/active interface
     * (integrated layer by layer) miss the kink of the strain there: on the
     * paper actuator 7 % low at 3 kV with 2 elements, 3 % high with 4 */
    if (strcmp(o->stack_layout, "conforming"))
      return dm_error_set(DM_ERR_INPUT,
                          "option -mesh_stack_layout %s: the axisymmetric mesh takes "
                          "conforming only (element faces on both passive/active "
                          "interfaces)",
                          o->stack_layout);
    if (dm_options_given("mesh_layer_elements"))
      return dm_error_set(DM_ERR_INPUT, "option -mesh_layer_elements: not with "
                                        "-mesh_stack_layout (use -mesh_stack_elements)");
  }
  /* a free sheet held at one point: the quarter model's mirrors remove the
   * tilts, nothing else would (read after the 3D model's options) */
  if (!strcmp(o->support, "centre") && o->dimension != 3)
    return dm_error_set(DM_ERR_INPUT, "option -support centre: only with -dimension 3 (the "
                                      "axisymmetric section has no free rim to hold)");
  return DM_OK;
}

static const dm_optspec model3d_specs[] = {
    {"dimension", DM_OPT_INT, OFF(dimension), "2", "-", NULL,
     "2: axisymmetric cross-section (concentric rings only); 3: the whole sheet, any pattern"},
    {"electrostatics", DM_OPT_STRING, OFF(electrostatics), "auto", "-", "auto|coupled|prescribed",
     "potential as an unknown (coupled), or the ideal-electrode field dV/t0 in each active layer "
     "(prescribed); auto: the prescribed field on the stack where every active layer carries the "
     "same field at every radius, else coupled (docs/fe_model.md)"},
    {"symmetry", DM_OPT_STRING, OFF(symmetry), "none", "-", "none|half|quarter",
     "3D: solve half (mirror y = 0) or a quarter (mirrors x = 0, y = 0) of a symmetric design"},
    {"mesh_inplane_size", DM_OPT_REAL, OFF(inplane_size), "1e-3", "m", NULL,
     "3D: largest in-plane element size"},
    {"mesh_edge_size", DM_OPT_REAL, OFF(edge_size), "0.25e-3", "m", NULL,
     "3D: radial element size at the electrode edge"},
    {"mesh_stack_elements", DM_OPT_INT, OFF(stack_elements), "2", "-", NULL,
     "prescribed field: Q2 elements through the bottom passive layer and the active layers "
     "(layered stack; the top passive layer gets one), or through the active layers "
     "(conforming; each passive layer gets one)"},
    {"mesh_stack_layout", DM_OPT_STRING, OFF(stack_layout), "layered", "-", "conforming|layered",
     "prescribed field (3D; in 2D conforming only, when given; the force map's 2D default): "
     "elements through the bottom passive layer and the active block that "
     "the field jumps cross, integrated layer by layer, the top passive layer its own element "
     "(layered: 7 instead of 9 node layers with 2 elements, the same apex to 0.2 %), or "
     "element faces on both passive/active interfaces (conforming; the default with bottom-face "
     "stiffeners, which layered puts in a cell across a field jump)"},
    {"solver", DM_OPT_STRING, OFF(solver), "auto", "-", "auto|direct|iterative",
     "linear solver of a Newton step: direct (MUMPS LDL^T) or iterative (GMRES with smoothed-"
     "aggregation multigrid, GAMG, on the rigid-body modes of the displacement; in 3D the "
     "unknowns numbered by node column and each column solved exactly by the smoother; a field "
     "split with the coupled potential); -ksp_* / -pc_* options override either; auto: direct "
     "unless its memory (about 18 kB per unknown) exceeds -solver_memory, then iterative (3D)"},
    {"solver_memory", DM_OPT_REAL, OFF(solver_memory), "0", "B", NULL,
     "memory the solver may use (0: the machine's physical memory); -solver auto and the 3D "
     "mesh's size check compare their estimate with it"},
    {"imperfection_amplitude", DM_OPT_REAL, OFF(imperfection_amplitude), "0", "m", NULL,
     "3D: stress-free lift of the reference sheet, A 4 rho^2 (1 - rho^2) cos(m theta) (rho = "
     "r / radius; zero at the centre and the rim, A at rho = 0.71), to pick a buckling mode"},
    {"imperfection_mode", DM_OPT_INT, OFF(imperfection_mode), "2", "-", NULL,
     "3D: the imperfection's number of waves m around the disk (0..64; odd m has no mirror "
     "x = 0, so not with -symmetry quarter)"},
};
const dm_optgroup dm_model3d_options = {"3D model", model3d_specs,
                                        sizeof model3d_specs / sizeof model3d_specs[0]};

dm_status dm_meshopts_check3d(const dm_meshopts *o)
{
  if (o->dimension != 2 && o->dimension != 3)
    return dm_error_set(DM_ERR_INPUT, "option -dimension: %d is not 2 or 3", o->dimension);
  if (o->dimension == 2 && strcmp(o->symmetry, "none") && o->symmetry[0])
    return dm_error_set(DM_ERR_INPUT,
                        "option -symmetry %s: only with -dimension 3 (2D is axisymmetric)",
                        o->symmetry);
  if (!(o->inplane_size > 0 && o->inplane_size < 1))
    return dm_error_set(DM_ERR_INPUT, "option -mesh_inplane_size: must be in (0, 1) m (got %g)",
                        o->inplane_size);
  if (!(o->edge_size > 0 && o->edge_size <= o->inplane_size))
    return dm_error_set(DM_ERR_INPUT,
                        "option -mesh_edge_size: must be > 0 m and <= -mesh_inplane_size (got %g)",
                        o->edge_size);
  if (o->stack_elements < 1 || o->stack_elements > 16)
    return dm_error_set(DM_ERR_INPUT, "option -mesh_stack_elements: %d is outside 1..16",
                        o->stack_elements);
  const double A = o->imperfection_amplitude;
  if (!(A == A && fabs(A) < 1e-3))
    return dm_error_set(
        DM_ERR_INPUT, "option -imperfection_amplitude: must be a length below 1e-3 m (got %g)", A);
  if (o->imperfection_mode < 0 || o->imperfection_mode > 64)
    return dm_error_set(DM_ERR_INPUT, "option -imperfection_mode: %d is outside 0..64",
                        o->imperfection_mode);
  if (A != 0 && o->dimension != 3)
    return dm_error_set(DM_ERR_INPUT, "option -imperfection_amplitude: only with -dimension 3 (the "
                                      "axisymmetric mesh takes -imperfection)");
  if (A != 0 && o->imperfection_mode % 2 && !strcmp(o->symmetry, "quarter"))
    return dm_error_set(DM_ERR_INPUT,
                        "option -imperfection_mode %d: an odd mode is not symmetric about x = 0; "
                        "use -symmetry half or none",
                        o->imperfection_mode);
  /* the layered stack integrates a cell the field's jump crosses layer by
   * layer only when its faces are flat */
  if (A != 0 && dm_options_given("mesh_stack_layout") && strcmp(o->stack_layout, "conforming"))
    return dm_error_set(DM_ERR_INPUT,
                        "option -imperfection_amplitude: needs -mesh_stack_layout conforming (the "
                        "default with it), not %s",
                        o->stack_layout);
  return DM_OK;
}

double dm_meshopts_lift(const dm_meshopts *o, double R, double x, double y)
{
  if (!o || o->imperfection_amplitude == 0) return 0;
  const double r2 = (x * x + y * y) / (R * R);
  if (r2 >= 1) return 0;
  return o->imperfection_amplitude * 4 * r2 * (1 - r2) * cos(o->imperfection_mode * atan2(y, x));
}

dm_status dm_meshopts_check_dimension(const dm_meshopts *o)
{
  /* the axisymmetric mesh's options: a 3D run would silently ignore them */
  static const char *const only2d[] = {"mesh_radial_size",          "mesh_grading",
                                       "mesh_layer_elements",       "mesh_ring_elements",
                                       "mesh_ring_height_elements", "imperfection"};
  if (o->dimension != 3) return DM_OK;
  for (size_t k = 0; k < sizeof only2d / sizeof only2d[0]; k++)
    if (dm_options_given(only2d[k]))
      return dm_error_set(DM_ERR_INPUT,
                          "option -%s: only with -dimension 2 (the axisymmetric mesh); the 3D "
                          "mesh takes -mesh_inplane_size, -mesh_edge_size, -mesh_stack_elements",
                          only2d[k]);
  return DM_OK;
}

int dm_meshopts_quadrants(const dm_meshopts *o)
{
  return !strcmp(o->symmetry, "quarter") ? 1 : !strcmp(o->symmetry, "half") ? 2 : 4;
}

int dm_meshopts_prescribed(const dm_meshopts *o)
{
  if (!strcmp(o->electrostatics, "prescribed")) return 1;
  if (!strcmp(o->electrostatics, "coupled")) return 0;
  return o->dimension == 3;
}

int dm_meshopts_stacked(const dm_meshopts *o)
{
  return dm_meshopts_prescribed(o) &&
         (o->dimension == 3 || o->stack_auto || dm_options_given("mesh_stack_layout"));
}

static int cmp_d(const void *x, const void *y)
{
  const double p = *(const double *)x, q = *(const double *)y;
  return (p > q) - (p < q);
}

/* |field| per unit voltage of layer l at radius r (the ideal electrodes) */
static double layer_field(const dm_actuator *a, int l, double r, int zone)
{
  int lo = -1, hi = -1;
  for (int k = 0; k < a->n_electrodes; k++) {
    const dm_electrode *e = &a->electrodes[k];
    if (e->mask_zone ? e->mask_zone != zone : r > e->r_outer || r < e->r_inner) continue;
    if (e->interface == l) lo = e->channel;
    if (e->interface == l + 1) hi = e->channel;
  }
  return lo >= 0 && hi >= 0 ? fabs(a->channel_scale[hi] - a->channel_scale[lo]) : 0.0;
}

int dm_actuator_field_uniform(const dm_actuator *a)
{
  int ib = a->layers, it = 0; /* the active block: the interfaces carrying electrodes */
  for (int k = 0; k < a->n_electrodes; k++) {
    if (a->electrodes[k].interface < ib) ib = a->electrodes[k].interface;
    if (a->electrodes[k].interface > it) it = a->electrodes[k].interface;
  }
  if (a->masks) {
    /* polygon zones: each zone's layers */
    int uniform = 1;
    for (int z = 1; z <= dm_zonemask_count(a->masks) && uniform; z++) {
      const double g = layer_field(a, ib, 0, z);
      for (int l = ib + 1; l < it && uniform; l++)
        uniform = fabs(layer_field(a, l, 0, z) - g) <= 1e-12 * (1 + g);
    }
    return uniform;
  }
  /* the field is constant in r between the electrodes' edges: one radius
   * inside each interval between consecutive edges */
  double *rb = malloc(sizeof(double) * (2 * (size_t)a->n_electrodes + 2));
  if (!rb) return 0;
  int nr = 0, uniform = 1;
  rb[nr++] = 0, rb[nr++] = a->radius;
  for (int k = 0; k < a->n_electrodes; k++)
    rb[nr++] = a->electrodes[k].r_inner, rb[nr++] = a->electrodes[k].r_outer;
  qsort(rb, (size_t)nr, sizeof(double), cmp_d);
  for (int i = 0; i + 1 < nr && uniform; i++) {
    if (!(rb[i + 1] > rb[i])) continue;
    const double r = 0.5 * (rb[i] + rb[i + 1]);
    const double g = layer_field(a, ib, r, 0);
    for (int l = ib + 1; l < it && uniform; l++)
      uniform = fabs(layer_field(a, l, r, 0) - g) <= 1e-12 * (1 + g);
  }
  free(rb);
  return uniform;
}

dm_status dm_meshopts_choose_model(const dm_actuator *a, dm_meshopts *o)
{
  const int d3 = o->dimension == 3;
  const int stack_opts =
      dm_options_given("mesh_stack_layout") || dm_options_given("mesh_stack_elements");
  const int per_layer = !d3 && dm_options_given("mesh_layer_elements");
  if (a->masks) {
    /* polygon zones: the ideal-electrode field zone by zone at every
     * quadrature point; the mesh does not follow the polygons, so the
     * coupled potential has no electrode boundaries to hold */
    if (!d3 || !strcmp(o->electrostatics, "coupled"))
      return dm_error_set(DM_ERR_INPUT,
                          "option -electrodes_zone_masks: polygon electrode zones need "
                          "-dimension 3 with -electrostatics prescribed (got -dimension %d, "
                          "-electrostatics %s)",
                          o->dimension, o->electrostatics);
    snprintf(o->electrostatics, sizeof o->electrostatics, "prescribed");
    snprintf(o->model_reason, sizeof o->model_reason,
             "polygon electrode zones (-electrodes_zone_masks): the ideal field of each zone's "
             "electrodes at every quadrature point");
    return DM_OK;
  }
  if (!strcmp(o->electrostatics, "coupled") || !strcmp(o->electrostatics, "prescribed"))
    snprintf(o->model_reason, sizeof o->model_reason, "-electrostatics %.32s given",
             o->electrostatics);
  else if (!dm_actuator_field_uniform(a) && !stack_opts) {
    snprintf(o->electrostatics, sizeof o->electrostatics, "coupled");
    snprintf(o->model_reason, sizeof o->model_reason,
             "auto: the active layers' electrodes end at different radii (zones with "
             "different layer counts): the field changes between layers and fringes at "
             "each electrode end, so the potential is solved");
  } else {
    snprintf(o->electrostatics, sizeof o->electrostatics, "prescribed");
    snprintf(o->model_reason, sizeof o->model_reason, "%s",
             stack_opts && !dm_actuator_field_uniform(a)
                 ? "auto: stack options given (the active layers' fields differ: the "
                   "stack's cells are integrated layer by layer)"
                 : "auto: every active layer lies between electrodes ending at the same "
                   "radii, so its field is the ideal dV / t0 up to the block's edges");
  }
  if (!d3 && !strcmp(o->electrostatics, "prescribed") && !per_layer) {
    o->stack_auto = 1;
    if (!dm_options_given("mesh_stack_layout"))
      snprintf(o->stack_layout, sizeof o->stack_layout, "conforming");
  }
  return DM_OK;
}

void dm_meshopts_print_model(FILE *f, const dm_meshopts *o)
{
  if (!dm_meshopts_prescribed(o))
    fprintf(f, "electrostatics: coupled (potential unknown)");
  else if (dm_meshopts_stacked(o))
    fprintf(f,
            "electrostatics: prescribed (ideal electrodes), %s stack, %d elements through "
            "the active layers",
            o->stack_layout, o->stack_elements);
  else
    fprintf(f, "electrostatics: prescribed (ideal electrodes), %d element(s) per layer",
            o->layer_elements);
  fprintf(f, "\nmodel_reason: %s\n", o->model_reason[0] ? o->model_reason : "library default");
  if (o->solver_reason[0]) fprintf(f, "linear_solver: %s (%s)\n", o->solver, o->solver_reason);
}
