# The true field of a run and the breakdown margin (docs/breakdown.md): the
# columns and files, the warning and the summary lines when the field exceeds
# -elastomer_breakdown_field (exit 0), the prescribed model's identity
# |E| = V / (t_l lambda_3) in field_<V>V.csv, bad options.
source "$(dirname "$0")/lib.sh" "$@"
args="-rings_count 3 -mesh_radial_size 0.5e-3 -voltage_max 600 -voltage_steps 3 -voltage_report 600 -plots 0"
# coupled, a breakdown field the 600 V state exceeds (nominal 9.84 V/um)
"$BIN" simulate $args -electrostatics coupled -elastomer_breakdown_field 9.5e6 -output_dir "$WORK/c" > "$WORK/c.log" 2>&1 || fail "simulate exited $?: $(tail -3 "$WORK/c.log")"
grep -q "warning: breakdown field exceeded at 600 V (r = " "$WORK/c.log" && pass || fail "no warning: $(grep -i break "$WORK/c.log")"
grep -q "^breakdown: exceeded at 600 V, r = .* layer [0-9]* (|E| = " "$WORK/c/summary.txt" && pass || fail "summary breakdown line"
grep -q "^status: complete" "$WORK/c/summary.txt" && pass || fail "exceeding is a prediction, the run completes"
[ "$(head -1 "$WORK/c/apex.csv")" = "voltage_V,apex_mm,newton_iterations,cone_apex_mm,true_field_max_V_per_m,breakdown_margin" ] && pass || fail "apex.csv header: $(head -1 "$WORK/c/apex.csv")"
# the field grows with the voltage, about V / t0 (the layers thin by < 1 %; fringing near the edge)
awk -F, 'NR > 2 && $5 <= prev {bad = 1} NR > 1 {prev = $5} END {exit bad}' "$WORK/c/apex.csv" && pass || fail "field not increasing"
e600=$(tail -1 "$WORK/c/apex.csv" | cut -d, -f5)
awk -v e="$e600" 'BEGIN {n = 600 / 61e-6; exit !(e > n && e < 1.02 * n)}' && pass || fail "|E|max at 600 V = $e600 V/m"
m600=$(tail -1 "$WORK/c/apex.csv" | cut -d, -f6)
awk -v e="$e600" -v m="$m600" 'BEGIN {d = m - 9.5e6 / e; if (d < 0) d = -d; exit !(d < 1e-5)}' && pass || fail "margin $m600 against Eb / |E|max"
[ "$(head -1 "$WORK/c/field_600V.csv")" = "R_mm,Z_mm,r_mm,z_mm,layer,true_field_V_per_m,lambda_3,area_stretch,nominal_field_V_per_m,edge_distance_mm,breakdown_margin,true_field_cell_mean_V_per_m" ] && pass || fail "field csv header"
grep -q "true_field_V_per_m" "$WORK/c/field_600V.vtu" && grep -q "<VTKFile" "$WORK/c/field_600V.vtu" && pass || fail "field vtu"
grep -q "^true_field_peak_V_per_m: .*singular electrode edge" "$WORK/c/summary.txt" && pass || fail "edge peak flagged"
# the reported maximum is at least the edge exclusion from every edge; the peak is higher
awk -F, -v e="$e600" 'NR > 1 && $10 != "" && $10 >= 0.0305 && $6 > e * (1 + 1e-8) {bad = 1} END {exit bad}' "$WORK/c/field_600V.csv" && pass || fail "a row away from the edges above the maximum"
# a breakdown field above the largest field: not exceeded
"$BIN" simulate $args -elastomer_breakdown_field 20e6 -elastomer_breakdown_exponent 1 -electrostatics prescribed -output_dir "$WORK/p" > "$WORK/p.log" 2>&1 || fail "prescribed exited $?: $(tail -3 "$WORK/p.log")"
grep -q "^breakdown: not exceeded" "$WORK/p/summary.txt" && ! grep -q "warning: breakdown" "$WORK/p.log" && pass || fail "not exceeded"
# prescribed field: |E| lambda_3 = V / t_l in every active row (CSV rounding)
awk -F, 'NR > 1 && $9 > 0 {d = $6 * $7 / $9 - 1; if (d < 0) d = -d; if (d > m) m = d; n++} END {exit !(n > 100 && m < 1e-8)}' "$WORK/p/field_600V.csv" && pass || fail "prescribed |E| != V / (t_l lambda_3)"
# Eb lambda_area / |E| with exponent 1, row by row
awk -F, 'NR > 1 && $9 > 0 {d = $11 / (20e6 * $8 / $6) - 1; if (d < 0) d = -d; if (d > m) m = d} END {exit !(m < 1e-5)}' "$WORK/p/field_600V.csv" && pass || fail "margin with the area exponent"
expect_reject 2 "elastomer_breakdown_field" simulate $args -elastomer_breakdown_field -1
expect_reject 2 "elastomer_breakdown_exponent" simulate $args -elastomer_breakdown_exponent 9
expect_reject 2 "field_edge_distance" simulate $args -field_edge_distance -1e-6
# design: a target whose closed-form zone field exceeds margin x Eb is refused before any FE solve
small="-electrostatics coupled -rings_count 3 -mesh_radial_size 1.5e-3 -voltage_steps 6 -actuator_layers 6 -actuator_active_layers 4"
expect_reject 2 "zone 1 (0.000..5.200 mm) needs a true field of 2.328e+07 V/m" design -target_shape cone -target_height 3e-3 -design_zones 3 $small -elastomer_breakdown_field 25e6 -design_breakdown_margin 0.9
expect_reject 2 "design_breakdown_margin" design -target_shape cone -target_height 3e-3 -design_zones 3 $small -elastomer_breakdown_field 25e6 -design_breakdown_margin 1.5
# the 3D design applies the constraint too (since main's 3D design work): a
# target needing more than margin x Eb is refused naming the zone
expect_reject 2 "zone 2 (stretch 1.0272..1.0476, 1673.7 V) needs a true field of 2.874e+07 V/m" design -dimension 3 -target_shape cap -target_height 3e-3 -target_width 15e-3 -elastomer_breakdown_field 25e6
# the main VTU carries the true field per cell (the cell's largest |E|,
# lambda_3 there, the margin), read back by VTK's XML reader: its largest
# value is the summary's raw peak (coupled) and maximum (prescribed)
PY=/usr/bin/python3
if $PY -c "import vtkmodules.vtkIOXML" 2> /dev/null; then
  cat > "$WORK/tf.py" << 'PYEOF'
import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.util.numpy_support import vtk_to_numpy as arr
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
cd = r.GetOutput().GetCellData()
E, l3, m = (arr(cd.GetArray(n)) for n in ("true_field_V_per_m", "lambda_3", "breakdown_margin"))
want, Eb = float(sys.argv[2]), float(sys.argv[3])
k = E.argmax()
# the margin of the cell with the largest field: Eb / |E| (exponent 0) or more (exponent 1, area > 1)
ok = abs(E[k] / want - 1) < 1e-5 and 0.5 < l3[k] < 1.01 and m[k] >= Eb / E[k] * (1 - 1e-9) and m[k] < 2 * Eb / E[k]
print("ok" if ok else "max %g (want %g), lambda_3 %g, margin %g" % (E[k], want, l3[k], m[k]))
PYEOF
  peak=$(awk '/^true_field_peak_V_per_m:/ {print $2}' "$WORK/c/summary.txt")
  out=$($PY "$WORK/tf.py" "$WORK/c/solution_600V.vtu" "$peak" 9.5e6 2>&1)
  [ "$out" = "ok" ] && pass || fail "coupled VTU true field: $out"
  out=$($PY "$WORK/tf.py" "$WORK/p/solution_600V.vtu" "$(tail -1 "$WORK/p/apex.csv" | cut -d, -f5)" 20e6 2>&1)
  [ "$out" = "ok" ] && pass || fail "prescribed VTU true field: $out"
else
  fail "python3-vtk9 missing (scripts/install-deps installs it)"
fi
# the stacked prescribed field (2 elements through 10 active layers: 3 levels
# of points per cell of 5 layers) reports every active layer, the layers
# without points of their own interpolated in the height; against a stack
# with an element per layer to 0.5 % (layers 2-10; the top one, under the
# rings, differs by 1.8 % on these meshes in its own points too)
s3="-rings_count 3 -mesh_radial_size 0.5e-3 -voltage_max 3000 -voltage_steps 3 -voltage_report 3000 -plots 0 -electrostatics prescribed"
for e in 2 10; do
  # shellcheck disable=SC2086
  "$BIN" simulate $s3 -mesh_stack_elements $e -output_dir "$WORK/l$e" > "$WORK/l$e.log" 2>&1 || fail "stack $e exited $?"
  awk '/^# layer /{on = 1; next} on && /^[0-9]+ /{print $1, $2; next} {on = 0}' "$WORK/l$e/summary.txt" > "$WORK/l$e.txt"
done
[ "$(cut -d' ' -f1 "$WORK/l2.txt" | tr '\n' ' ')" = "2 3 4 5 6 7 8 9 10 11 " ] && pass || fail "layers of the 2-element stack: $(cut -d' ' -f1 "$WORK/l2.txt" | tr '\n' ' ')"
join "$WORK/l2.txt" "$WORK/l10.txt" | awk '$1 <= 10 {d = $2 / $3 - 1; if (d < 0) d = -d; if (d > m) m = d; n++} END {exit !(n == 9 && m < 5e-3)}' && pass || fail "interpolated layers against the per-layer stack: $(join "$WORK/l2.txt" "$WORK/l10.txt" | tr '\n' ';')"
# sweeps and force maps: the first voltage beyond the breakdown field
"$BIN" sweep -sweep_option elastomer_breakdown_field -sweep_values 9.5e6,20e6 $args -output_dir "$WORK/sw" > "$WORK/sw.log" 2>&1 || fail "sweep exited $?: $(tail -3 "$WORK/sw.log")"
grep -q "^9.5e6 0 600 [0-9.]* [0-9.e+]* 600$" "$WORK/sw/summary.txt" && grep -q "^20e6 0 600 [0-9.]* [0-9.e+]* none$" "$WORK/sw/summary.txt" && pass || fail "sweep breakdown_first_V: $(grep -A3 '^# value' "$WORK/sw/summary.txt")"
"$BIN" forcemap -rings_count 3 -mesh_radial_size 1e-3 -forcemap_voltage_max 600 -forcemap_voltage_steps 2 -forcemap_displacement_steps 2 -elastomer_breakdown_field 8e6 -plots 0 -output_dir "$WORK/fm" > "$WORK/fm.log" 2>&1 || fail "forcemap exited $?: $(tail -3 "$WORK/fm.log")"
grep -q "^breakdown: exceeded at 600 V, r = " "$WORK/fm/summary.txt" && grep -q "^breakdown_state: " "$WORK/fm/summary.txt" && pass || fail "forcemap breakdown: $(grep -i breakdown "$WORK/fm/summary.txt")"
finish
