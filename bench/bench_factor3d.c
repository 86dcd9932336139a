/* One MUMPS LU factorisation of a thin 3D plate: Q2 hexahedra, three
 * displacement components (the
 * sparsity of a 3D actuator tangent without its physics: every element
 * matrix is the same symmetric positive definite coupling of all its dofs,
 * assembled by closure, so the set-up costs nothing next to the LU).
 * MUMPS spends this in dense BLAS-3 on its frontal matrices, so this is the
 * number that tells an optimised BLAS from the reference one. The plate is a
 * quarter of the paper's disk in plan (15.5 x 15.5 mm, 0.732 mm thick, in
 * units of one 61 um layer); its size is -dm_plex_box_faces nx,ny,nz. Best of
 * -bench_repeat factorisations. */
#include <petscdmplex.h>
#include <petscksp.h>

static PetscErrorCode zero(PetscInt dim, PetscReal time, const PetscReal x[], PetscInt Nc,
                           PetscScalar *u, void *ctx)
{
  for (PetscInt c = 0; c < Nc; c++) u[c] = 0.0;
  return 0;
}

int main(int argc, char **argv)
{
  DM dm;
  PetscFE fe;
  DMLabel label;
  Mat J;
  Vec u;
  KSP ksp;
  PC pc;
  PetscInt repeat = 3, id = 6, n;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-bench_repeat", &repeat, NULL));
  /* defaults: the 83k-unknown plate of docs/performance.md */
  PetscCall(PetscOptionsSetValue(NULL, "-bench_dm_plex_dim", "3"));
  PetscCall(PetscOptionsSetValue(NULL, "-bench_dm_plex_simplex", "0"));
  PetscCall(PetscOptionsSetValue(NULL, "-bench_dm_plex_box_upper", "254,254,12"));
  PetscBool set;
  PetscCall(PetscOptionsHasName(NULL, NULL, "-dm_plex_box_faces", &set));
  char faces[64] = "37,37,2";
  if (set) PetscCall(PetscOptionsGetString(NULL, NULL, "-dm_plex_box_faces", faces, 64, NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-bench_dm_plex_box_faces", faces));
  PetscCall(PetscOptionsSetValue(NULL, "-bench_u_petscspace_degree", "2"));

  PetscCall(DMCreate(PETSC_COMM_WORLD, &dm));
  PetscCall(DMSetType(dm, DMPLEX));
  PetscCall(PetscObjectSetOptionsPrefix((PetscObject)dm, "bench_"));
  PetscCall(DMSetFromOptions(dm));
  PetscCall(PetscFECreateDefault(PETSC_COMM_WORLD, 3, 3, PETSC_FALSE, "bench_u_", -1, &fe));
  PetscCall(DMSetField(dm, 0, NULL, (PetscObject)fe));
  PetscCall(DMCreateDS(dm));
  PetscCall(DMGetLabel(dm, "Face Sets", &label)); /* 6: the face x = 0 (clamped) */
  PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, "wall", label, 1, &id, 0, 0, NULL,
                          (void (*)(void))zero, NULL, NULL, NULL));
  PetscCall(DMCreateGlobalVector(dm, &u));
  PetscCall(VecGetSize(u, &n));
  PetscCall(DMCreateMatrix(dm, &J));
  double t0 = MPI_Wtime();
  {
    PetscInt cs, ce, nb = 0;
    PetscScalar *Ke;
    PetscSection sec;
    PetscCall(DMGetLocalSection(dm, &sec));
    PetscCall(DMPlexGetHeightStratum(dm, 0, &cs, &ce));
    PetscCall(DMPlexVecGetClosure(dm, sec, u, cs, &nb, NULL)); /* closure size */
    PetscCall(PetscMalloc1(nb * nb, &Ke));
    for (PetscInt i = 0; i < nb; i++)
      for (PetscInt j = 0; j < nb; j++) Ke[i * nb + j] = (i == j) ? 2.0 * nb : -1.0;
    for (PetscInt c = cs; c < ce; c++)
      PetscCall(DMPlexMatSetClosure(dm, sec, NULL, J, c, Ke, ADD_VALUES));
    PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
    PetscCall(PetscFree(Ke));
  }
  const double tasm = MPI_Wtime() - t0;

  PetscCall(KSPCreate(PETSC_COMM_WORLD, &ksp));
  PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCLU));
  PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  PetscCall(KSPSetFromOptions(ksp));
  double best = 1e30;
  for (PetscInt k = 0; k < repeat; k++) {
    PetscCall(KSPSetOperators(ksp, J, J)); /* new numerical factorisation */
    t0 = MPI_Wtime();
    PetscCall(KSPSetUp(ksp));
    best = PetscMin(best, MPI_Wtime() - t0);
    PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY)); /* mark J changed */
    PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "3D plate, Q2 hexahedra, %d unknowns: assembly %.2f s, MUMPS LU "
                        "factorisation %.2f s (best of %d)\n",
                        (int)n, tasm, best, (int)repeat));
  PetscCall(KSPDestroy(&ksp));
  PetscCall(MatDestroy(&J));
  PetscCall(VecDestroy(&u));
  PetscCall(PetscFEDestroy(&fe));
  PetscCall(DMDestroy(&dm));
  PetscCall(PetscFinalize());
  return 0;
}
