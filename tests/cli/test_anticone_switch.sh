# The free-rim anticone (examples/anticone_both.yaml, -support centre), the
# cheap variant of the study of docs/validation.md ("The free-rim anticone",
# about 20 s): quarter disk, 4 mm mesh, one element through the stack, to
# 1.2 kV. The flat sheet's first bifurcation is a two-fold (m = 2) mode near
# 820 V, located in at most 10 factorisations; both switched branches are
# the stable two-fold saddle (cos 2 theta, crests on +x or +y: one state
# turned by 90 degrees, equal enthalpy), lower in enthalpy than the flat
# state, and the path's next bifurcation (m = 4, about 1.5 kV) is not reached.
source "$(dirname "$0")/lib.sh" "$@"
common=(-options_file "$SRC/examples/paper.yaml" -dimension 3 -symmetry quarter
  -stiffeners_file "$SRC/examples/anticone_both.yaml" -support centre -mesh_inplane_size 4e-3
  -mesh_edge_size 2e-3 -mesh_stack_elements 1 -voltage_steps 4 -continuation arclength -plots 0
  -arclength_target_iterations 6 -voltage_report 1200)
out="$WORK/q"
"$BIN" simulate "${common[@]}" -voltage_max 1200 -continuation_switch all -path_locate_modes 4 \
  -output_dir "$out" > "$out.log" 2>&1 || fail "quarter: $(tail -3 "$out.log")"
s="$out/summary.txt"
# path.csv: 2 voltage, 4 stable, 8 unstable_modes, 10 factorisations,
# 11 critical, 12 its type, 16 branch
expect_close first_bifurcation_V "$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $2; exit}' "$out/path.csv")" 820.3 4
[ "$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {n++} END {print n + 0}' "$out/path.csv")" = 1 ] && pass || fail "not exactly one bifurcation below 1.2 kV"
[ "$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $12; exit}' "$out/path.csv")" = bifurcation ] && pass || fail "not classified bifurcation"
awk -F, 'NR > 1 && $11 == 1 && $10 > 10 {bad = 1} END {exit bad}' "$out/path.csv" && pass || fail "a location took over 10 factorisations"
# the mode: m = 2 on both circles
[ "$(awk '$1 == 1 && $2 == 0 && $4 == 8 {print $5}' <(sed -n '/^# critical_modes/,/^lowest/p' "$s"))" = 2 ] && pass || fail "mode 1 is not m = 2"
# branches 1, 2: stable at 1.2 kV, m = 2 on r = 8 mm, turned by 90 degrees
waves=$(sed -n '/^# branch_waves/,/^# critical_modes/p' "$s")
for b in 1 2; do
  awk -v b=$b '$1 == b && NF == 8 && $5 == 1 && $6 == 0 && $2 == 1200 {ok = 1} END {exit !ok}' <(sed -n '/^# branches/,/^# branch_waves/p' "$s") && pass || fail "branch $b not stable at 1.2 kV"
  [ "$(echo "$waves" | awk -v b=$b '$1 == b && $2 == 8 {print $3}')" = 2 ] && pass || fail "branch $b not m = 2"
done
# cos 2 theta on r = 8 mm (0.531 mm: a slope amplitude of 0.066, the
# saddle just past its onset); the other waves below 1 % of it
expect_close branch1_cos2_r8_mm "$(echo "$waves" | awk '$1 == 1 && $2 == 8 {print $6}')" 0.531 0.02
awk '$1 == 1 && $2 == 8 {m = 0; for (k = 5; k <= 12; k++) if (k != 6 && $k > m) m = $k; exit !(m < 0.01 * $6)}' <<< "$waves" && pass || fail "branch 1 carries other waves than m = 2"
# the two sides: crests on +x and on +y (the same saddle turned by 90 deg)
c1=$(echo "$waves" | awk '$1 == 1 && $2 == 8 {print $13}') c2=$(echo "$waves" | awk '$1 == 2 && $2 == 8 {print $13}')
expect_close crest_sum_deg "$(awk -v a="$c1" -v b="$c2" 'BEGIN {print a + b}')" 90 1
expect_close crest_gap_deg "$(awk -v a="$c1" -v b="$c2" 'BEGIN {d = a - b; print d < 0 ? -d : d}')" 90 1
grep -q "^lowest_branch_at_last_voltage: 1 and 2 (equal enthalpy)" "$s" && pass || fail "the saddle is not the lowest state"
# each switched branch's end state as a height map (the saddle: z changes
# sign around the circle, crest on +x or +y)
for b in 1 2; do
  awk -F, 'NR > 1 {if ($3 > hi) hi = $3; if ($3 < lo) lo = $3; n++} END {exit !(n > 100 && hi > 0.2 && lo < -0.2)}' "$out/branch${b}_heightmap_1200V.csv" && pass || fail "branch $b height map missing or not a saddle"
done
grep -q "^lowest_stable_branch_at_last_voltage: 1 " "$s" && pass || fail "no lowest stable branch"
# the new options' bad values
expect_reject 2 "path_locate_modes" simulate "${common[@]}" -path_locate_modes -1
expect_reject 2 "arclength_target_iterations" simulate "${common[@]}" -arclength_target_iterations 0
expect_reject 2 "continuation_switch" simulate "${common[@]}" -continuation_switch every
finish
