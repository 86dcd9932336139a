# Measured data on the figures: -compare_apex and -compare_profile with the
# RMS difference in summary.txt (zero against the model's own curve, the
# offset against a shifted copy), bad files refused; summary.txt sections.
source "$(dirname "$0")/lib.sh" "$@"
"$BIN" cone -plots 0 -output_dir "$WORK/ref" > /dev/null 2>&1 || fail "cone"
awk -F, 'NR == 1 {print "voltage_V,apex_mm"; next} {printf "%s,%.10g\n", $1, $2 + 0.1}' "$WORK/ref/apex.csv" > "$WORK/apex_up.csv"
awk -F, 'NR == 1 {print; next} {printf "%s,%.10g\n", $1, $2 - 0.05}' "$WORK/ref/profile_2000V.csv" > "$WORK/prof_down.csv"
"$BIN" cone -compare_apex "$WORK/ref/apex.csv" -compare_profile "$WORK/ref/profile_3000V.csv" -output_dir "$WORK/same" > "$WORK/same.log" 2>&1 || fail "cone with compare: $(tail -2 "$WORK/same.log")"
key() { awk -v k="$2:" '$1 == k {print $2}' "$1/summary.txt"; }
expect_close rms_apex_self "$(key "$WORK/same" compare_apex_rms_mm)" 0 1e-9
expect_close rms_profile_self "$(key "$WORK/same" compare_profile_rms_mm)" 0 1e-9
expect_close profile_voltage "$(key "$WORK/same" compare_profile_voltage_V)" 3000 0
"$BIN" cone -compare_apex "$WORK/apex_up.csv" -compare_profile "$WORK/prof_down.csv" -compare_profile_voltage 2000 -plots 0 -output_dir "$WORK/off" > /dev/null 2>&1 || fail "cone with shifted data"
expect_close rms_apex_offset "$(key "$WORK/off" compare_apex_rms_mm)" 0.1 1e-6
expect_close rms_profile_offset "$(key "$WORK/off" compare_profile_rms_mm)" 0.05 1e-6
grep -q "^compare_apex_points: 31 of 31" "$WORK/off/summary.txt" && pass || fail "apex points"
for p in apex profiles; do
  head -c 8 "$WORK/same/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "$p.png"
done
# one layout for every summary.txt
expect_summary "$WORK/same" cone profiles.png
# bad input
printf 'voltage_V,height\n0,0\n' > "$WORK/badcols.csv"
expect_reject 2 "option -compare_apex: .*needs columns voltage_V and apex_mm" cone -compare_apex "$WORK/badcols.csv"
expect_reject 2 "option -compare_profile: .*cannot read" cone -compare_profile "$WORK/missing.csv"
expect_reject 2 "compare_profile_voltage: 1500 V is not one of" cone -compare_profile "$WORK/prof_down.csv" -compare_profile_voltage 1500
finish
