# demorph design -dimension 3, the closed form and its fabrication files:
# an elliptic cone (semi-axes 15 and 10 mm, 4 mm: the stretch along the short
# axis is sqrt(1 + 0.4^2)), a bump and a dip (the bending direction: the
# stiffeners inside the bump on the top face, inside the dip on the bottom
# face), a saddle (its saddle point found), the cone's own map read back as
# a height-map target; the pattern files read back by demorph's readers
# (length within 0.1 %), the electrode SVG rendered by rsvg-convert at true
# scale and pixel-checked against the zones; targets out of reach and bad
# targets exit 2 with nothing written.
source "$(dirname "$0")/lib.sh" "$@"
P="-options_file $SRC/examples/paper.yaml -dimension 3 -design_fe none"
key() { awk -v k="$2:" '$1 == k {print $2}' "$1/summary.txt"; }
"$BIN" design $P -target_shape elliptic_cone -target_height 4e-3 -target_width 15e-3 -target_width_y 10e-3 -output_dir "$WORK/cone" > "$WORK/cone.log" 2>&1 || fail "cone: $(tail -3 "$WORK/cone.log")"
expect_close cone_stretch_max "$(key "$WORK/cone" stretch_max_target)" 1.077033 2e-3
expect_close cone_height "$(key "$WORK/cone" target_height_range_mm)" 4 0.01
expect_close cone_zones "$(key "$WORK/cone" zones_used)" 4 0
# zones are level sets of the stretch: the last one holds the short axis's 1.0770
expect_close cone_zone4_max "$(awk -F, '$1 == 4 {print $7}' "$WORK/cone/design.csv")" 1.077033 2e-3
expect_close cone_quantisation "$(key "$WORK/cone" stretch_quantisation_max)" 0 0.02
grep -q "^critical_1: maximum at 0.000 0.000 mm" "$WORK/cone/summary.txt" && pass || fail "cone apex"
n=$(key "$WORK/cone" stiffeners)
expect_close cone_stiffeners_min "$n" 11 3
expect_close yaml_curves "$(key "$WORK/cone" readback_yaml_curves)" "$n" 0
expect_close gcode_curves "$(key "$WORK/cone" readback_gcode_curves)" "$n" 0
expect_close gcode_length "$(key "$WORK/cone" readback_gcode_length_rel_err)" 0 1e-3
expect_close yaml_length "$(key "$WORK/cone" readback_yaml_length_rel_err)" 0 1e-6
grep -q "^G21" "$WORK/cone/stiffeners.gcode" && grep -q "^G90" "$WORK/cone/stiffeners.gcode" && pass || fail "G-code header"
expect_summary "$WORK/cone" design stiffeners.gcode
# the mask at true scale: 33 mm at 254 dpi = 330 px, zones where design_map.csv has them
grep -q 'width="33.0000mm" height="33.0000mm" viewBox="-16.5000 -16.5000 33.0000 33.0000"' "$WORK/cone/electrodes_1.svg" && pass || fail "SVG size"
if command -v rsvg-convert > /dev/null; then
  rsvg-convert -d 254 -p 254 -b none "$WORK/cone/electrodes_1.svg" -o "$WORK/e1.png" || fail "rsvg-convert"
  expect_close svg_px_width "$(od -An -tu1 -j16 -N4 "$WORK/e1.png" | awk '{print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4}')" 330 0
  read -r frac cnt <<< "$(python3 "$SRC/tests/cli/pngpix.py" "$WORK/e1.png" 10 -16.5 16.5 "$WORK/cone/design_map.csv" "#1f77b4,#d62728,#2ca02c,#ff7f0e")"
  expect_close svg_pixels_match_zones "$frac" 1 0.005
  expect_close svg_pixels_checked "$cnt" 60000 15000
else
  fail "rsvg-convert missing (scripts/install-deps installs librsvg2-bin)"
fi
# a bump (-6 mm) and a dip (+6 mm): the same metric, opposite bending
"$BIN" design $P -target_shape bumps -target_width 3e-3 -target_bump_centers -6e-3,0,6e-3,0 -target_bump_heights 1.5e-3,-1.5e-3 -plots 0 -output_dir "$WORK/bd" > "$WORK/bd.log" 2>&1 || fail "bump and dip: $(tail -3 "$WORK/bd.log")"
faces=$(python3 - "$WORK/bd/stiffeners.yaml" << 'PY'
import re, sys
txt = open(sys.argv[1]).read()
out = {"bump": set(), "dip": set()}
for face, closed, pts in re.findall(r"face: (\w+)\n    closed: (\w+)\n    width: \S+\n    points: \[(.*)\]", txt):
    xy = [tuple(map(float, p.split(","))) for p in re.findall(r"\[([^\[\]]+)\]", pts)]
    cx, cy = sum(p[0] for p in xy) / len(xy), sum(p[1] for p in xy) / len(xy)
    r = max(((p[0] - cx) ** 2 + (p[1] - cy) ** 2) ** 0.5 for p in xy)
    if closed == "true" and r < 3e-3:  # inside the inflection circle (sigma)
        out["bump" if abs(cx + 6e-3) < 1e-3 else "dip" if abs(cx - 6e-3) < 1e-3 else "other"] = out.get("x", set()) | {face} if False else (out["bump" if cx < 0 else "dip"] | {face})
print(",".join(sorted(out["bump"])) + " " + ",".join(sorted(out["dip"])))
PY
)
[ "$faces" = "top bottom" ] && pass || fail "bump/dip faces (inner loops): '$faces', want 'top bottom'"
grep -q "^critical_1: maximum at -6.000 0.000 mm" "$WORK/bd/summary.txt" && grep -q "^critical_2: minimum at 6.000 0.000 mm" "$WORK/bd/summary.txt" && pass || fail "bump/dip critical points"
"$BIN" design $P -target_shape saddle -target_saddle 15 -plots 0 -output_dir "$WORK/sad" > /dev/null 2>&1 || fail "saddle"
grep -q "^critical_1: saddle at 0.000 0.000 mm" "$WORK/sad/summary.txt" && pass || fail "saddle point"
expect_close saddle_stretch "$(key "$WORK/sad" stretch_max_target)" "$(awk 'BEGIN {print sqrt(1 + (2 * 0.015 * 15) ^ 2)}')" 0.01
# the cone's map as a height-map target (x_mm,y_mm,z_mm points on a grid)
cut -d, -f1-3 "$WORK/cone/design_map.csv" > "$WORK/cone_map.csv"
"$BIN" design $P -target_heightmap "$WORK/cone_map.csv" -plots 0 -output_dir "$WORK/hm" > "$WORK/hm.log" 2>&1 || fail "heightmap target: $(tail -3 "$WORK/hm.log")"
expect_close hm_stretch "$(key "$WORK/hm" stretch_max_target)" "$(key "$WORK/cone" stretch_max_target)" 1e-6
expect_close hm_stiffeners "$(key "$WORK/hm" stiffeners)" "$n" 0
# out of reach: before any solve, naming where and the largest reachable height
expect_reject 2 "target out of reach at (.*largest reachable height of this shape is 2.65" design $P -target_shape cap -target_height 3e-3 -target_width 10e-3 -target_center 3e-3,1e-3
expect_reject 2 "beyond the electrode" design $P -target_shape elliptic_cone -target_height 1e-3 -target_width 12e-3 -target_center 4e-3,0
expect_reject 2 "bump 2 at (20, 0) mm is outside the electrode" design $P -target_shape bumps -target_width 3e-3 -target_bump_centers 0,0,20e-3,0 -target_bump_heights 1e-3,1e-3
# bad height maps
printf 'x_mm,y_mm,z_mm\n0,0,1\n1,0,oops\n' > "$WORK/bad.csv"
expect_reject 2 "bad.csv:3" design $P -target_heightmap "$WORK/bad.csv"
awk -F, 'NR == 1 || ($1 * $1 + $2 * $2 > 4) {print; next} {print $1 "," $2 ",nan"}' "$WORK/cone_map.csv" > "$WORK/hole.csv"
expect_reject 2 "no height at" design $P -target_heightmap "$WORK/hole.csv"
awk -F, 'NR == 1 || $1 < 10 {print}' "$WORK/cone_map.csv" > "$WORK/part.csv"
expect_reject 2 "must cover the electrode disk" design $P -target_heightmap "$WORK/part.csv"
awk -F, 'NR == 1 {print; next} {x = $1 / 1; if (x == int(x) && $2 == int($2)) print}' "$WORK/cone_map.csv" > "$WORK/coarse.csv"
expect_reject 2 "coarser than half the ring spacing" design $P -target_heightmap "$WORK/coarse.csv"
expect_reject 2 "with -dimension 3 give -target_heightmap" design $P -target_profile "$WORK/bad.csv"
expect_reject 2 "give one of -target_heightmap" design $P
# the breakdown field as a bound (issue 30 in 3D): the cap's zone 3 needs
# 1518 V at stretch 1.0355, 25.8 V/um: above 25 V/um, exit 2 before any file
expect_reject 2 "zone 3 (stretch .*) needs a true field of 2.5" design $P -target_shape cap -target_height 2e-3 -target_width 14e-3 -elastomer_breakdown_field 25e6
finish
