/* Actuator description: derived stack and rings, and every validation rule
 * (each must reject with DM_ERR_INPUT and name its option). */
#include "demorph/actuator.h"
#include "testing.h"

#include <string.h>

static void expect_reject(dm_actuator *a, const char *opt)
{
  dm_status st = dm_actuator_build(a);
  if (!st) st = dm_actuator_validate(a);
  CHECK(st == DM_ERR_INPUT);
  if (!strstr(dm_error_message(), opt)) {
    fprintf(stderr, "message '%s' does not name %s\n", dm_error_message(), opt);
    CHECK(!"message names the option");
  }
  dm_actuator_defaults(a);
}

int main(void)
{
  dm_actuator a;
  dm_actuator_defaults(&a);
  CHECK(dm_actuator_validate(&a) == DM_OK);
  CHECK(a.n_electrodes == 11);
  CHECK(a.electrodes[0].interface == 1 && a.electrodes[10].interface == 11);
  CHECK(a.electrodes[0].channel == 0 && a.electrodes[1].channel == 1 &&
        a.electrodes[10].channel == 0);
  CHECK(dm_actuator_active_count(&a) == 10);
  CHECK(a.n_stiffeners == 15);
  CHECK_CLOSE(a.stiffeners[0].radius, 1e-3, 1e-15);
  CHECK_CLOSE(a.stiffeners[14].radius, 15e-3, 1e-15);
  CHECK_CLOSE(a.stiffener_material.shear_modulus, 136e6, 0);
  const dm_params p = dm_material_params(&a.elastomer);
  CHECK_CLOSE(p.kappa, 327e5, 1e-6);
  CHECK_CLOSE(p.eps, 8 * 8.8541878128e-12, 1e-24);
  CHECK(a.voltage_report.n == 3 && a.voltage_report.v[2] == 3000);
  /* the paper's other ring sets are valid: 3, 5, 10 rings */
  const int sets[3] = {3, 5, 10};
  for (int i = 0; i < 3; i++) {
    a.rings_count = sets[i];
    CHECK(dm_actuator_build(&a) == DM_OK && dm_actuator_validate(&a) == DM_OK);
    CHECK_CLOSE(a.stiffeners[0].radius, 15e-3 / sets[i], 1e-15);
  }
  dm_actuator_defaults(&a);

  a.radius = 0;
  expect_reject(&a, "-actuator_radius");
  a.radius = -1;
  expect_reject(&a, "-actuator_radius");
  a.electrode_radius = 16e-3;
  expect_reject(&a, "-actuator_electrode_radius");
  a.layer_thickness = 0;
  expect_reject(&a, "-actuator_layer_thickness");
  a.active_layers = 12;
  expect_reject(&a, "-actuator_active_layers");
  a.active_layers = 0;
  expect_reject(&a, "-actuator_active_layers");
  a.layers = 0;
  expect_reject(&a, "-actuator_layers");
  a.passive_bottom = 3;
  expect_reject(&a, "-actuator_passive_bottom");
  a.elastomer.shear_modulus = 0;
  expect_reject(&a, "-elastomer_shear_modulus");
  a.elastomer.bulk_ratio = 0.5;
  expect_reject(&a, "-elastomer_bulk_ratio");
  a.elastomer.jlim = -2;
  expect_reject(&a, "-elastomer_jlim");
  a.elastomer.permittivity = 0;
  expect_reject(&a, "-elastomer_permittivity");
  strcpy(a.elastomer.model, "hooke");
  expect_reject(&a, "-elastomer_model");
  strcpy(a.elastomer.model, "mooney-rivlin");
  a.elastomer.c2 = 200e3;
  expect_reject(&a, "-elastomer_c2");
  a.rings_shear_modulus = -5;
  expect_reject(&a, "-rings_shear_modulus");
  a.rings_count = 100; /* 0.15 mm spacing < 0.2 mm width */
  expect_reject(&a, "overlap");
  a.rings_count = -1;
  expect_reject(&a, "-rings_count");
  a.rings_radii.n = 2, a.rings_radii.v[0] = 5e-3, a.rings_radii.v[1] = 15.2e-3;
  expect_reject(&a, "outside the electrode");
  a.rings_radii.n = 2, a.rings_radii.v[0] = 5e-3, a.rings_radii.v[1] = 5.1e-3;
  expect_reject(&a, "-rings_radii");
  a.rings_radii.n = 1, a.rings_radii.v[0] = 0.05e-3;
  expect_reject(&a, "covers the axis");
  a.rings_width = 0;
  expect_reject(&a, "-rings_width");
  a.rings_height = 150e-6;
  expect_reject(&a, "-rings_height");
  a.voltage_max = -1;
  expect_reject(&a, "-voltage_max");
  a.voltage_steps = 0;
  expect_reject(&a, "-voltage_steps");
  a.voltage_report.v[0] = 3500;
  expect_reject(&a, "-voltage_report");
  /* a rectangle may be taller than half its width; no rings needs no ring data */
  strcpy(a.rings_profile, "rectangle");
  a.rings_height = 150e-6;
  CHECK(dm_actuator_build(&a) == DM_OK && dm_actuator_validate(&a) == DM_OK);
  a.rings_count = 0, a.rings_width = 0;
  CHECK(dm_actuator_build(&a) == DM_OK && dm_actuator_validate(&a) == DM_OK);
  TEST_DONE();
}
