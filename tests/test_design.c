/* Inverse design: closed-form relations, zone layout, and the FE adjoint
 * gradient against central finite differences of the FE objective. */
#include "demorph/design.h"
#include "testing.h"

#include <petscsys.h>
#include <string.h>

/* neo-Hookean pure shear: E_hat^2 = 1 - l^-4 */
static void test_field_for_stretch(void)
{
  dm_actuator a;
  dm_actuator_defaults(&a);
  const dm_params p = dm_material_params(&a.elastomer);
  for (double l = 1.0; l < 1.6; l += 0.1) {
    double fv2;
    CHECK(dm_design_field_for_stretch(&a, l, &fv2) == DM_OK);
    const double e2 = p.eps * fv2 / (p.mu * a.layer_thickness * a.layer_thickness);
    CHECK_CLOSE(e2, 1 - pow(l, -4), 1e-10);
  }
  /* Gent stiffens: more field for the same stretch than neo-Hookean */
  strcpy(a.elastomer.model, "gent");
  double fg, fn;
  dm_design_field_for_stretch(&a, 1.3, &fg);
  strcpy(a.elastomer.model, "neohookean");
  dm_design_field_for_stretch(&a, 1.3, &fn);
  CHECK(fg > fn);
}

static void test_closed_form(void)
{
  dm_actuator a;
  dm_target t;
  dm_design d;
  dm_actuator_defaults(&a);
  memset(&d, 0, sizeof d);
  /* a cone over the electrode: every zone the same slope, the voltage of
   * the closed-form cone model for that apex */
  CHECK(dm_target_shape("cone", 4e-3, a.electrode_radius, a.radius, &t) == DM_OK);
  CHECK_CLOSE(dm_target_eval(&t, 0.0, NULL), 4e-3, 1e-12);
  d.vars = DM_DESIGN_VOLTAGES;
  CHECK(dm_design_zones(&a, 4, NULL, 0.5e-3, &d) == DM_OK);
  /* edges kept clear of the rings by a ring width */
  for (int i = 1; i < d.nz; i++)
    for (int k = 0; k < a.n_stiffeners; k++)
      CHECK(fabs(d.edge[i] - a.stiffeners[k].radius) >= a.rings_width * (1 - 1e-9));
  CHECK(dm_design_closed_form(&a, &t, 3000, &d) == DM_OK);
  const double s = 4e-3 / a.electrode_radius, l = sqrt(1 + s * s);
  const dm_params p = dm_material_params(&a.elastomer);
  const double V =
      a.layer_thickness * sqrt(p.mu / p.eps * (1 - pow(l, -4)) * a.layers / a.active_layers);
  for (int i = 0; i < d.nz; i++) CHECK_REL(d.volts[i], V, 2e-3);
  double r[101], z[101];
  dm_design_closed_form_profile(&a, &d, 101, r, z);
  CHECK_REL(z[0], 4e-3, 2e-3);
  /* out of reach: the cone model reaches 8.9 mm at 3 kV */
  dm_target_free(&t);
  dm_target_shape("cone", 12e-3, a.electrode_radius, a.radius, &t);
  CHECK(dm_design_closed_form(&a, &t, 3000, &d) == DM_ERR_INPUT);
  CHECK(strstr(dm_error_message(), "out of reach at r =") != NULL);
  CHECK(strstr(dm_error_message(), "8.647 mm") != NULL);
  /* layers: rounded active fractions */
  d.vars = DM_DESIGN_LAYERS;
  dm_target_free(&t);
  dm_target_shape("cone", 4e-3, a.electrode_radius, a.radius, &t);
  CHECK(dm_design_closed_form(&a, &t, 3000, &d) == DM_OK);
  const double n = a.layers * (1 - pow(l, -4)) * p.mu * pow(a.layer_thickness / 3000, 2) / p.eps;
  for (int i = 0; i < d.nz; i++) CHECK(d.layers[i] == (int)lround(n));
  /* zones narrower than the mesh */
  CHECK(dm_design_zones(&a, 40, NULL, 0.5e-3, &d) == DM_ERR_INPUT);
  dm_target_free(&t);
}

/* adjoint gradient = central FD of the FE objective */
static PetscErrorCode test_gradient(void)
{
  dm_actuator a;
  dm_meshopts mo;
  dm_target t;
  dm_design d;
  dm_design_fe fe;
  PetscFunctionBeginUser;
  dm_actuator_defaults(&a);
  /* small: 6 layers (4 active), 3 rings, 1.5 mm elements */
  a.layers = 6, a.active_layers = 4, a.rings_count = 3;
  dm_actuator_build(&a);
  dm_options_defaults(&dm_mesh_options, &mo);
  mo.radial_size = 1.5e-3;
  memset(&d, 0, sizeof d);
  d.vars = DM_DESIGN_VOLTAGES;
  dm_target_shape("cap", 3e-3, a.electrode_radius, a.radius, &t);
  CHECK(dm_design_zones(&a, 3, NULL, 3e-3, &d) == DM_OK);
  CHECK(dm_design_closed_form(&a, &t, 3000, &d) == DM_OK);
  CHECK(dm_design_apply(&d, &a) == DM_OK);
  /* the gradient is checked to 1e-5: tight Newton tolerances */
  PetscCall(PetscOptionsSetValue(NULL, "-snes_rtol", "1e-13"));
  PetscCall(PetscOptionsSetValue(NULL, "-snes_atol", "1e-13"));
  int chan[3] = {1, 2, 3};
  double p[3], g[3], J;
  PetscBool ok;
  for (int j = 0; j < 3; j++) p[j] = 0.9 * d.volts[j] + 50 * j;
  PetscCall(DemorphDesignFECreate(&a, &mo, &t, 3, chan, 6, &fe));
  PetscCall(DemorphDesignFESolve(&fe, p, &ok));
  CHECK(ok);
  PetscCall(DemorphDesignFEObjective(&fe, &J, g));
  CHECK(J > 0 && fe.rms > 0);
  for (int j = 0; j < 3; j++) {
    const double h = 2.0; /* V */
    double q[3] = {p[0], p[1], p[2]}, Jp, Jm;
    q[j] = p[j] + h;
    PetscCall(DemorphDesignFESolve(&fe, q, &ok));
    PetscCall(DemorphDesignFEObjective(&fe, &Jp, NULL));
    q[j] = p[j] - h;
    PetscCall(DemorphDesignFESolve(&fe, q, &ok));
    PetscCall(DemorphDesignFEObjective(&fe, &Jm, NULL));
    const double fd = (Jp - Jm) / (2 * h);
    printf("zone %d: adjoint %.10e  FD %.10e  rel %.2e\n", j + 1, g[j], fd,
           fabs(g[j] - fd) / fabs(fd));
    CHECK_REL(g[j], fd, 1e-5);
  }
  PetscCall(DemorphDesignFEDestroy(&fe));
  dm_target_free(&t);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  test_field_for_stretch();
  test_closed_form();
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(test_gradient());
  PetscCall(PetscFinalize());
  TEST_DONE();
}
