# demorph cone with the paper's defaults: files, headers and the numbers of
# PHYSICS.md section 2 (E_hat 0.6608, stretch 1.1542, apex 8.935 mm at 3 kV).
source "$(dirname "$0")/lib.sh" "$@"
out="$WORK/cone"
"$BIN" cone -output_dir "$out" > "$WORK/log" 2>&1 || fail "cone exited $?"
[ "$(head -1 "$out/apex.csv")" = "voltage_V,apex_mm,stretch,E_hat,radial_strain,hoop_strain,thickness_strain" ] && pass || fail "apex.csv header"
[ "$(wc -l < "$out/apex.csv")" -eq 32 ] && pass || fail "apex.csv rows"
last=$(tail -1 "$out/apex.csv")
expect_close voltage "$(echo "$last" | cut -d, -f1)" 3000 0
expect_close apex_mm "$(echo "$last" | cut -d, -f2)" 8.935 0.0005
expect_close stretch "$(echo "$last" | cut -d, -f3)" 1.1542 0.00005
expect_close E_hat "$(echo "$last" | cut -d, -f4)" 0.6608 0.00005
expect_close thickness_strain "$(echo "$last" | cut -d, -f7)" -0.1434 0.0005
# apex at 1 kV and 2 kV rows
expect_close apex_1kV "$(awk -F, '$1==1000 {print $2}' "$out/apex.csv")" 2.4594 0.0005
for v in 1000 2000 3000; do
  f="$out/profile_${v}V.csv"
  [ "$(head -1 "$f")" = "r_mm,z_mm" ] && pass || fail "$f header"
  [ "$(wc -l < "$f")" -eq 102 ] && pass || fail "$f rows"
done
expect_close profile_apex "$(sed -n 2p "$out/profile_3000V.csv" | cut -d, -f2)" 8.935 0.0005
expect_close profile_rim "$(tail -1 "$out/profile_3000V.csv" | cut -d, -f2)" 0 1e-9
expect_close profile_mid "$(awk -F, '$1==7.75 {print $2}' "$out/profile_3000V.csv")" 4.4674 0.0005
[ "$(head -1 "$out/forcemap.csv")" = "voltage_V,displacement_mm,force_N" ] && pass || fail "forcemap header"
[ "$(wc -l < "$out/forcemap.csv")" -eq $((51 * 101 + 1)) ] && pass || fail "forcemap rows"
# maximum force over the map: 0.552 N at 2.5 kV, 3.7 mm (not at zero displacement)
read -r fmax vmax dmax < <(awk -F, 'NR>1 && $3>m {m=$3; v=$1; d=$2} END {print m, v, d}' "$out/forcemap.csv")
expect_close fmax "$fmax" 0.5516 0.001
expect_close fmax_voltage "$vmax" 2500 0
expect_close fmax_displacement "$dmax" 3.7 0.11
for p in apex profiles forcemap; do
  head -c 8 "$out/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "$p.png is not a PNG"
done
grep -q "^status: complete" "$out/summary.txt" && pass || fail "summary status"
grep -q "^apex_mm: 8.93" "$out/summary.txt" && pass || fail "summary apex"
grep -q "wall_time_s" "$out/summary.txt" && pass || fail "summary wall time"
grep -c "^step " "$WORK/log" | grep -qx 31 && pass || fail "one progress line per step"
# Gent (J_lim = 5.7) stiffens: smaller apex at 3 kV, still no pull-in at 5 kV
"$BIN" cone -elastomer_model gent -voltage_max 5000 -voltage_steps 50 -voltage_report 5000 -plots 0 -output_dir "$WORK/gent" > /dev/null 2>&1 || fail "gent exited $?"
g3=$(awk -F, '$1==3000 {print $2}' "$WORK/gent/apex.csv")
expect_close gent_apex_3kV "$g3" 8.73 0.15
[ "$(wc -l < "$WORK/gent/apex.csv")" -eq 52 ] && pass || fail "gent rows"
# no temporary files left behind
[ -z "$(ls -A "$out" | grep '^\.')" ] && pass || fail "temporary files left"
finish
