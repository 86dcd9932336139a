# The free-rim anticone study (docs/validation.md, "The free-rim anticone"):
# the 16 ribs on both faces (examples/anticone_both.yaml), -support centre,
# quarter disk, 3 mm mesh, 2 elements through the stack, arclength to 3 kV,
# every bifurcation of the flat state located (-path_locate_modes 6) and
# switched onto on both sides (-continuation_switch all). About 6.5 min of
# CPU. Asserts the flat state's bifurcations and their waves (m = 2, 4, 6,
# 8, 6, 6), at most 10 factorisations per location, and the branches' end
# states at 3 kV: the two-fold saddle (m = 2) stable and the lowest, the
# four-fold one (m = 4) with one unstable mode above it, the rest unstable.
source "$(dirname "$0")/../cli/lib.sh" "$@"
out="$WORK/q"
"$BIN" simulate -options_file "$SRC/examples/paper.yaml" -dimension 3 -symmetry quarter \
  -stiffeners_file "$SRC/examples/anticone_both.yaml" -support centre -mesh_inplane_size 3e-3 \
  -mesh_edge_size 1e-3 -mesh_stack_elements 2 -voltage_max 3000 -voltage_steps 12 \
  -continuation arclength -continuation_switch all -path_locate_modes 6 \
  -arclength_target_iterations 6 -arclength_max_steps 100 -plots 0 -output_dir "$out" > "$out.log" 2>&1 ||
  fail "study: $(tail -3 "$out.log")"
s="$out/summary.txt"
# the flat state's bifurcations (path.csv: 2 voltage, 10 factorisations,
# 11 critical, 12 type, 16 branch) and the waves of their modes
crit=$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $2}' "$out/path.csv")
[ "$(echo "$crit" | wc -l)" = 6 ] && pass || fail "flat state: $(echo "$crit" | wc -l) bifurcations, want 6: $crit"
k=0
for want in 828.94:2 1521.28:4 2045.55:6 2492.95:8 2623.04:6 2731.01:6; do
  k=$((k + 1))
  v=$(echo "$crit" | sed -n ${k}p)
  expect_close "bifurcation${k}_V" "${v:-nan}" "${want%:*}" "$(awk -v v="${want%:*}" 'BEGIN {print 0.005 * v}')"
  m=$(sed -n '/^# critical_modes/,/^lowest/p' "$s" | awk -v k=$k '$1 == k && $2 == 0 && $4 == 8 {print $5}')
  [ "$m" = "${want#*:}" ] && pass || fail "mode $k: m = $m, want ${want#*:}"
done
[ "$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $12}' "$out/path.csv" | sort -u)" = bifurcation ] && pass || fail "a flat-state point is not a bifurcation"
awk -F, 'NR > 1 && $11 == 1 && $10 > 10 {bad = 1} END {exit bad}' "$out/path.csv" && pass || fail "a location took over 10 factorisations"
# the branches at 3 kV: id end_V max_V apex stable modes enthalpy from_V
br=$(sed -n '/^# branches/,/^# branch_waves/p' "$s")
waves=$(sed -n '/^# branch_waves/,/^# critical_modes/p' "$s")
[ "$(echo "$br" | awk '$1 >= 1 && $1 <= 12 && $2 == 3000' | wc -l)" = 12 ] && pass || fail "not all 12 branches reach 3 kV"
for b in 1 2; do
  echo "$br" | awk -v b=$b '$1 == b {exit !($5 == 1 && $6 == 0)}' && pass || fail "branch $b (m = 2) not stable"
  [ "$(echo "$waves" | awk -v b=$b '$1 == b && $2 == 8 {print $3}')" = 2 ] && pass || fail "branch $b not m = 2"
  expect_close "branch${b}_E_J" "$(echo "$br" | awk -v b=$b '$1 == b {print $7}')" -0.0434759 2e-6
done
expect_close saddle_cos2_r8_mm "$(echo "$waves" | awk '$1 == 1 && $2 == 8 {print $6}')" 2.610 0.1
expect_close saddle_cos2_r12_mm "$(echo "$waves" | awk '$1 == 1 && $2 == 12 {print $6}')" 3.999 0.15
for b in 3 4; do
  echo "$br" | awk -v b=$b '$1 == b {exit !($5 == 0 && $6 == 1)}' && pass || fail "branch $b (m = 4) not one unstable mode"
  [ "$(echo "$waves" | awk -v b=$b '$1 == b && $2 == 8 {print $3}')" = 4 ] && pass || fail "branch $b not m = 4"
  expect_close "branch${b}_E_J" "$(echo "$br" | awk -v b=$b '$1 == b {print $7}')" -0.0434391 2e-6
done
expect_close fourfold_cos4_r8_mm "$(echo "$waves" | awk '$1 == 3 && $2 == 8 {print $8}')" 0.929 0.05
# every other branch unstable, and higher than the saddle
echo "$br" | awk '$1 >= 5 && $1 <= 12 && ($5 != 0 || $7 < -0.0434759) {bad = 1} END {exit bad}' && pass || fail "a branch 5-12 is stable or below the saddle"
grep -q "^lowest_branch_at_last_voltage: 1 and 2 (equal enthalpy)" "$s" && pass || fail "the saddle is not the lowest state"
grep -q "^lowest_stable_branch_at_last_voltage: 1 " "$s" && pass || fail "the saddle is not the lowest stable state"
finish
