# fit-material stays in each model's admissible set (every fit.yaml loads in
# cone and simulate), flags active bounds, reads unit-suffixed stress and
# strain columns, refuses data without a real solution, and summarises every
# parameter's mean and std on the console.
source "$(dirname "$0")/lib.sh" "$@"
# curve KIND MU P FILE [HEADER]: noise-free uniaxial nominal stress (Pa) of
# gent (P = J_lim), neohookean, mooney-rivlin (P = c2)
curve() {
  awk -v kind="$1" -v mu="$2" -v P="$3" -v h="${5:-stretch,nominal_stress_Pa}" 'BEGIN {
    print h; sc = 1; if (h ~ /_kPa/) sc = 1e-3; if (h ~ /_MPa/) sc = 1e-6
    for (i = 0; i < 40; i++) {
      l = 1 + 1.5 * i / 39; g = l - 1 / (l * l)
      if (kind == "gent") s = mu * g / (1 - (l * l + 2 / l - 3) / P)
      else if (kind == "mr") s = 2 * g * (mu / 2 - P + P / l)
      else s = mu * g
      x = l; if (h ~ /^strain/) x = l - 1; if (h ~ /true/) s = s * l
      printf "%.12g,%.12g\n", x, s * sc } }' > "$4"
}
run() { "$BIN" fit-material "$@" > "$WORK/log" 2>&1; }
col() { sed -n "${2}p" "$1/fit.csv" | cut -d, -f"$3"; }
quick="-rings_count 3 -mesh_radial_size 1e-3 -voltage_max 300 -voltage_steps 1 -voltage_report 300 -plots 0"

# Mooney-Rivlin on Gent data: unconstrained c2 < 0; held at c2 = 0, where the
# fit is the neo-Hookean one, and the bound is said
curve gent 327e3 5.7 "$WORK/gent.csv"
run "$WORK/gent.csv" -fit_model mooney-rivlin -plots 0 -output_dir "$WORK/mr" || fail "MR on Gent data: exit $?"
[ "$(col "$WORK/mr" 2 11)" = c2_lower ] && pass || fail "bound column: $(sed -n 2p "$WORK/mr/fit.csv")"
expect_close mr_c2 "$(col "$WORK/mr" 2 7)" 0 0
[ -z "$(col "$WORK/mr" 2 8)" ] && pass || fail "c2 at a bound has a standard error"
grep -q "bound active: c2 at its lower bound 0" "$WORK/log" && pass || fail "bound not on the console"
run "$WORK/gent.csv" -fit_model neohookean -plots 0 -output_dir "$WORK/nh" || fail "neo-Hookean fit"
expect_close mr_mu_equals_nh "$(col "$WORK/mr" 2 3)" "$(col "$WORK/nh" 2 3)" 1e-3
awk -v s="$(col "$WORK/mr" 2 4)" 'BEGIN {exit !(s > 1e3)}' && pass || fail "mu standard error $(col "$WORK/mr" 2 4) (zero or tiny for a poor fit)"
"$BIN" cone -options_file "$WORK/mr/fit.yaml" -plots 0 -output_dir "$WORK/c_mr" > /dev/null 2>&1 && pass || fail "MR fit.yaml rejected by cone"
"$BIN" simulate -options_file "$WORK/mr/fit.yaml" $quick -output_dir "$WORK/s_mr" > "$WORK/s.log" 2>&1 && pass || fail "MR fit.yaml rejected by simulate: $(tail -2 "$WORK/s.log")"
expect_summary "$WORK/mr" fit-material fit.yaml
grep -q "^bound_active: c2_lower" "$WORK/mr/summary.txt" && pass || fail "summary.txt bound"
# Mooney-Rivlin data: recovered inside the set, no bound
curve mr 400e3 60e3 "$WORK/mr.csv"
run "$WORK/mr.csv" -fit_model mooney-rivlin -plots 0 -output_dir "$WORK/mr2" || fail "MR data"
expect_close mr_mu "$(col "$WORK/mr2" 2 3)" 400e3 1
expect_close mr_c2_free "$(col "$WORK/mr2" 2 7)" 60e3 1
[ -z "$(col "$WORK/mr2" 2 11)" ] && pass || fail "bound flagged on MR data"
# Gent on neo-Hookean data: J_lim at its upper bound, mu exact, loadable
curve nh 300e3 0 "$WORK/nh.csv"
run "$WORK/nh.csv" -fit_model gent -plots 0 -output_dir "$WORK/g" || fail "Gent on neo-Hookean data: exit $?"
[ "$(col "$WORK/g" 2 11)" = jlim_upper ] && pass || fail "J_lim bound: $(sed -n 2p "$WORK/g/fit.csv")"
expect_close gent_nh_mu "$(col "$WORK/g" 2 3)" 300e3 1
"$BIN" simulate -options_file "$WORK/g/fit.yaml" $quick -output_dir "$WORK/s_g" > /dev/null 2>&1 && pass || fail "Gent fit.yaml rejected by simulate"
"$BIN" cone -options_file "$WORK/g/fit.yaml" -plots 0 -output_dir "$WORK/c_g" > /dev/null 2>&1 && pass || fail "Gent fit.yaml rejected by cone"
# unit-suffixed stress and engineering strain columns give the same fit
for h in stretch,stress_kPa strain,nominal_stress_MPa strain,true_stress_kPa stretch,stress_MPa; do
  curve gent 327e3 5.7 "$WORK/u.csv" "$h"
  run "$WORK/u.csv" -plots 0 -output_dir "$WORK/u" || fail "columns $h: $(tail -1 "$WORK/log")"
  expect_close "mu_$h" "$(col "$WORK/u" 2 3)" 327e3 0.5
  expect_close "jlim_$h" "$(col "$WORK/u" 2 5)" 5.7 1e-5
done
# every parameter's mean and std on the console
curve gent 320e3 5.7 "$WORK/a.csv"; curve gent 334e3 5.8 "$WORK/b.csv"
run "$WORK/a.csv" "$WORK/gent.csv" "$WORK/b.csv" -plots 0 -output_dir "$WORK/m3" || fail "three files"
line=$(grep "^mean over 3 files:" "$WORK/log")
echo "$line" | grep -q "mu = 327000 Pa (std 7000)" && echo "$line" | grep -q "J_lim = 5.73333 (std 0.05774)" && pass || fail "console summary: $line"
# no real solution: no distinct stretches (exit 2), all-zero stress (exit 3)
printf 'stretch,nominal_stress_Pa\n1,0\n1,0\n1,0\n1,0\n1,0\n' > "$WORK/ones.csv"
expect_reject 2 "0 distinct stretch values other than 1" fit-material "$WORK/ones.csv"
{ echo stretch,nominal_stress_Pa; for i in 1 2 3 4 5 6 7 8 9 10; do echo 1.1,30000; done; } > "$WORK/same.csv"
expect_reject 2 "1 distinct stretch value other than 1" fit-material "$WORK/same.csv" -fit_model neohookean
printf 'stretch,nominal_stress_Pa\n1,0\n1.1,0\n1.2,0\n1.3,0\n' > "$WORK/zero.csv"
"$BIN" fit-material "$WORK/zero.csv" -fit_model neohookean -plots 0 -output_dir "$WORK/z" > "$WORK/z.log" 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "singular fit" "$WORK/z.log" && pass || fail "all-zero stress: exit $rc: $(cat "$WORK/z.log")"
[ ! -e "$WORK/z/fit.yaml" ] && ! grep -q ",0,\|,0$" <(sed -n 2p "$WORK/z/fit.csv") && pass || fail "singular fit wrote parameters: $(cat "$WORK/z/fit.csv")"
finish
