# design -dimension 3 with its FE stage on a coarse quarter disk: a centred
# cap (2 mm over a 14 mm base) on the paper actuator at 3 kV, 4 polygon
# zones, the rim free. Asserted: the closed form's FE error (14.5 % of the
# height, vertex RMS after the offset fit), the refinement stopping at the
# acceptance (-design_accept 0.05) and at least halving the error, the
# registered RMS of design_heightmap.csv against the target below 5 %
# (measured 2.4 %), exit 0; design.yaml run by simulate as it is gives the
# design's FE surface back; the breakdown bounds: a field limit between the
# closed form's need and the refined design's keeps every zone at or below
# its bound (about 2 minutes on the loaded box).
source "$(dirname "$0")/../cli/lib.sh" "$@"
key() { awk -v k="$2:" '$1 == k {print $2}' "$1/summary.txt"; }
cd "$WORK" || exit 1
M="-symmetry quarter -mesh_inplane_size 2.5e-3 -mesh_edge_size 1.5e-3 -mesh_stack_elements 1"
# shellcheck disable=SC2086
nice "$BIN" design -options_file "$SRC/examples/paper.yaml" -dimension 3 -target_shape cap -target_height 2e-3 -target_width 14e-3 $M -design_fe_steps 6 -design_max_it 15 -plots 0 -output_dir cap > cap.log 2>&1 || fail "design exited $?: $(tail -2 cap.log)"
cf=$(key cap fe_closed_form_rms_percent)
fin=$(key cap fe_final_from_0V_rms_percent)
reg=$(key cap registered_rms_percent_of_height)
echo "cap: closed form $cf %, refined $fin % (vertex RMS), registered $reg % of the height"
expect_close closed_form_rms_percent "$cf" 14.5 3
awk -v a="$fin" -v c="$cf" 'BEGIN {exit !(a <= 5 && a <= 0.5 * c)}' && pass || fail "refined $fin % (closed form $cf %)"
awk -v a="$reg" 'BEGIN {exit !(a == a && a < 5)}' && pass || fail "registered RMS $reg %"
grep -q "^stage_3_fe_refinement: done" cap/summary.txt && pass || fail "$(grep stage_3 cap/summary.txt)"
[ "$(head -1 cap/design_heightmap.csv)" = "x_mm,y_mm,z_mm" ] && [ "$(head -1 cap/error.csv)" = "x_mm,y_mm,error_mm" ] && pass || fail "FE files"
grep -q "^electrodes_zone_masks: .*electrode_zones.csv" cap/design.yaml && grep -q "^support: centre" cap/design.yaml && pass || fail "design.yaml zones"
# the file as it is: the same surface (the refined voltages, polygon zones)
# shellcheck disable=SC2086
nice "$BIN" simulate -options_file cap/design.yaml -mesh_edge_size 1.5e-3 -mesh_stack_elements 1 -voltage_steps 6 -plots 0 -output_dir fe > fe.log 2>&1 || fail "simulate design.yaml: $(tail -2 fe.log)"
# simulate's height map is positive the way the sheet bends, as the design's
"$BIN" compare cap/design_heightmap.csv fe/heightmap_3000V.csv -plots 0 -output_dir cmp > cmp.log 2>&1 || fail "compare: $(tail -2 cmp.log)"
expect_close design_yaml_reproduces "$(key cmp rms_percent_of_height)" 0 0.5
# breakdown: the closed form needs at most 28.9 V/um (zone 4); 30 V/um x 0.9 = 27 V/um
# would refuse it, 1.0 x 30 V/um leaves it, the bounds hold in the refined design
# shellcheck disable=SC2086
nice "$BIN" design -options_file "$SRC/examples/paper.yaml" -dimension 3 -target_shape cap -target_height 2e-3 -target_width 14e-3 $M -design_fe_steps 6 -design_max_it 15 -plots 0 -elastomer_breakdown_field 30e6 -output_dir bd > bd.log 2>&1
rc=$?
[ $rc -eq 0 ] || [ $rc -eq 3 ] && pass || fail "breakdown design exited $rc: $(tail -2 bd.log)"
awk '$1 ~ /^zone_[0-9]+_voltage_V:/ {if ($5 > $7 * (1 + 1e-9)) bad = 1; n++} END {exit !(n >= 3 && !bad)}' bd/summary.txt && pass || fail "zone voltages above their bounds: $(grep '_voltage_V' bd/summary.txt)"
finish
