cmake_minimum_required(VERSION 3.18)
project(demorph VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(DEMORPH_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(DEMORPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc>=3.18)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
find_package(MPI REQUIRED COMPONENTS C)

add_compile_definitions(DEMORPH_VERSION="${PROJECT_VERSION}")

# Pure-C constitutive kernels: no PETSc, shared by every solver and the fits.
add_library(demorph_models STATIC
  src/models/model.c src/models/neohookean.c src/models/gent.c
  src/models/mooney_rivlin.c src/models/dielectric_ideal.c src/util/error.c)
target_include_directories(demorph_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
set_target_properties(demorph_models PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(demorph_models PUBLIC m)

# The Abaqus user element: pure C on the models (no PETSc), in the library
# for the run-inp harness and as one relocatable object for Abaqus's
# `user=` (share/demorph/abaqus/demorph_uel.o, docs/abaqus.md)
add_library(demorph_uel STATIC src/abaqus/uel.c)
target_link_libraries(demorph_uel PUBLIC demorph_models)
set_target_properties(demorph_uel PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(demorph_uel_obj OBJECT src/abaqus/uel.c
  src/models/model.c src/models/neohookean.c src/models/gent.c
  src/models/mooney_rivlin.c src/models/dielectric_ideal.c src/util/error.c)
target_include_directories(demorph_uel_obj PRIVATE ${CMAKE_SOURCE_DIR}/include)
set_target_properties(demorph_uel_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/demorph_uel.o
  COMMAND ${CMAKE_LINKER} -r -o ${CMAKE_BINARY_DIR}/demorph_uel.o $<TARGET_OBJECTS:demorph_uel_obj>
  DEPENDS demorph_uel_obj $<TARGET_OBJECTS:demorph_uel_obj> COMMAND_EXPAND_LISTS VERBATIM)
add_custom_target(demorph_uel_object ALL DEPENDS ${CMAKE_BINARY_DIR}/demorph_uel.o)

# the fused element loop is the solver's hot loop: -O3 vectorises its
# runtime-length node loops (-O2's cheap cost model does not)
set_source_files_properties(src/fem/assemble.c PROPERTIES COMPILE_OPTIONS "-O3")
add_library(demorph SHARED
  src/util/options.c src/util/csv.c src/util/blas.c
  src/fit/nlls.c src/fit/material.c src/fit/permittivity.c
  src/scan/heightmap.c src/scan/curvature.c src/scan/shapefit.c src/scan/register.c src/scan/contour.c src/scan/waves.c
  src/mesh/meshopts.c src/mesh/stack.c src/mesh/axisym_mesh.c src/mesh/disk3d_mesh.c src/fem/fields.c src/fem/kernels_axisym.c src/fem/assemble.c
  src/solve/continuation.c src/solve/arclength.c src/solve/bifurcation.c src/solve/problem.c
  src/solve/solver_setup.c src/solve/apex_curve.c src/solve/forcemap.c
  src/solve/path_log.c
  src/solve/contact.c
  src/geometry/actuator.c src/geometry/pattern_builder.c src/geometry/stiffeners.c src/geometry/stiffeners_yaml.c
  src/geometry/gcode.c src/geometry/pattern_write.c src/geometry/zonemask.c
  src/analytic/cone.c
  src/design/target.c src/design/closed_form.c src/design/fe.c src/design/design3d.c src/design/fe3d.c
  src/design/breakdown.c
  src/post/output.c src/post/plot.c src/post/vtu.c src/post/summary.c
  src/post/sample.c src/post/sim_vtu.c src/post/field.c
  src/abaqus/export.c src/abaqus/inp.c src/abaqus/harness.c)
target_link_libraries(demorph PUBLIC demorph_uel demorph_models PkgConfig::PETSC PkgConfig::GSL MPI::MPI_C
  PRIVATE PkgConfig::PLPLOT PkgConfig::YAML PkgConfig::ZLIB)
target_include_directories(demorph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
set_target_properties(demorph PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

add_executable(demorph_cli app/main.c app/cli.c app/cmd_cone.c app/cmd_fit_material.c
  app/cmd_fit_permittivity.c app/cmd_curvature.c app/cmd_compare.c
  app/cmd_simulate.c app/cmd_forcemap.c app/cmd_design.c app/cmd_design3d.c app/cmd_sweep.c app/compare.c
  app/cmd_export_abaqus.c app/cmd_run_inp.c app/cmd_paper.c)
# demorph paper: the Fig. 6 stiffener patterns (-paper_patterns_dir default)
set_source_files_properties(app/cmd_paper.c PROPERTIES COMPILE_DEFINITIONS
  DEMORPH_EXAMPLES_DIR="${CMAKE_SOURCE_DIR}/examples")
set_target_properties(demorph_cli PROPERTIES OUTPUT_NAME demorph
  INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
target_link_libraries(demorph_cli PRIVATE demorph PkgConfig::YAML)

install(TARGETS demorph demorph_models demorph_cli
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_BINARY_DIR}/demorph_uel.o scripts/abaqus/README
  DESTINATION ${CMAKE_INSTALL_DATADIR}/demorph/abaqus)
install(DIRECTORY include/demorph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# demorph.pc finds the prefix from its own place (${pcfiledir}), so that an
# installation moved or made with `cmake --install --prefix` still works
file(RELATIVE_PATH DEMORPH_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig"
  "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" DEMORPH_PC_TO_PREFIX "${DEMORPH_PC_TO_PREFIX}")
configure_file(scripts/demorph.pc.in demorph.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/demorph.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
