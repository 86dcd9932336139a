# Stiffener patterns on the command line: a file of centred circles runs in
# 2D exactly as the same rings given by -rings_radii; anything else, or a bad
# file or toolpath, exits 2 naming file:line (pointing to -dimension 3 when
# only the 3D solver could take it) and writes nothing.
source "$(dirname "$0")/lib.sh" "$@"
args="-mesh_radial_size 0.5e-3 -voltage_max 600 -voltage_steps 1 -voltage_report 600 -plots 0"
cat > "$WORK/rings.yaml" << 'YAML'
# three centred rings, the middle one wider and rectangular
curves:
  - {type: circle, center: [0, 0], radius: 10e-3}
  - {type: circle, center: [0, 0], radius: 5e-3}
  - {type: circle, center: [0, 0], radius: 15e-3}
YAML
"$BIN" simulate $args -stiffeners_file "$WORK/rings.yaml" -output_dir "$WORK/file" > "$WORK/file.log" 2>&1 || fail "simulate with a rings file exited $?: $(tail -3 "$WORK/file.log")"
"$BIN" simulate $args -rings_radii 5e-3,10e-3,15e-3 -output_dir "$WORK/radii" > "$WORK/radii.log" 2>&1 || fail "simulate with -rings_radii exited $?: $(tail -3 "$WORK/radii.log")"
af=$(tail -1 "$WORK/file/apex.csv" | cut -d, -f2)
ar=$(tail -1 "$WORK/radii/apex.csv" | cut -d, -f2)
expect_close apex_file_vs_radii "$af" "$ar" "$(awk -v a="$ar" 'BEGIN {print 1e-9 * a}')"
awk -v a="$af" 'BEGIN {exit !(a > 0.05)}' && pass || fail "apex $af mm"
grep -q "rings: 3" "$WORK/file/summary.txt" && pass || fail "summary: 3 rings"
# a wider, higher ring stiffens the sheet more: a different apex
sed 's|radius: 5e-3}|radius: 5e-3, width: 400e-6, height: 100e-6, profile: rectangle}|' "$WORK/rings.yaml" > "$WORK/rings2.yaml"
"$BIN" simulate $args -stiffeners_file "$WORK/rings2.yaml" -output_dir "$WORK/file2" > "$WORK/file2.log" 2>&1 || fail "per-ring section exited $?: $(tail -3 "$WORK/file2.log")"
a2=$(tail -1 "$WORK/file2/apex.csv" | cut -d, -f2)
awk -v a="$a2" -v b="$af" 'BEGIN {d = a - b; if (d < 0) d = -d; exit !(a > 0.05 && d > 1e-4 * b)}' && pass || fail "per-ring section ignored: apex $a2 vs $af mm"
# patterns only the 3D solver takes
expect_reject 2 "oblique.yaml:.*-dimension 3" simulate -stiffeners_file "$SRC/examples/oblique.yaml"
expect_reject 2 "anticone.yaml:.*-dimension 3" simulate -stiffeners_file "$SRC/examples/anticone.yaml"
expect_reject 2 "segments.yaml:.*-dimension 3" simulate -stiffeners_file "$SRC/examples/segments.yaml"
printf 'G21\nG90\nM82\nG0 X5 Y0\nG1 X0 Y5 E1\nG1 X-5 Y0 E2\n' > "$WORK/arc.gcode"
expect_reject 2 "arc.gcode:5.*-dimension 3" simulate -stiffeners_gcode "$WORK/arc.gcode" -gcode_origin 0,0 -gcode_scale 1e-3
# bad files: file and line
printf 'curves:\n  - {type: circle, center: [0, 0], radius: 5e-3}\n  - {type: circle, center: [0, 0], radius: 16e-3}\n' > "$WORK/out.yaml"
expect_reject 2 "out.yaml:3: circle reaches" simulate -stiffeners_file "$WORK/out.yaml"
printf 'curves:\n  - {type: line, from: [-5e-3, 0], to: [5e-3, 0]}\n  - {type: line, from: [0, -5e-3], to: [0, 5e-3]}\n' > "$WORK/cross.yaml"
expect_reject 2 "cross.yaml:2: line overlaps the line of line 3" simulate -stiffeners_file "$WORK/cross.yaml"
printf 'curves:\n  - {type: hexagon, radius: 1e-3}\n' > "$WORK/type.yaml"
expect_reject 2 "type.yaml:2: unknown curve type 'hexagon'" simulate -stiffeners_file "$WORK/type.yaml"
printf 'curves:\n  - {type: circle,\n    center: [0, 0]] radius: 1}\n' > "$WORK/syntax.yaml"
expect_reject 2 "syntax.yaml:3:.*malformed YAML" simulate -stiffeners_file "$WORK/syntax.yaml"
printf 'G21\nG1 X1 Y1 E1\nG1 X2 Y2 W3 E2\n' > "$WORK/word.gcode"
expect_reject 2 "word.gcode:3: unknown axis word 'W'" simulate -stiffeners_gcode "$WORK/word.gcode"
expect_reject 2 "cannot read" simulate -stiffeners_file "$WORK/none.yaml"
expect_reject 2 "give one pattern" simulate -stiffeners_file "$WORK/rings.yaml" -stiffeners_gcode "$WORK/arc.gcode"
expect_reject 2 "gcode_origin" simulate -stiffeners_gcode "$WORK/arc.gcode" -gcode_origin 1
expect_reject 2 "gcode_scale" simulate -stiffeners_gcode "$WORK/arc.gcode" -gcode_scale -1
# the options are listed in -help
"$BIN" simulate -help 2>&1 | grep -q -- "-stiffeners_gcode" && pass || fail "-help lacks -stiffeners_gcode"
finish
