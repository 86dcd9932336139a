# fit-permittivity: progress lines with elapsed time, a note pointing to
# -fit_backend fe when the cone's residuals are systematic (and none for
# noise), heights with the wrong sign refused.
source "$(dirname "$0")/lib.sh" "$@"
# flat-then-rising like the FE model (apex ~ V^2), which the cone cannot follow
awk 'BEGIN {print "voltage_V,apex_mm"; for (i = 0; i <= 30; i++) {V = 100 * i; printf "%g,%.6g\n", V, 8.2 * (V / 3000)^2}}' > "$WORK/fe_like.csv"
"$BIN" fit-permittivity "$WORK/fe_like.csv" -plots 0 -output_dir "$WORK/a" > "$WORK/a.log" 2>&1 || fail "fit exited $?"
grep -q "^note: the residuals are systematic.*-fit_backend fe" "$WORK/a.log" && pass || fail "no note: $(cat "$WORK/a.log")"
grep -q "^residuals: systematic" "$WORK/a/permittivity.txt" && pass || fail "permittivity.txt residuals"
expect_close sign_runs "$(awk '/^residual_sign_runs:/ {print $2}' "$WORK/a/permittivity.txt")" 2 0
[ "$(grep -c '^fit-permittivity: .*  [0-9.]* s$' "$WORK/a.log")" -ge 2 ] && pass || fail "progress lines with elapsed time"
expect_summary "$WORK/a" fit-permittivity permittivity.txt
grep -q "^residuals: systematic" "$WORK/a/summary.txt" && pass || fail "summary.txt residuals"
# the cone's own curve plus noise of +-25 um: residuals random, no note
"$BIN" cone -plots 0 -output_dir "$WORK/cone" > /dev/null 2>&1
awk -F, 'BEGIN {srand(3); print "voltage_V,apex_mm"} NR > 2 {printf "%s,%.6g\n", $1, $2 + 0.05 * (rand() - 0.5)}' "$WORK/cone/apex.csv" > "$WORK/noisy.csv"
"$BIN" fit-permittivity "$WORK/noisy.csv" -plots 0 -output_dir "$WORK/b" > "$WORK/b.log" 2>&1 || fail "noisy fit exited $?"
! grep -q "^note:" "$WORK/b.log" && grep -q "^residuals: random" "$WORK/b/permittivity.txt" && pass || fail "noise flagged as systematic"
expect_close noisy_eps "$(awk '/^permittivity:/ {print $2}' "$WORK/b/permittivity.txt")" 8 0.03
# heights measured downwards: refused with the sign rule
awk -F, 'NR == 1 {print; next} {printf "%s,%s\n", $1, -$2}' "$WORK/fe_like.csv" > "$WORK/neg.csv"
expect_reject 2 "heights are positive in the direction the sheet bends" fit-permittivity "$WORK/neg.csv"
finish
