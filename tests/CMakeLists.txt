# Unit tests in C; command-line tests through tests/cli/*.sh.
set(DEMORPH_TEST_ENV
  "OMPI_ALLOW_RUN_AS_ROOT=1" "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
  "OMPI_MCA_rmaps_base_oversubscribe=1"
  # a singleton MPI_Init without the orted daemon it would spawn: each CLI
  # call starts 3x faster (6 s against 18-21 s under ASan on the loaded box)
  "OMPI_MCA_ess_singleton_isolated=1"
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0"
  "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0:fast_unwind_on_malloc=0")

add_executable(test_models test_models.c)
target_link_libraries(test_models PRIVATE demorph_models PkgConfig::GSL)
add_test(NAME models COMMAND test_models)

foreach(t cone actuator fit scan fem_axisym fem_planestrain fem_locking fem_cook fem_snap design design3d design3d_grad path fem3d contact locate field)
  add_executable(test_${t} test_${t}.c)
  target_link_libraries(test_${t} PRIVATE demorph)
  add_test(NAME ${t} COMMAND test_${t})
endforeach()

# the plate contact with the reduced-space active-set solver too
add_test(NAME contact_rsls COMMAND test_contact -contact_snes_type vinewtonrsls)
# the LU kept across Newton iterations (FGMRES) against a fresh one at each:
# the same forces; and refactored inside FGMRES whenever one iteration is
# not enough
add_test(NAME contact_lu_reuse COMMAND test_contact -contact_ksp_type fgmres)
add_test(NAME contact_lu_refresh COMMAND test_contact -contact_ksp_type fgmres
  -contact_lu_refresh_iterations 1 -contact_lu_refresh_start 0)
# the same contact code on a coarse 3D quarter disk against the axisymmetric model
# (15 s of CPU, 96 s under ASan: label long)
add_test(NAME contact3d COMMAND test_contact -dimension 3 -symmetry quarter
  -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -mesh_stack_elements 1)
set_tests_properties(contact3d PROPERTIES LABELS long)
# the Abaqus user element against finite differences, rigid motions
add_executable(test_uel test_uel.c)
target_link_libraries(test_uel PRIVATE demorph_uel)
add_test(NAME uel COMMAND test_uel)
# the same checks linked against the object Abaqus gets (demorph_uel.o with
# libm only): it is self-contained
set_source_files_properties(${CMAKE_BINARY_DIR}/demorph_uel.o PROPERTIES EXTERNAL_OBJECT TRUE
  GENERATED TRUE)
add_executable(test_uel_object test_uel.c ${CMAKE_BINARY_DIR}/demorph_uel.o)
target_include_directories(test_uel_object PRIVATE ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(test_uel_object PRIVATE m)
add_dependencies(test_uel_object demorph_uel_object)
add_test(NAME uel_object COMMAND test_uel_object)
# seeded mutation fuzzing of the CSV, options-file/YAML and option readers
add_executable(test_fuzz_readers test_fuzz_readers.c ${CMAKE_SOURCE_DIR}/app/cli.c)
target_link_libraries(test_fuzz_readers PRIVATE demorph PkgConfig::YAML)
# the readers of app/ (cli.h) under test
target_include_directories(test_fuzz_readers PRIVATE ${CMAKE_SOURCE_DIR}/app)
add_test(NAME fuzz_readers COMMAND test_fuzz_readers)
add_executable(test_stiffeners test_stiffeners.c)
target_link_libraries(test_stiffeners PRIVATE demorph)
add_test(NAME stiffeners COMMAND test_stiffeners ${CMAKE_SOURCE_DIR})

file(GLOB CLI_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(script ${CLI_TESTS})
  get_filename_component(n ${script} NAME_WE)
  add_test(NAME cli_${n} COMMAND bash ${script} $<TARGET_FILE:demorph_cli> ${CMAKE_SOURCE_DIR})
endforeach()

# long runs (minutes): in `make check`, left out of `make check-asan`; a
# shell script in long/ run on the CLI binary and the source tree
function(demorph_long_test name script)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/long/${script}
    $<TARGET_FILE:demorph_cli> ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS long)
endfunction()
demorph_long_test(paper_regression test_paper.sh)
# the Abaqus deck + user element through the harness against simulate: the
# paper actuator at 1, 2, 3 kV (about 30 s of CPU), a coarse 3D quarter at
# 0.5 and 1 kV (about 2 min of CPU; 10 min of wall time on the loaded box)
demorph_long_test(abaqus_paper test_abaqus.sh)
demorph_long_test(abaqus_3d test_abaqus3d.sh)
demorph_long_test(reliability_fe test_reliability_fe.sh)
demorph_long_test(fe_checks test_fe_checks.sh)
# the paper's Fig. 6 designs in 3D, coarse (about a minute of CPU)
demorph_long_test(fig6_designs test_fig6.sh)
# demorph paper -paper_quality quick: every figure, the report checked, report.html in Chromium
demorph_long_test(paper_report test_paper_report.sh)
# the ring-free paper disk's bifurcation, dome branch and limit points (about a minute of CPU)
demorph_long_test(bifurcation_long test_bifurcation_long.sh)
# the free-rim anticone study: every branch of the flat sheet (6.5 min of CPU)
demorph_long_test(anticone_free test_anticone_free.sh)
# a slicer-sized G-code loop (1e5 segments) through the 3D solver (issue 27)
demorph_long_test(gcode_loop test_gcode_loop.sh)

set_tests_properties(fem_locking PROPERTIES LABELS long)
# 3D runs (a coarse quarter disk, twice on 2 ranks): minutes on a loaded box
set_tests_properties(cli_test_simulate3d PROPERTIES LABELS long)
# eight coarse 3D runs (rings as circles, arcs, toolpath, polygons; the oblique profile): 40 s
set_tests_properties(cli_test_ring_polygon PROPERTIES LABELS long)
# seven coarse 3D runs with polygon electrode zones and the free rim: 40 s on the loaded box
set_tests_properties(cli_test_zone_masks PROPERTIES LABELS long)
demorph_long_test(design_checks test_design_checks.sh)
# the adjoint gradient against FD on 2 ranks (owned-vertex sums, TAO on rank 0)
add_test(NAME design_mpi COMMAND mpiexec -n 2 $<TARGET_FILE:test_design>)
set_tests_properties(design_mpi PROPERTIES LABELS long)
# paper-actuator targets (two-slope cone with layers, flat top with voltages)
demorph_long_test(design_targets test_design_targets.sh)
# the breakdown field as a design constraint (about 10 s, minutes under ASan)
demorph_long_test(design_breakdown test_design_breakdown.sh)
# the 3D design's FE stage on a centred cap (refined to the acceptance),
# its design.yaml through simulate, the breakdown bounds (about a minute)
demorph_long_test(design3d_fe test_design3d_fe.sh)
# the FE-verified 3D designs of a saddle, a bump and dip, an off-centre cap (3 minutes alone, 9 on the loaded box)
demorph_long_test(design3d_targets test_design3d_targets.sh)
# several simulate runs each (about 40 s, minutes under ASan on a loaded box)
set_tests_properties(cli_test_sweep cli_test_fit_bounds PROPERTIES LABELS long)

# the plate past the first contact on a coarse actuator (minutes)
demorph_long_test(forcemap_map test_forcemap_map.sh)
# the coarse map at 0 / 750 / 1500 V down to the flat position (minutes)
demorph_long_test(forcemap_flat test_forcemap_flat.sh)
# the paper map at 1250 / 2500 V: the 2.5 kV fold and the branch from flat (minutes)
demorph_long_test(forcemap_fold test_forcemap_fold.sh)
# the paper map with the 2D default model against the coupled model's map:
# maxima, 2.5 kV branches, energy balance (about 80 s of CPU)
demorph_long_test(forcemap_paper test_forcemap_paper.sh)
# the flat position by a voltage step against the descent, coarse actuator (minutes)
demorph_long_test(forcemap_vstart test_forcemap_vstart.sh)
# -solver iterative along the coarse 3D quarter's 0-3 kV sweep against the
# direct solver (about 2 minutes of CPU)
demorph_long_test(iterative_sweep test_iterative_sweep.sh)
# the iterative apex against MUMPS's on the Fig. 6 oblique full disk (500 V)
demorph_long_test(iterative_fulldisk test_iterative_fulldisk.sh)
# MUMPS out of workspace on 2 ranks (the full disk, simple partitioner):
# reported as such after the relaxation is doubled (about a minute)
demorph_long_test(mumps_workspace test_mumps_workspace.sh)
get_property(all_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${all_tests} PROPERTIES ENVIRONMENT "${DEMORPH_TEST_ENV}" TIMEOUT 600)
# minutes of CPU: more time on a loaded machine
set_tests_properties(design_targets design_checks PROPERTIES TIMEOUT 1800)
set_tests_properties(abaqus_paper abaqus_3d PROPERTIES TIMEOUT 1800)
# a minute of CPU, but several minutes of wall time on a loaded 2-core box
set_tests_properties(fig6_designs PROPERTIES TIMEOUT 1800)
set_tests_properties(forcemap_map forcemap_flat forcemap_fold forcemap_vstart forcemap_paper
  PROPERTIES TIMEOUT 1800)
# 2 minutes of CPU, 6 of wall time on the loaded box
set_tests_properties(iterative_sweep PROPERTIES TIMEOUT 1800)
# 6.5 minutes of CPU, 16 of wall time on the loaded box
set_tests_properties(anticone_free PROPERTIES TIMEOUT 3000)

# a library user's program built against the installed demorph.pc (install
# into a temporary prefix, pkg-config, compile, run: the moved force-map and
# path functions; a few seconds); under the sanitizers the program is built
# with them too
set(DEMORPH_USER_CFLAGS "")
if(DEMORPH_SANITIZE)
  set(DEMORPH_USER_CFLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME library_user COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/library/test_library_user.sh
  ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CMAKE_C_COMPILER} "${DEMORPH_USER_CFLAGS}")
set_tests_properties(library_user PROPERTIES ENVIRONMENT "${DEMORPH_TEST_ENV}")
# the option reference in docs/ is the one the option tables print
add_test(NAME options_reference COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_options_reference.sh
  $<TARGET_FILE:demorph_cli> ${CMAKE_SOURCE_DIR})
