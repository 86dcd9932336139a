#include "demorph/actuator.h"

#include <math.h>
#include <string.h>

#define OFF(f) offsetof(dm_actuator, f)

static const dm_optspec actuator_specs[] = {
    {"actuator_radius", DM_OPT_REAL, OFF(radius), "15.5e-3", "m", NULL, "disk radius R"},
    {"actuator_electrode_radius", DM_OPT_REAL, OFF(electrode_radius), "15.0e-3", "m", NULL,
     "electrode radius (passive rim outside it)"},
    {"actuator_layers", DM_OPT_INT, OFF(layers), "12", "-", NULL, "total elastomer layers m"},
    {"actuator_active_layers", DM_OPT_INT, OFF(active_layers), "10", "-", NULL,
     "active layers n (n+1 interdigitated electrodes)"},
    {"actuator_passive_bottom", DM_OPT_INT, OFF(passive_bottom), "-1", "-", NULL,
     "passive layers below the active stack (-1: (m-n)/2, rest on top)"},
    {"actuator_layer_thickness", DM_OPT_REAL, OFF(layer_thickness), "61e-6", "m", NULL,
     "layer thickness t0"},
    {"elastomer_model", DM_OPT_STRING, OFF(elastomer.model), "neohookean", "-",
     "neohookean|gent|mooney-rivlin", "elastomer constitutive model"},
    {"elastomer_shear_modulus", DM_OPT_REAL, OFF(elastomer.shear_modulus), "327e3", "Pa", NULL,
     "elastomer shear modulus mu"},
    {"elastomer_bulk_ratio", DM_OPT_REAL, OFF(elastomer.bulk_ratio), "100", "-", NULL,
     "kappa / mu of the penalty kappa (J-1)^2"},
    {"elastomer_jlim", DM_OPT_REAL, OFF(elastomer.jlim), "5.7", "-", NULL,
     "Gent J_lim (model gent)"},
    {"elastomer_c2", DM_OPT_REAL, OFF(elastomer.c2), "0", "Pa", NULL,
     "Mooney-Rivlin c2 (model mooney-rivlin; c1 = mu/2 - c2)"},
    {"elastomer_permittivity", DM_OPT_REAL, OFF(elastomer.permittivity), "8", "-", NULL,
     "relative permittivity"},
    {"rings_count", DM_OPT_INT, OFF(rings_count), "15", "-", NULL,
     "equally spaced rings, ring k at k * electrode_radius / count"},
    {"rings_radii", DM_OPT_REALLIST, OFF(rings_radii), "", "m", NULL,
     "explicit ring centreline radii r1,r2,... (overrides rings_count)"},
    {"rings_width", DM_OPT_REAL, OFF(rings_width), "200e-6", "m", NULL, "ring base width"},
    {"rings_height", DM_OPT_REAL, OFF(rings_height), "50e-6", "m", NULL, "ring height"},
    {"rings_profile", DM_OPT_STRING, OFF(rings_profile), "segment", "-", "segment|rectangle",
     "ring cross-section"},
    {"rings_shear_modulus", DM_OPT_REAL, OFF(rings_shear_modulus), "136e6", "Pa", NULL,
     "ring material shear modulus (neo-Hookean)"},
    {"rings_bulk_ratio", DM_OPT_REAL, OFF(rings_bulk_ratio), "100", "-", NULL,
     "ring material kappa / mu"},
    {"rings_permittivity", DM_OPT_REAL, OFF(rings_permittivity), "8", "-", NULL,
     "ring material relative permittivity"},
    {"electrodes_zone_radii", DM_OPT_REALLIST, OFF(zone_radii), "", "m", NULL,
     "outer radii of annular electrode zones r1,...,rN (rN = electrode radius; empty: one zone)"},
    {"electrodes_zone_layers", DM_OPT_REALLIST, OFF(zone_layers), "", "-", NULL,
     "active layers per zone, 0..active_layers, centred in the active stack (empty: all)"},
    {"electrodes_zone_scale", DM_OPT_REALLIST, OFF(zone_scale), "", "-", NULL,
     "voltage of each zone as a fraction of the applied voltage, one channel per zone "
     "(empty: 1)"},
    {"electrodes_zone_masks", DM_OPT_STRING, OFF(zone_masks), "", "-", NULL,
     "3D: electrode zones as polygons, FILE.csv of zone,loop,x_m,y_m rows (even-odd interior of "
     "each zone's loops; zone i takes the i-th -electrodes_zone_layers/-electrodes_zone_scale; "
     "replaces -electrodes_zone_radii)"},
};

static const dm_optspec voltage_specs[] = {
    {"voltage_max", DM_OPT_REAL, OFF(voltage_max), "3000", "V", NULL, "end of the ramp 0..max"},
    {"voltage_steps", DM_OPT_INT, OFF(voltage_steps), "30", "-", NULL,
     "number of equal voltage steps"},
    {"voltage_report", DM_OPT_REALLIST, OFF(voltage_report), "1000,2000,3000", "V", NULL,
     "voltages whose full profile is written"},
};

const dm_optgroup dm_actuator_options = {"Actuator", actuator_specs,
                                         sizeof actuator_specs / sizeof actuator_specs[0]};
const dm_optgroup dm_voltage_options = {"Voltage program", voltage_specs,
                                        sizeof voltage_specs / sizeof voltage_specs[0]};

dm_params dm_material_params(const dm_material *m)
{
  dm_params p;
  p.mu = m->shear_modulus;
  p.kappa = m->bulk_ratio * m->shear_modulus;
  p.jlim = m->jlim;
  p.c2 = m->c2;
  p.eps = DM_EPS0 * m->permittivity;
  return p;
}

void dm_actuator_defaults(dm_actuator *a)
{
  memset(a, 0, sizeof *a);
  dm_options_defaults(&dm_actuator_options, a);
  dm_options_defaults(&dm_voltage_options, a);
  dm_actuator_build(a);
}

dm_status dm_actuator_from_options(dm_actuator *a)
{
  dm_status st;
  memset(a, 0, sizeof *a);
  if ((st = dm_options_read(&dm_actuator_options, a))) return st;
  if ((st = dm_options_read(&dm_voltage_options, a))) return st;
  /* the default report list follows the ramp: its values within
   * -voltage_max, and always the end; only a list the user gave is checked */
  if (!dm_options_given("voltage_report") && a->voltage_max >= 0) {
    dm_reallist *l = &a->voltage_report;
    int n = 0;
    for (int k = 0; k < l->n; k++)
      if (l->v[k] < a->voltage_max * (1 - 1e-12)) l->v[n++] = l->v[k];
    l->v[n++] = a->voltage_max;
    l->n = n;
  }
  if ((st = dm_actuator_build(a))) return st;
  return dm_actuator_validate(a);
}

static int bad_pos(double x)
{
  return !(x > 0.0) || !isfinite(x);
}

/* Checks that dm_actuator_build needs before it can lay out the stack. */
static dm_status check_counts(const dm_actuator *a)
{
  if (a->layers < 1 || a->layers > DM_MAX_LAYERS)
    return dm_error_set(DM_ERR_INPUT, "option -actuator_layers: %d is outside 1..%d", a->layers,
                        DM_MAX_LAYERS);
  if (a->active_layers < 1 || a->active_layers >= a->layers)
    return dm_error_set(DM_ERR_INPUT,
                        "option -actuator_active_layers: %d must be >= 1 and < "
                        "-actuator_layers (%d)",
                        a->active_layers, a->layers);
  if (a->passive_bottom < -1 || a->passive_bottom > a->layers - a->active_layers)
    return dm_error_set(DM_ERR_INPUT,
                        "option -actuator_passive_bottom: %d must be -1 (centred) or in 0..%d",
                        a->passive_bottom, a->layers - a->active_layers);
  if (a->rings_radii.n == 0 && (a->rings_count < 0 || a->rings_count > DM_MAX_STIFFENERS))
    return dm_error_set(DM_ERR_INPUT, "option -rings_count: %d is outside 0..%d", a->rings_count,
                        DM_MAX_STIFFENERS);
  return DM_OK;
}

/* Electrode zones: zone i (radii r_{i-1}..r_i) carries n_i active layers
 * centred in the active stack (no bending moment from an off-centre active
 * part); the interface's parity relative to the stack's bottom decides ground
 * (even) or high voltage (odd), so that an interface has one polarity over
 * every zone and the electrode of an interface covers exactly the zones that
 * need it. High-voltage electrodes of zone i are on channel 1 + i when zone
 * scales are given (one voltage per zone), else on channel 1. Adjacent
 * annuli of the same interface and channel merge into one electrode. */
static dm_status build_zones(dm_actuator *a, int pb)
{
  a->masks = NULL;
  if (a->zone_masks[0]) {
    if (a->zone_radii.n)
      return dm_error_set(DM_ERR_INPUT, "options -electrodes_zone_masks and "
                                        "-electrodes_zone_radii: give one zone layout");
    /* loops closed along the electrode's edge may cut a corner outside it
     * (a design grid's cell): points anywhere on the disk, the electrodes
     * clipped to the electrode radius */
    dm_status st = dm_zonemask_load(a->zone_masks, a->radius, &a->masks);
    if (st) return dm_error_prefix(st, "option -electrodes_zone_masks: ");
  }
  const int nz = a->masks ? dm_zonemask_count(a->masks) : a->zone_radii.n ? a->zone_radii.n : 1;
  const double tol = 1e-9 * a->radius;
  if (a->zone_layers.n && a->zone_layers.n != nz)
    return dm_error_set(DM_ERR_INPUT,
                        "option -electrodes_zone_layers: %d values for %d zones "
                        "(-electrodes_zone_radii)",
                        a->zone_layers.n, nz);
  if (a->zone_scale.n && a->zone_scale.n != nz)
    return dm_error_set(DM_ERR_INPUT,
                        "option -electrodes_zone_scale: %d values for %d zones "
                        "(-electrodes_zone_radii)",
                        a->zone_scale.n, nz);
  if (nz + 1 > DM_MAX_CHANNELS)
    return dm_error_set(DM_ERR_INPUT, "option -electrodes_zone_radii: at most %d zones",
                        DM_MAX_CHANNELS - 1);
  for (int i = 0; i < a->zone_radii.n; i++) {
    const double r0 = i ? a->zone_radii.v[i - 1] : 0.0, r1 = a->zone_radii.v[i];
    if (!(r1 > r0 + tol) || !isfinite(r1))
      return dm_error_set(DM_ERR_INPUT,
                          "option -electrodes_zone_radii: radii must increase from 0 (zone %d: "
                          "%g m after %g m)",
                          i + 1, r1, r0);
  }
  if (a->zone_radii.n && fabs(a->zone_radii.v[nz - 1] - a->electrode_radius) > tol)
    return dm_error_set(DM_ERR_INPUT,
                        "option -electrodes_zone_radii: the last radius (%g m) must equal "
                        "-actuator_electrode_radius (%g m)",
                        a->zone_radii.v[nz - 1], a->electrode_radius);
  for (int i = 0; i < a->zone_layers.n; i++) {
    const double n = a->zone_layers.v[i];
    if (!(n >= 0 && n <= a->active_layers) || n != floor(n))
      return dm_error_set(DM_ERR_INPUT,
                          "option -electrodes_zone_layers: zone %d has %g layers; allowed: an "
                          "integer 0..%d (-actuator_active_layers)",
                          i + 1, n, a->active_layers);
  }
  for (int i = 0; i < a->zone_scale.n; i++)
    if (!(a->zone_scale.v[i] >= 0) || !isfinite(a->zone_scale.v[i]))
      return dm_error_set(DM_ERR_INPUT,
                          "option -electrodes_zone_scale: zone %d: %g is not a fraction >= 0",
                          i + 1, a->zone_scale.v[i]);
  a->n_channels = a->zone_scale.n ? nz + 1 : 2;
  a->channel_scale[0] = 0.0;
  for (int c = 1; c < a->n_channels; c++)
    a->channel_scale[c] = a->zone_scale.n ? a->zone_scale.v[c - 1] : 1.0;
  a->n_electrodes = 0;
  const int n = a->active_layers;
  for (int k = 0; k <= n; k++)
    for (int i = 0; i < nz; i++) {
      const int ni = a->zone_layers.n ? (int)a->zone_layers.v[i] : n, off = (n - ni) / 2;
      if (!ni || k < off || k > off + ni) continue;
      double r0 = i ? a->zone_radii.v[i - 1] : 0.0,
             r1 = a->zone_radii.n ? a->zone_radii.v[i] : a->electrode_radius;
      const int ch = k % 2 ? (a->zone_scale.n ? 1 + i : 1) : 0;
      if (a->masks) {
        /* one electrode per zone and interface: the mask decides where */
        if (a->n_electrodes == DM_MAX_ELECTRODES)
          return dm_error_set(DM_ERR_INPUT,
                              "option -electrodes_zone_masks: more than %d "
                              "electrodes",
                              DM_MAX_ELECTRODES);
        dm_zonemask_bounds(a->masks, i + 1, &r0, &r1);
        r1 = fmin(r1, a->electrode_radius);
        a->electrodes[a->n_electrodes++] = (dm_electrode){pb + k, r0, r1, ch, i + 1};
        continue;
      }
      dm_electrode *last = a->n_electrodes ? &a->electrodes[a->n_electrodes - 1] : NULL;
      if (last && last->interface == pb + k && last->channel == ch &&
          fabs(last->r_outer - r0) < tol) {
        last->r_outer = r1;
        continue;
      }
      if (a->n_electrodes == DM_MAX_ELECTRODES)
        return dm_error_set(DM_ERR_INPUT, "option -electrodes_zone_radii: more than %d electrodes",
                            DM_MAX_ELECTRODES);
      a->electrodes[a->n_electrodes++] = (dm_electrode){pb + k, r0, r1, ch, 0};
    }
  return DM_OK;
}

dm_status dm_actuator_build(dm_actuator *a)
{
  dm_status st = check_counts(a);
  if (st) return st;
  const int pb = a->passive_bottom >= 0 ? a->passive_bottom : (a->layers - a->active_layers) / 2;
  if (a->zone_radii.n || a->zone_layers.n || a->zone_scale.n || a->zone_masks[0]) {
    if ((st = build_zones(a, pb))) return st;
  } else {
    /* n+1 interdigitated electrodes, the outermost ones on ground (channel 0) */
    a->n_electrodes = a->active_layers + 1;
    for (int k = 0; k < a->n_electrodes; k++) {
      a->electrodes[k].interface = pb + k;
      a->electrodes[k].r_inner = 0.0;
      a->electrodes[k].r_outer = a->electrode_radius;
      a->electrodes[k].channel = k % 2;
      a->electrodes[k].mask_zone = 0;
    }
    a->n_channels = 2;
    a->channel_scale[0] = 0.0;
    a->channel_scale[1] = 1.0;
  }

  a->stiffener_material = a->elastomer;
  strcpy(a->stiffener_material.model, "neohookean");
  a->stiffener_material.shear_modulus = a->rings_shear_modulus;
  a->stiffener_material.bulk_ratio = a->rings_bulk_ratio;
  a->stiffener_material.permittivity = a->rings_permittivity;

  const int explicit_radii = a->rings_radii.n > 0;
  a->n_stiffeners = explicit_radii ? a->rings_radii.n : a->rings_count;
  for (int k = 0; k < a->n_stiffeners; k++) {
    dm_stiffener *s = &a->stiffeners[k];
    s->kind = DM_STIFF_RING;
    s->cx = s->cy = 0.0;
    s->radius =
        explicit_radii ? a->rings_radii.v[k] : (k + 1) * a->electrode_radius / a->rings_count;
    s->width = a->rings_width;
    s->height = a->rings_height;
    s->profile = strcmp(a->rings_profile, "rectangle") ? DM_PROFILE_SEGMENT : DM_PROFILE_RECTANGLE;
    s->material = 1;
  }
  return DM_OK;
}

static dm_status check_material(const char *prefix, const dm_material *m)
{
  const dm_model *model = dm_model_find(m->model);
  if (!model)
    return dm_error_set(DM_ERR_INPUT, "option -%s_model: '%s' is not one of %s", prefix, m->model,
                        dm_model_names());
  if (bad_pos(m->shear_modulus))
    return dm_error_set(DM_ERR_INPUT, "option -%s_shear_modulus: must be > 0 Pa (got %g)", prefix,
                        m->shear_modulus);
  if (!(m->bulk_ratio >= 1.0) || !isfinite(m->bulk_ratio))
    return dm_error_set(DM_ERR_INPUT,
                        "option -%s_bulk_ratio: must be >= 1 (nearly incompressible; got %g)",
                        prefix, m->bulk_ratio);
  if (bad_pos(m->jlim))
    return dm_error_set(DM_ERR_INPUT, "option -%s_jlim: Gent J_lim must be > 0 (got %g)", prefix,
                        m->jlim);
  if (bad_pos(m->permittivity))
    return dm_error_set(DM_ERR_INPUT, "option -%s_permittivity: must be > 0 (got %g)", prefix,
                        m->permittivity);
  if (!strcmp(model->name, "mooney-rivlin") &&
      (!(m->c2 >= 0.0) || !(m->c2 < 0.5 * m->shear_modulus)))
    return dm_error_set(
        DM_ERR_INPUT, "option -%s_c2: Mooney-Rivlin c2 must be in [0, mu/2) = [0, %g) Pa (got %g)",
        prefix, 0.5 * m->shear_modulus, m->c2);
  const dm_params p = dm_material_params(m);
  dm_status st = dm_model_check(model, &p);
  return st ? dm_error_prefix(st, "%s material: ", prefix) : DM_OK;
}

dm_status dm_actuator_validate(const dm_actuator *a)
{
  dm_status st = check_counts(a);
  if (st) return st;
  if (bad_pos(a->radius))
    return dm_error_set(DM_ERR_INPUT, "option -actuator_radius: must be > 0 m (got %g)", a->radius);
  if (bad_pos(a->electrode_radius) || a->electrode_radius > a->radius)
    return dm_error_set(DM_ERR_INPUT,
                        "option -actuator_electrode_radius: must be > 0 and <= "
                        "-actuator_radius = %g m (got %g)",
                        a->radius, a->electrode_radius);
  if (bad_pos(a->layer_thickness))
    return dm_error_set(DM_ERR_INPUT, "option -actuator_layer_thickness: must be > 0 m (got %g)",
                        a->layer_thickness);
  if ((st = check_material("elastomer", &a->elastomer))) return st;
  if (a->n_stiffeners > 0) {
    if ((st = check_material("rings", &a->stiffener_material))) return st;
    if (bad_pos(a->rings_width))
      return dm_error_set(DM_ERR_INPUT, "option -rings_width: must be > 0 m (got %g)",
                          a->rings_width);
    if (bad_pos(a->rings_height))
      return dm_error_set(DM_ERR_INPUT, "option -rings_height: must be > 0 m (got %g)",
                          a->rings_height);
    if (!strcmp(a->rings_profile, "segment") && a->rings_height > 0.5 * a->rings_width)
      return dm_error_set(DM_ERR_INPUT,
                          "option -rings_height: a circular segment is at most half as high "
                          "as wide (%g m > %g m); use -rings_profile rectangle",
                          a->rings_height, 0.5 * a->rings_width);
  }
  const double tol = 1e-9 * a->radius;
  for (int k = 0; k < a->n_stiffeners; k++) {
    const dm_stiffener *s = &a->stiffeners[k];
    const char *opt = a->rings_radii.n ? "-rings_radii" : "-rings_count";
    if (!(s->radius - 0.5 * s->width > 0.0))
      return dm_error_set(DM_ERR_INPUT,
                          "option %s: ring %d at r = %g m covers the axis (half width %g m)", opt,
                          k + 1, s->radius, 0.5 * s->width);
    if (s->radius > a->electrode_radius + tol || s->radius + 0.5 * s->width > a->radius + tol)
      return dm_error_set(DM_ERR_INPUT,
                          "option %s: ring %d at r = %g m lies outside the electrode "
                          "(radius %g m) or the disk (radius %g m)",
                          opt, k + 1, s->radius, a->electrode_radius, a->radius);
    if (k > 0 && s->radius - a->stiffeners[k - 1].radius < s->width - tol)
      return dm_error_set(DM_ERR_INPUT,
                          "option %s: rings %d and %d overlap (centres %g m apart, "
                          "width %g m); radii must increase by at least the ring width",
                          opt, k, k + 1, s->radius - a->stiffeners[k - 1].radius, s->width);
  }
  if (!(a->voltage_max >= 0.0))
    return dm_error_set(DM_ERR_INPUT, "option -voltage_max: must be >= 0 V (got %g)",
                        a->voltage_max);
  if (a->voltage_steps < 1 || a->voltage_steps > 100000)
    return dm_error_set(DM_ERR_INPUT, "option -voltage_steps: %d is outside 1..100000",
                        a->voltage_steps);
  for (int k = 0; k < a->voltage_report.n; k++)
    if (!(a->voltage_report.v[k] >= 0.0) || a->voltage_report.v[k] > a->voltage_max)
      return dm_error_set(DM_ERR_INPUT,
                          "option -voltage_report: %g V is outside the ramp 0..%g V "
                          "(-voltage_max)",
                          a->voltage_report.v[k], a->voltage_max);
  return DM_OK;
}

int dm_actuator_active_count(const dm_actuator *a)
{
  int n = 0;
  if (a->zone_radii.n || a->zone_layers.n ||
      a->masks) { /* zones: the most active layers of a zone */
    if (!a->zone_layers.n) return a->active_layers;
    for (int i = 0; i < a->zone_layers.n; i++)
      n = n > (int)a->zone_layers.v[i] ? n : (int)a->zone_layers.v[i];
    return n;
  }
  for (int k = 1; k < a->n_electrodes; k++)
    if (a->electrodes[k].interface == a->electrodes[k - 1].interface + 1 &&
        a->channel_scale[a->electrodes[k].channel] !=
            a->channel_scale[a->electrodes[k - 1].channel])
      n++;
  return n;
}

void dm_actuator_print(FILE *out, const dm_actuator *a)
{
  fprintf(out, "actuator_radius_m: %g\nactuator_electrode_radius_m: %g\n", a->radius,
          a->electrode_radius);
  fprintf(out, "actuator_layers: %d\nactuator_active_layers: %d\nactuator_layer_thickness_m: %g\n",
          a->layers, a->active_layers, a->layer_thickness);
  fprintf(out, "electrodes: %d on interfaces %d..%d (ground/high voltage alternating)\n",
          a->n_electrodes, a->electrodes[0].interface,
          a->electrodes[a->n_electrodes - 1].interface);
  fprintf(out, "elastomer: %s mu=%g Pa bulk_ratio=%g jlim=%g c2=%g permittivity=%g\n",
          a->elastomer.model, a->elastomer.shear_modulus, a->elastomer.bulk_ratio,
          a->elastomer.jlim, a->elastomer.c2, a->elastomer.permittivity);
  fprintf(out, "rings: %d, %s %g x %g m, mu=%g Pa\n", a->n_stiffeners, a->rings_profile,
          a->rings_width, a->rings_height, a->rings_shear_modulus);
  fprintf(out, "voltage: 0..%g V in %d steps\n", a->voltage_max, a->voltage_steps);
}
