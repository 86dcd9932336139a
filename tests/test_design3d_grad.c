/* The 3D design's FE objective: its adjoint gradient in the zone voltages
 * against central finite differences of the objective (two polygon zones,
 * one of them not an annulus, on a coarse quarter disk with three rings,
 * the rim free; measured agreement 1e-7..4e-7), and the zone lookup of the
 * masks (inside the square, in the ring around it, beyond the electrode). */
#include "demorph/design3d.h"
#include "demorph/stiffeners.h"
#include "testing.h"

#include <petscsys.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static PetscErrorCode test_gradient(void)
{
  dm_actuator a;
  dm_meshopts mo;
  dm_design3d_fe f;
  PetscFunctionBeginUser;
  /* zone 1: the square |x|, |y| < 5 mm; zone 2: the rest of the electrode
   * (a circle with the square as a hole) */
  char path[] = "/tmp/demorph_masks_XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  FILE *m = fdopen(fd, "w");
  fprintf(m, "zone,loop,x_m,y_m\n1,1,-5e-3,-5e-3\n1,1,5e-3,-5e-3\n1,1,5e-3,5e-3\n1,1,-5e-3,5e-3\n");
  for (int k = 0; k < 720; k++)
    fprintf(m, "2,1,%.12e,%.12e\n", 15e-3 * cos(2 * M_PI * k / 720),
            15e-3 * sin(2 * M_PI * k / 720));
  fprintf(m, "2,2,-5e-3,-5e-3\n2,2,5e-3,-5e-3\n2,2,5e-3,5e-3\n2,2,-5e-3,5e-3\n");
  fclose(m);
  dm_actuator_defaults(&a);
  a.layers = 6, a.active_layers = 4, a.rings_count = 3, a.voltage_max = 3000;
  snprintf(a.zone_masks, sizeof a.zone_masks, "%s", path);
  a.zone_scale.n = 2, a.zone_scale.v[0] = 0.5, a.zone_scale.v[1] = 0.6;
  CHECK(dm_actuator_build(&a) == DM_OK);
  CHECK(a.masks && dm_zonemask_count(a.masks) == 2);
  CHECK(dm_zonemask_zone(a.masks, 1e-3, 1e-3) == 1 && dm_zonemask_zone(a.masks, 7e-3, 0) == 2 &&
        dm_zonemask_zone(a.masks, 6e-3, 6e-3) == 2 && dm_zonemask_zone(a.masks, 15.2e-3, 0) == 0);
  dm_options_defaults(&dm_mesh_options, &mo);
  dm_options_defaults(&dm_model3d_options, &mo);
  mo.dimension = 3, mo.inplane_size = 4e-3, mo.edge_size = 2e-3, mo.stack_elements = 1;
  snprintf(mo.symmetry, sizeof mo.symmetry, "quarter");
  snprintf(mo.support, sizeof mo.support, "centre");
  CHECK(dm_meshopts_choose_model(&a, &mo) == DM_OK);
  dm_pattern pat;
  int nseg = 0;
  dm_segment *seg = NULL;
  CHECK(dm_pattern_from_rings(&a, &pat) == DM_OK);
  CHECK(dm_pattern_segments(&pat, 1e-3, &nseg, &seg) == DM_OK);
  dm_pattern_free(&pat);
  /* target: a cap, 1 mm over 12 mm */
  dm_shape3d sh;
  memset(&sh, 0, sizeof sh);
  snprintf(sh.shape, sizeof sh.shape, "cap");
  sh.height = 1e-3, sh.width = 12e-3;
  dm_grid g;
  CHECK(dm_target3d_shape(&sh, a.radius, a.electrode_radius, 0.25, &g) == DM_OK);
  PetscCall(PetscOptionsSetValue(NULL, "-snes_rtol", "1e-13"));
  PetscCall(PetscOptionsSetValue(NULL, "-snes_atol", "1e-13"));
  PetscCall(DemorphDesign3DFECreate(&a, &mo, nseg, seg, &g, 1e-3, 2, 5, &f));
  free(seg);
  double p[2] = {1500, 1900}, gr[2], J;
  PetscBool ok;
  PetscCall(DemorphDesignFESolve(&f.fe, p, &ok));
  CHECK(ok);
  PetscCall(DemorphDesign3DFEObjective(&f, &J, gr));
  CHECK(J > 0 && f.rms > 0 && f.npts > 20);
  for (int j = 0; j < 2; j++) {
    const double h = 2.0; /* V */
    double q[2] = {p[0], p[1]}, Jp, Jm;
    q[j] = p[j] + h;
    PetscCall(DemorphDesignFESolve(&f.fe, q, &ok));
    PetscCall(DemorphDesign3DFEObjective(&f, &Jp, NULL));
    q[j] = p[j] - h;
    PetscCall(DemorphDesignFESolve(&f.fe, q, &ok));
    PetscCall(DemorphDesign3DFEObjective(&f, &Jm, NULL));
    const double fdv = (Jp - Jm) / (2 * h);
    printf("zone %d: adjoint %.10e  FD %.10e  rel %.2e\n", j + 1, gr[j], fdv,
           fabs(gr[j] - fdv) / fabs(fdv));
    CHECK(fabs(gr[j]) > 0);
    CHECK_REL(gr[j], fdv, 1e-4);
  }
  PetscCall(DemorphDesign3DFEDestroy(&f));
  dm_grid_free(&g);
  remove(path);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(test_gradient());
  dm_zonemask_release_all();
  PetscCall(PetscFinalize());
  TEST_DONE();
}
