# Factorisations per voltage step (issue 12): the default continuation
# (quadratic predictor, modified Newton from the third iterate, LDL^T) on a
# coarse 5-ring actuator, 0-1.5 kV in 15 steps, against the solver before
# (LU, secant predictor, a factorisation every Newton iteration): the same
# apex at every requested voltage, at most 3 factorisations per step.
source "$(dirname "$0")/lib.sh" "$@"
common=(-options_file "$SRC/examples/paper.yaml" -rings_count 5 -mesh_radial_size 1e-3 -plots 0
  -voltage_max 1500 -voltage_steps 15 -voltage_report 1500)
"$BIN" simulate "${common[@]}" -output_dir "$WORK/new" > "$WORK/new.log" 2>&1 || fail "default: $(tail -3 "$WORK/new.log")"
"$BIN" simulate "${common[@]}" -pc_type lu -continuation_predictor secant -continuation_reuse_rate 0 \
  -output_dir "$WORK/ref" > "$WORK/ref.log" 2>&1 || fail "reference: $(tail -3 "$WORK/ref.log")"
per() { sed -n 's/^factorizations: [0-9]* (\([0-9.]*\) per accepted step)$/\1/p' "$1/summary.txt"; }
pn=$(per "$WORK/new") pr=$(per "$WORK/ref")
echo "factorisations per step: default $pn, reference $pr"
awk -v p="${pn:-9}" 'BEGIN {exit !(p <= 3.0)}' && pass || fail "default: ${pn:-?} factorisations per step, want <= 3"
awk -v p="${pn:-9}" -v r="${pr:-0}" 'BEGIN {exit !(r >= p + 1)}' && pass || fail "reference ${pr:-?} per step vs default ${pn:-?}"
# the apex at each of the 15 requested voltages: same to 1e-6 relative
# (both runs converge to the tolerances; the reference may add cut steps)
n=$(awk -F, 'FNR == 1 {next} NR == FNR {a[$1] = $2; next}
  ($1 % 100 == 0) && ($1 in a) {n++; d = $2 - a[$1]; if (d < 0) d = -d; if (d > 1e-6 * $2 + 1e-12) bad++}
  END {print bad ? -1 : n}' "$WORK/ref/apex.csv" "$WORK/new/apex.csv")
[ "$n" = 16 ] && pass || fail "apex at the requested voltages: $n of 16 agree to 1e-6"
expect_close apex_1500V "$(sed -n 's/^apex_mm: //p' "$WORK/new/summary.txt")" "$(sed -n 's/^apex_mm: //p' "$WORK/ref/summary.txt")" 1e-6
# the predictor and the reuse stay switchable; bad values are rejected
expect_reject 2 "continuation_predictor" simulate "${common[@]}" -continuation_predictor cubic
finish
