# demorph design: input checks (exit 2, nothing written, before any FE
# solve), a small voltages design on a coarse actuator (files, stages,
# refinement gain) and its design.yaml reproduced by demorph simulate.
source "$(dirname "$0")/lib.sh" "$@"
coarse="-rings_count 3 -mesh_radial_size 1.5e-3 -voltage_steps 6"
small="$coarse -actuator_layers 6 -actuator_active_layers 4"
printf 'r_mm,z_mm\n0,3\n5,2\n10,abc\n15,0\n' > "$WORK/malformed.csv"
printf 'r_mm,z_mm\n0,3\n5,2\n10,1\n20,0\n' > "$WORK/outside.csv"
printf 'r_mm,z_mm\n0,3\n7,1\n15,0\n' > "$WORK/few.csv"
printf 'x,y\n0,3\n5,2\n10,1\n15,0\n' > "$WORK/header.csv"
expect_reject 2 "malformed.csv:4" design -target_profile "$WORK/malformed.csv"
expect_reject 2 "outside.csv:5: r = 20 mm is outside the disk" design -target_profile "$WORK/outside.csv"
expect_reject 2 "few.csv: 3 points; a target profile needs at least 4" design -target_profile "$WORK/few.csv"
expect_reject 2 "needs columns r_mm and z_mm" design -target_profile "$WORK/header.csv"
expect_reject 2 "cannot\|No such" design -target_profile "$WORK/missing.csv"
expect_reject 2 "narrower than the mesh" design -target_shape cap -target_height 3e-3 -design_zones 40
expect_reject 2 "narrower than the mesh" design -target_shape cap -target_height 3e-3 -design_zone_radii 1e-3,1.2e-3,15e-3
expect_reject 2 "must be the electrode radius" design -target_shape cap -target_height 3e-3 -design_zone_radii 5e-3,10e-3
expect_reject 2 "give one of -target_profile" design -target_height 3e-3
expect_reject 2 "not one of cone|cap" design -target_shape dome -target_height 3e-3
expect_reject 2 "not one of layers|voltages" design -target_shape cap -target_height 3e-3 -design_variables zones
expect_reject 2 "target_height" design -target_shape cap
# out of reach: 12 mm at 3 kV (the stack's stretch gives 8.647 mm as a cone)
expect_reject 2 "out of reach at r = .* the largest height reachable is 8.647 mm" design -target_shape cone -target_height 12e-3
expect_reject 2 "out of reach at r = " design -target_shape cap -target_height 4e-3 -design_voltage 1000 -design_variables layers
# a small design: 3 zones, voltages
"$BIN" design -target_shape cap -target_height 3e-3 -design_zones 3 -design_max_it 5 $small \
  -output_dir "$WORK/d" > "$WORK/d.log" 2>&1 || fail "design exited $?: $(tail -3 "$WORK/d.log")"
for f in design.yaml design.csv design_profile.csv summary.txt design_profile.png electrodes.png; do
  [ -s "$WORK/d/$f" ] && pass || fail "missing $f"
done
[ "$(head -1 "$WORK/d/design.csv")" = "zone,r_inner_mm,r_outer_mm,active_layers,voltage_V" ] && pass || fail "design.csv header"
[ "$(wc -l < "$WORK/d/design.csv")" -eq 4 ] && pass || fail "design.csv rows"
grep -q "refine eval .* s$" "$WORK/d.log" && pass || fail "progress lines with elapsed time"
rms() { awk -v s="$1" '$1 == s { print $(NF - 3) }' "$WORK/d/summary.txt"; }
r2=$(rms 2); r3=$(rms 3); r4=$(rms 4)
awk -v a="$r2" -v b="$r3" 'BEGIN { exit !(b < 0.5 * a) }' && pass || fail "refinement gain: FE of closed form $r2 %, refined $r3 %"
awk -v b="$r4" 'BEGIN { exit !(b < 4) }' && pass || fail "final RMS $r4 % of the height"
expect_close final_equals_refined "$r4" "$r3" 0.01
grep -q "^fe_solves: [1-9]" "$WORK/d/summary.txt" && pass || fail "fe_solves in summary"
# design.yaml as it is: simulate reproduces the final shape
"$BIN" simulate -options_file "$WORK/d/design.yaml" -plots 0 -output_dir "$WORK/s" > "$WORK/s.log" 2>&1 || fail "simulate design.yaml: $(tail -3 "$WORK/s.log")"
V=$(awk -F': ' '$1 == "voltage_max" { print $2 }' "$WORK/d/design.yaml")
prof=$(ls "$WORK"/s/profile_*V.csv | tail -1)
d=$(paste -d, "$WORK/d/design_profile.csv" "$prof" | awk -F, 'NR > 1 { x = $2 - ($5 < 0 ? -$5 : $5); if (x < 0) x = -x; if (x > m) m = x } END { print m + 0 }')
expect_close simulate_reproduces_mm "$d" 0 1e-4
finish
