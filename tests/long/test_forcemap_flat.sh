# demorph forcemap down to the flat position: coarse 5-ring actuator at 0,
# 750 and 1500 V, plate 0..2.5 mm in 0.25 mm steps (free apex 0.80 and
# 2.46 mm). Checks over the map: every position converged down to flat,
# F >= 0, F = 0 above the free apex and F extrapolated to the free apex ~ 0,
# no jump between neighbouring positions above the flat one, F grows with
# the voltage at every position, the energy balance
# Pi(h_lo) - Pi(h_hi) = int F dh (trapezoid) on every interval in contact
# above the flat position, regression values.
source "$(dirname "$0")/../cli/lib.sh" "$@"
d="$WORK/map"
"$BIN" forcemap -electrostatics coupled -rings_count 5 -mesh_radial_size 1e-3 -forcemap_voltage_max 1500 \
  -forcemap_voltage_steps 2 -forcemap_displacement_max 2.5e-3 -forcemap_displacement_steps 10 \
  -plots 0 -output_dir "$d" > "$d.log" 2>&1 || fail "forcemap exited $?: $(tail -3 "$d.log")"
csv="$d/forcemap.csv"
[ "$(awk -F, 'NR > 1' "$csv" | wc -l)" -eq 33 ] && pass || fail "33 rows"
awk -F, 'NR > 1 && $5 != 1 {bad = 1} END {exit bad}' "$csv" && pass ||
  fail "unconverged positions: $(awk -F, 'NR > 1 && $5 != 1' "$csv" | tr '\n' ' ')"
awk '/^\[per voltage\]/ {s = 1; next} s && ($1 == 750 || $1 == 1500) {n++; if ($5 != 0) bad = 1}
  END {exit bad || n != 2}' "$d/summary.txt" && pass ||
  fail "lowest converged position not flat: $(sed -n '/^\[per voltage\]/,$p' "$d/summary.txt")"
awk -F, 'NR > 1 && !($3 >= 0) {bad = 1} NR > 1 && $2 >= $8 && $3 != 0 {bad = 1} END {exit bad}' "$csv" &&
  pass || fail "F < 0 somewhere or F != 0 above the free apex"
for v in 750 1500; do
  # F at the two positions closest below the free apex, extrapolated
  # linearly to it: the force vanishes where the plate just touches
  awk -F, -v v="$v" 'NR > 1 && $1 == v {h[n] = $2; F[n] = $3; a = $8; n++; if ($3 > m) m = $3}
    END {for (k = n - 1; k >= 0; k--) if (h[k] < a) break;
         e = F[k] + (F[k] - F[k - 1]) / (h[k] - h[k - 1]) * (a - h[k]);
         printf "%s V: F at the free apex %.3g mm extrapolated %.3g N (max %.4g N)\n", v, a, e, m;
         exit !(e < 0.02 * m && e > -0.02 * m)}' "$csv" && pass || fail "$v V: F(free apex) != 0"
  # continuity along the plate: no jump above 35 % of the maximum between
  # neighbours (the flat position itself is a boundary layer: the last
  # microns press the rim region flat against its support)
  awk -F, -v v="$v" 'NR > 1 && $1 == v {h[n] = $2; F[n] = $3; n++; if ($3 > m) m = $3}
    END {for (k = 1; k + 1 < n; k++) if (h[k] > 0 && (F[k] - F[k + 1] > 0.35 * m || F[k + 1] - F[k] > 0.35 * m)) bad = 1;
         exit bad}' "$csv" && pass || fail "$v V: jump in F along the plate"
  # energy: the force from the enthalpy differences within 2 % of the
  # maximum force on every interval in contact above flat
  awk -F, -v v="$v" 'NR > 1 && $1 == v {h[n] = $2 * 1e-3; F[n] = $3; P[n] = $6; n++; if ($3 > m) m = $3}
    END {for (k = 1; k + 1 < n; k++) if (F[k + 1] > 0) {
           dP = P[k] - P[k + 1]; tr = 0.5 * (F[k] + F[k + 1]) * (h[k + 1] - h[k]);
           e = (dP - tr) / (h[k + 1] - h[k]);
           printf "%s V, %.2f..%.2f mm: dPi %.6g J, trapezoid %.6g J\n", v, 1e3 * h[k], 1e3 * h[k + 1], dP, tr;
           if (!(e < 0.02 * m && e > -0.02 * m)) bad = 1; c++}
         exit bad || c < 2}' "$csv" && pass || fail "$v V: energy balance"
done
# F grows with the voltage at every plate position
awk -F, 'NR > 1 {F[$1, $2] = $3; d[$2] = 1} END {for (x in d) if (F[1500, x] < F[750, x] || F[750, x] < F[0, x]) bad = 1; exit bad}' "$csv" &&
  pass || fail "F not growing with the voltage"
expect_close force_1500V_1mm "$(awk -F, '$1 == 1500 && $2 == 1 {print $3}' "$csv")" 0.03286 0.00033
expect_close force_1500V_flat "$(awk -F, '$1 == 1500 && $2 == 0 {print $3}' "$csv")" 0.05443 0.0011
expect_close force_750V_flat "$(awk -F, '$1 == 750 && $2 == 0 {print $3}' "$csv")" 0.01194 0.00024
grep -q "^status: complete" "$d/summary.txt" && pass || fail "summary status"
finish
