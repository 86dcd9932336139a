# Reliability of `simulate` (issue 13: mesh arrays, -mesh_radial_size, PETSc
# solver options): exit 2 naming the option, one line, nothing written.
# Label long: eight FE set-ups take minutes under ASan on a shared box.
source "$(dirname "$0")/../cli/lib.sh" "$@"
cd "$WORK" || exit 1
expect_reject 2 "mesh would need more than 20000 radial cells" simulate -mesh_radial_size 1e-7 -mesh_grading 1
# the 512-entry overflow case: grading 1 with 8 cells per ring builds (620 radial cells);
# a bogus factorisation package stops it at its first solve, before anything is written
i=$CHECKS
expect_reject 2 "pc_factor_mat_solver_type bogus" simulate -voltage_max 1000 -voltage_steps 1 \
  -voltage_report 1000 -rings_count 1 -mesh_grading 1 -mesh_ring_elements 8 -plots 0 \
  -actuator_layers 2 -actuator_active_layers 1 -pc_factor_mat_solver_type bogus
grep -q "^simulate: 620 radial cells" "$WORK/reject.$i/stdout" && pass || fail "grading-1 mesh: $(head -1 "$WORK/reject.$i/stdout")"
# -mesh_radial_size is honoured past the old cap of 1024 cells per gap
i=$CHECKS
expect_reject 2 "pc_factor_mat_solver_type bogus" simulate -rings_count 0 -actuator_layers 2 \
  -actuator_active_layers 1 -mesh_radial_size 1.2e-5 -plots 0 -pc_factor_mat_solver_type bogus
n=$(sed -n 's/^simulate: \([0-9]*\) radial cells.*/\1/p' "$WORK/reject.$i/stdout")
[ "${n:-0}" -ge 1292 ] && pass || fail "radial_size 1.2e-5: $n radial cells, want >= 1292"

# --- PETSc solver options: checked before the first solve, one line, exit 2
for o in "-pc_type bogus" "-snes_type bogus" "-snes_rtol abc" "-snes_rtoll 1e-3"; do
  i=$CHECKS
  expect_reject 2 "${o%% *}" simulate -rings_count 1 -plots 0 $o
  [ "$(wc -l < "$WORK/reject.$i/stderr")" -eq 1 ] && pass || fail "$o: more than one line: $(head -c 300 "$WORK/reject.$i/stderr")"
done

finish
