# demorph forcemap past the first contact: coarse 5-ring actuator at 1500 V,
# the plate lowered from above the free apex (2.46 mm) to 1.9 mm in 0.1 mm
# steps (the contact turns from the axis into a ring that moves outwards).
# Checks over the map: every position converged, F = 0 above the apex,
# F >= 0 and growing as the plate lowers, the energy balance
# Pi(h_lo) - Pi(h_hi) = int F dh (trapezoid) within 2 % on every interval
# in contact, a regression value, the per-voltage lowest position reached.
source "$(dirname "$0")/../cli/lib.sh" "$@"
d="$WORK/map"
"$BIN" forcemap -electrostatics coupled -rings_count 5 -mesh_radial_size 1e-3 -forcemap_voltage_max 1500 \
  -forcemap_voltage_steps 1 -forcemap_displacement_min 1.9e-3 -forcemap_displacement_max 2.5e-3 \
  -forcemap_displacement_steps 6 -plots 0 -output_dir "$d" > "$d.log" 2>&1 ||
  fail "forcemap exited $?: $(tail -3 "$d.log")"
awk -F, 'NR > 1 && $1 == 1500 && $5 != 1 {bad = 1} END {exit bad}' "$d/forcemap.csv" && pass ||
  fail "unconverged positions: $(grep -c ',0,' "$d/forcemap.csv")"
[ "$(grep -c '^  plate ' "$d.log")" -eq 6 ] && pass || fail "one progress line per plate position"
expect_close force_above_apex "$(awk -F, '$1 == 1500 && $2 == 2.5 {print $3}' "$d/forcemap.csv")" 0 0
# F grows as the plate lowers (rows come in increasing displacement)
awk -F, 'NR > 1 && $1 == 1500 {if (n++ && $3 > prev + 1e-12) bad = 1; if ($3 < 0) bad = 1; prev = $3}
  END {exit bad || n != 7}' "$d/forcemap.csv" && pass || fail "F not decreasing with the plate position"
# energy balance on every interval whose upper end is in contact
awk -F, 'BEGIN {n = 0} NR > 1 && $1 == 1500 {h[n] = $2 * 1e-3; F[n] = $3; P[n] = $6; n++}
  END {for (k = 0; k + 1 < n; k++) if (F[k + 1] > 0) {
         dP = P[k] - P[k + 1]; tr = 0.5 * (F[k] + F[k + 1]) * (h[k + 1] - h[k]);
         printf "energy %.3g..%.3g mm: dPi %.6g J, trapezoid %.6g J\n", 1e3 * h[k], 1e3 * h[k + 1], dP, tr;
         if (!(dP - tr < 0.02 * tr && tr - dP < 0.02 * tr)) bad = 1; m++}
       exit bad || m < 4}' "$d/forcemap.csv" && pass || fail "energy balance over the map"
expect_close force_2mm "$(awk -F, '$1 == 1500 && $2 == 2 {print $3}' "$d/forcemap.csv")" 0.0147919 0.00015
awk '/^\[per voltage\]/ {s = 1; next} s && $1 == 1500 {exit !($5 == 1.9)}' "$d/summary.txt" && pass ||
  fail "lowest converged position: $(grep '^1500 ' "$d/summary.txt")"
grep -q "^status: complete" "$d/summary.txt" && pass || fail "summary status"
finish
