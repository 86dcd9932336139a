# MUMPS running out of its workspace is reported as such, not as a sheet
# without equilibrium: on 2 ranks the full-disk oblique case with the simple
# partitioner (the O-grid's inner disk on one rank, the outer annulus on the
# other) usually makes MUMPS's LDL^T fail with INFOG(1) = -9 at every factorisation
# (docs/performance.md); the workspace relaxation is doubled after each
# failure (20 -> 40 -> 80 -> 160 %) and then the run stops with an error
# that names the MUMPS code and -mat_mumps_icntl_14 (before: exit 3, "no
# equilibrium ... electromechanical instability").
source "$(dirname "$0")/../cli/lib.sh" "$@"
args="-options_file $SRC/examples/paper.yaml -dimension 3 -stiffeners_file $SRC/examples/oblique.yaml -voltage_max 250 -voltage_steps 1 -voltage_report 250 -mesh_inplane_size 3e-3 -mesh_edge_size 1e-3 -plots 0"
mpiexec -n 2 "$BIN" simulate $args -petscpartitioner_type simple -info :ksp -output_dir "$WORK/s" > "$WORK/s.log" 2>&1
code=$?
# Whether MUMPS runs out of workspace there depends on its dynamic scheduling
# between the two ranks (CI saw a run where every factorisation fitted), so
# both outcomes are checked: either the failure is reported as a workspace
# failure after three doublings, or the run converges to the default
# partition's apex at 250 V (0.1013 mm); never an "instability".
if [ $code -eq 0 ]; then
  apex=$(sed -n 's/^V = *250.00 V .*apex = *\([0-9.]*\) mm.*/\1/p' "$WORK/s.log" | tail -1)
  awk -v a="$apex" 'BEGIN {exit !(a != "" && a > 0.1011 && a < 0.1015)}' && pass ||
    fail "simple partition converged but apex '$apex' mm is not 0.1013 mm"
else
  [ $code -ne 3 ] && pass || fail "simple partition exited $code: $(tail -3 "$WORK/s.log")"
  grep -aq "MUMPS workspace too small (INFOG(1) = -9) with -mat_mumps_icntl_14 160" "$WORK/s.log" && pass || fail "no MUMPS workspace message: $(grep -a error "$WORK/s.log" | head -2)"
  [ "$(grep -ac "workspace relaxation ICNTL(14)" "$WORK/s.log")" -eq 3 ] && pass || fail "relaxation doubled $(grep -ac "workspace relaxation ICNTL(14)" "$WORK/s.log") times, expected 3"
fi
! grep -aq "electromechanical instability" "$WORK/s.log" && pass || fail "reported as an instability"
finish
