# demorph forcemap: the flat position reached by a voltage step from the
# previous voltage's flat state, the plate held flat (the default
# -forcemap_voltage_starts flat), against the descent through every position
# (-forcemap_voltage_starts none), coarse 5-ring actuator, 0 / 500 / 1000 V,
# plate 0..1.5 mm in 0.5 mm steps. Checks: the same forces everywhere (the
# flat states of both paths are one equilibrium), the flat position marked
# path = voltage at 1000 V and reached in fewer Newton iterations, the check
# counts in summary.txt, one branch per voltage.
source "$(dirname "$0")/../cli/lib.sh" "$@"
args="-rings_count 5 -mesh_radial_size 1e-3 -forcemap_voltage_max 1000 -forcemap_voltage_steps 2 -forcemap_displacement_max 1.5e-3 -forcemap_displacement_steps 3 -plots 0"
for m in flat none; do
  "$BIN" forcemap $args -forcemap_voltage_starts $m -output_dir "$WORK/$m" > "$WORK/$m.log" 2>&1 ||
    fail "forcemap ($m) exited $?: $(tail -3 "$WORK/$m.log")"
done
a="$WORK/flat/forcemap.csv" b="$WORK/none/forcemap.csv"
[ "$(tail -n +2 "$a" | cut -d, -f1,2,5 | md5sum)" = "$(tail -n +2 "$b" | cut -d, -f1,2,5 | md5sum)" ] && pass || fail "grids or converged flags differ"
awk -F, 'NR > 1 && $5 != 1 {bad = 1} END {exit bad}' "$a" && pass || fail "unconverged positions"
# the forces of the two paths: equal to the solver's tolerance (1e-4 of the force, 1e-6 N)
paste -d, "$a" "$b" | awk -F, 'NR > 1 {d = $3 - $16; if (d < 0) d = -d; if (d > 1e-4 * $16 + 1e-6) bad = 1; if (d > m) m = d}
  END {printf "max force difference %.3g N\n", m; exit bad}' && pass || fail "forces differ between the paths"
F() { awk -F, -v v="$2" -v x="$3" '$1 == v && $2 == x {print $'"$4"'}' "$1"; }
[ "$(F "$a" 1000 0 12)" = voltage ] && [ "$(F "$b" 1000 0 12)" = descent ] && pass || fail "path of the flat position: $(F "$a" 1000 0 12) / $(F "$b" 1000 0 12)"
[ "$(F "$a" 1000 0.5 12)" = descent ] && pass || fail "positions above flat descend"
awk -v x="$(F "$a" 1000 0 7)" -v y="$(F "$b" 1000 0 7)" 'BEGIN {exit !(x > 0 && x < y)}' && pass ||
  fail "flat position: $(F "$a" 1000 0 7) Newton iterations by the voltage step, $(F "$b" 1000 0 7) by the descent"
expect_close force_1000V_flat_N "$(F "$a" 1000 0 3)" "$(F "$b" 1000 0 3)" 2e-6
awk -F, 'NR > 1 && $13 != 0 {bad = 1} END {exit bad}' "$a" && pass || fail "a second branch on a map without a fold"
grep -q "^voltage_starts: 1 positions" "$WORK/flat/summary.txt" && pass || fail "summary: $(grep '^voltage_starts' "$WORK/flat/summary.txt")"
grep -q "^voltage_starts: 0 positions" "$WORK/none/summary.txt" && pass || fail "summary (none)"
expect_reject 2 "forcemap_voltage_starts" forcemap -forcemap_voltage_starts sometimes
finish
