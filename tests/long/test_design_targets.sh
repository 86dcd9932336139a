# demorph design on the paper actuator (15 rings, default mesh, 3 kV, 8
# zones): the two-slope cone with integer layers per zone and the flat top
# with a voltage per zone, FE-verified against the acceptance bounds (RMS
# error after refinement at most 4 % of the height with layers, 2 % with
# voltages; the refinement at least halves the FE error of the closed-form
# design) and pinned to the values of docs/validation.md. Minutes of CPU.
source "$(dirname "$0")/../cli/lib.sh" "$@"
rms() { awk -v s="$2" '$1 == s { print $3 }' "$1/summary.txt"; }
# two-slope cone, layers
# exit 0 required: the optimiser stops on its stagnation test
# (-design_tolerance: the RMS gains less than 0.01 % of the height per
# iteration) or on TAO's gradient tests, with the reason in summary.txt;
# before that test TAO ran into -design_max_it 30 (exit 3) while the design
# already met the acceptance bounds below
ok0() { [ "$1" -eq 0 ] && grep -q "^optimiser: TAO CONVERGED" "$2/summary.txt"; }
"$BIN" design -electrostatics coupled -target_profile "$SRC/examples/design_two_slope.csv" -design_zones 8 \
  -design_variables layers -output_dir "$WORK/ts" > "$WORK/ts.log" 2>&1
rc=$?
ok0 $rc "$WORK/ts" && pass || fail "two-slope layers exited $rc: $(tail -3 "$WORK/ts.log")"
f2=$(rms "$WORK/ts" fe_of_closed_form); f4=$(rms "$WORK/ts" fe_final)
awk -v b="$f4" 'BEGIN { exit !(b > 0 && b <= 4) }' && pass || fail "two-slope layers: final RMS $f4 % > 4 %"
awk -v a="$f2" -v b="$f4" 'BEGIN { exit !(b <= 0.5 * a) }' && pass || fail "two-slope layers: refinement $f2 -> $f4 % does not halve"
# 1.8251 -> 1.2229: with the stagnation test the relaxed stage (3a, a
# voltage per zone) stops earlier; its voltages round to other layer counts,
# from which the +-1 layer search reaches a better integer design (exit 0
# now, where TAO's iteration limit gave exit 3)
expect_close two_slope_layers_final_pct "$f4" 1.2229 0.1
expect_close two_slope_layers_fe_closed_form_pct "$f2" 8.2080 0.1
# integer layers 0..10 per zone, the electrodes following them
awk -F, 'NR > 1 && ($4 != int($4) || $4 < 0 || $4 > 10) { bad = 1 } END { exit bad || NR != 9 }' "$WORK/ts/design.csv" && pass || fail "two-slope layers: design.csv"
grep -q "electrodes_zone_layers: \[" "$WORK/ts/design.yaml" && pass || fail "design.yaml lacks the zone layers"
# flat top, voltages
"$BIN" design -electrostatics coupled -target_profile "$SRC/examples/design_flat_top.csv" -design_zones 8 -plots 0 \
  -output_dir "$WORK/ft" > "$WORK/ft.log" 2>&1
rc=$?
ok0 $rc "$WORK/ft" && pass || fail "flat-top voltages exited $rc: $(tail -3 "$WORK/ft.log")"
g2=$(rms "$WORK/ft" fe_of_closed_form); g4=$(rms "$WORK/ft" fe_final)
awk -v b="$g4" 'BEGIN { exit !(b > 0 && b <= 2) }' && pass || fail "flat-top voltages: final RMS $g4 % > 2 %"
awk -v a="$g2" -v b="$g4" 'BEGIN { exit !(b <= 0.5 * a) }' && pass || fail "flat-top voltages: refinement $g2 -> $g4 % does not halve"
# 1.52 -> 1.57: the stagnation test stops at iteration 19 instead of the
# iteration limit 30 (1.5703 % there; the 11 iterations after it gained 0.04 %)
expect_close flat_top_voltages_final_pct "$g4" 1.57 0.05
finish
