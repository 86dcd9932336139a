# Polygon electrode zones (-electrodes_zone_masks, 3D prescribed field) and
# the free-rim support (-support centre) on coarse 3D models (seconds each):
# - two polygon zones equal to the annular zones r < 7 mm and 7..15 mm (a
#   hole as a second loop, even-odd) give the annular model's apex and
#   enthalpy to 1e-7;
# - two half-disk zones (x > 0 at full voltage, x < 0 at half) and the same
#   zones swapped: mirror images (x -> -x) of each other after `compare`'s
#   rigid alignment, while each is far from its own mirror image;
# - the free rim: the uniform sheet on the half model held at the centre and
#   one rim point has the quarter model's enthalpy (no reactions);
# - bad mask files and models exit 2 naming file/line or option.
source "$(dirname "$0")/lib.sh" "$@"
a3="-rings_count 3 -voltage_max 1000 -voltage_steps 2 -voltage_report 1000 -plots 0 -dimension 3 -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -mesh_stack_elements 1"
col() { tail -1 "$1/apex.csv" | cut -d, -f"$2"; }
awk 'BEGIN {N = 3600; pi = atan2(0, -1); print "zone,loop,x_m,y_m"
  split("1 2 2", z, " "); split("1 1 2", l, " "); split("7e-3 15e-3 7e-3", r, " ")
  for (i = 1; i <= 3; i++) for (k = 0; k < N; k++) printf "%d,%d,%.12e,%.12e\n", z[i], l[i], r[i] * cos(2 * pi * k / N), r[i] * sin(2 * pi * k / N)}' > "$WORK/ann.csv"
# shellcheck disable=SC2086
"$BIN" simulate $a3 -symmetry quarter -electrodes_zone_radii 7e-3,15e-3 -electrodes_zone_scale 0.6,1 -output_dir "$WORK/ref" > "$WORK/ref.log" 2>&1 || fail "annular zones exited $?: $(tail -3 "$WORK/ref.log")"
# shellcheck disable=SC2086
"$BIN" simulate $a3 -symmetry quarter -electrodes_zone_masks "$WORK/ann.csv" -electrodes_zone_scale 0.6,1 -output_dir "$WORK/msk" > "$WORK/msk.log" 2>&1 || fail "mask zones exited $?: $(tail -3 "$WORK/msk.log")"
ar=$(col "$WORK/ref" 2)
expect_close annulus_mask_apex "$(col "$WORK/msk" 2)" "$ar" "$(awk -v a="$ar" 'BEGIN {print 1e-7 * a}')"
er=$(col "$WORK/ref" 7)
expect_close annulus_mask_enthalpy "$(col "$WORK/msk" 7)" "$er" "$(awk -v a="$er" 'BEGIN {print 1e-7 * (a < 0 ? -a : a)}')"
grep -q "^electrostatics: prescribed" "$WORK/msk/summary.txt" && pass || fail "mask model: $(grep '^electrostatics' "$WORK/msk/summary.txt")"
# half disks (the arc and the diameter), swapped in the second file
for s in 1 -1; do
  awk -v s="$s" 'BEGIN {N = 720; pi = atan2(0, -1); R = 15e-3; print "zone,loop,x_m,y_m"
    for (z = 1; z <= 2; z++) { g = z == 1 ? s : -s
      for (k = 0; k <= N; k++) { t = -pi / 2 + pi * k / N; printf "%d,1,%.12e,%.12e\n", z, g * R * cos(t), R * sin(t) } } }' > "$WORK/half$s.csv"
  # shellcheck disable=SC2086
  "$BIN" simulate $a3 -symmetry half -support centre -electrodes_zone_masks "$WORK/half$s.csv" -electrodes_zone_scale 1,0.5 -output_dir "$WORK/h$s" > "$WORK/h$s.log" 2>&1 || fail "half-disk zones ($s) exited $?: $(tail -3 "$WORK/h$s.log")"
  awk -F, 'NR == 1 {print; next} {printf "%s,%s,%s\n", -$1, $2, $3}' "$WORK/h$s/heightmap_1000V.csv" > "$WORK/m$s.csv"
done
"$BIN" compare "$WORK/h1/heightmap_1000V.csv" "$WORK/m-1.csv" -plots 0 -output_dir "$WORK/c1" > "$WORK/c1.log" 2>&1 || fail "compare (mirror pair) exited $?"
"$BIN" compare "$WORK/h1/heightmap_1000V.csv" "$WORK/m1.csv" -plots 0 -output_dir "$WORK/c2" > "$WORK/c2.log" 2>&1 || fail "compare (own mirror) exited $?"
pair=$(awk '$1 == "rms_percent_of_height:" {print $2}' "$WORK/c1/summary.txt")
self=$(awk '$1 == "rms_percent_of_height:" {print $2}' "$WORK/c2/summary.txt")
# measured 0.014 % and 0.51 %: the pair is a mirror image to the height
# map's interpolation, the sheet is not symmetric about x = 0
awk -v p="$pair" -v s="$self" 'BEGIN {exit !(p == p && p < 0.05 && s > 0.3 && s > 20 * p)}' && pass || fail "half-disk zones: mirror pair RMS $pair %, own mirror $self % of the height"
expect_close half_pair_enthalpy "$(col "$WORK/h1" 7)" "$(col "$WORK/h-1" 7)" "$(awk -v a="$(col "$WORK/h1" 7)" 'BEGIN {print 1e-6 * (a < 0 ? -a : a)}')"
# the free rim without mirrors holding the tilts: the same energy
# shellcheck disable=SC2086
"$BIN" simulate $a3 -symmetry quarter -support centre -output_dir "$WORK/fq" > "$WORK/fq.log" 2>&1 || fail "quarter centre exited $?"
# shellcheck disable=SC2086
"$BIN" simulate $a3 -symmetry half -support centre -output_dir "$WORK/fh" > "$WORK/fh.log" 2>&1 || fail "half centre exited $?"
eq=$(col "$WORK/fq" 7)
expect_close free_rim_half_vs_quarter "$(col "$WORK/fh" 7)" "$eq" "$(awk -v a="$eq" 'BEGIN {print 1e-7 * (a < 0 ? -a : a)}')"
# bad input
printf 'zone,loop,x_m,y_m\n1,1,0,0\n1,1,1e-3,0\n' > "$WORK/two.csv"
printf 'zone,loop,x_m,y_m\n1,1,0,0\n1,1,1e-3,0\n1,1,0,0.1\n' > "$WORK/far.csv"
printf 'zone,loop,x_m\n1,1,0\n' > "$WORK/cols.csv"
# shellcheck disable=SC2086
expect_reject 2 "two.csv:2: loop 1 of zone 1 has 2 points" simulate $a3 -electrodes_zone_masks "$WORK/two.csv"
# shellcheck disable=SC2086
expect_reject 2 "far.csv:4: point (0, 0.1) m is not on the disk (radius 0.0155 m)" simulate $a3 -electrodes_zone_masks "$WORK/far.csv"
# shellcheck disable=SC2086
expect_reject 2 "needs the columns zone,loop,x_m,y_m" simulate $a3 -electrodes_zone_masks "$WORK/cols.csv"
expect_reject 2 "polygon electrode zones need -dimension 3" simulate -electrodes_zone_masks "$WORK/ann.csv" -plots 0
# shellcheck disable=SC2086
expect_reject 2 "give one zone layout" simulate $a3 -electrodes_zone_masks "$WORK/ann.csv" -electrodes_zone_radii 7e-3,15e-3
# shellcheck disable=SC2086
expect_reject 2 "electrodes_zone_scale: 1 values for 2 zones" simulate $a3 -electrodes_zone_masks "$WORK/ann.csv" -electrodes_zone_scale 1
finish
