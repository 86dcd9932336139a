# demorph curvature on generated files: gridded sphere, scanner-like point
# cloud of an offset cone with 5 % missing points, a solver profile, bad input.
source "$(dirname "$0")/lib.sh" "$@"
# gridded sphere R = 20 mm, 0.1 mm grid over [-8, 8] mm
awk 'BEGIN { printf "y\\x"; for (i = 0; i <= 160; i++) printf ",%.4f", -8 + 0.1 * i; print "";
  for (j = 0; j <= 160; j++) { y = -8 + 0.1 * j; printf "%.4f", y;
    for (i = 0; i <= 160; i++) { x = -8 + 0.1 * i; printf ",%.9f", sqrt(400 - x * x - y * y) } print "" } }' > "$WORK/sphere.csv"
"$BIN" curvature "$WORK/sphere.csv" -window_mm 4 -plots 0 -output_dir "$WORK/sph" > "$WORK/sph.log" 2>&1 || fail "sphere: $(tail -2 "$WORK/sph.log")"
[ "$(head -1 "$WORK/sph/curvature.csv")" = "x_mm,y_mm,z_mm,K_per_mm2,H_per_mm,k1_per_mm,k2_per_mm" ] && pass || fail "curvature.csv header"
expect_close sphere_K_centre "$(awk -F, '$1 == 0 && $2 == 0 {print $4}' "$WORK/sph/curvature.csv")" 0.0025 0.00005
expect_close sphere_radius "$(awk '/^sphere_radius_mm:/ {print $2}' "$WORK/sph/fit.txt")" 20 1e-4
# scanner-like cloud of a cone (half-angle 68.5 deg, apex at (1.3, -0.7)), 5 % lost
awk 'BEGIN { srand(7); print "x_mm,y_mm,z_mm"; c = 1 / atan2(1, 0) * 0 + cos(68.5 * 3.14159265358979 / 180) / sin(68.5 * 3.14159265358979 / 180);
  for (y = -15; y <= 15.0001; y += 0.1) for (x = -15; x <= 15; x += 0.08 + 0.04 * rand()) {
    if (x * x + y * y > 225) continue;
    if (rand() < 0.05) { printf "%.5f,%.5f,nan\n", x, y; continue }
    if (rand() < 0.02) continue;
    printf "%.5f,%.5f,%.7f\n", x, y, 6 - sqrt((x - 1.3) ^ 2 + (y + 0.7) ^ 2) * c } }' > "$WORK/scan.csv"
"$BIN" curvature "$WORK/scan.csv" -grid_spacing 1e-4 -window_mm 1 -output_dir "$WORK/scan" > "$WORK/scan.log" 2>&1 || fail "scan: $(tail -2 "$WORK/scan.log")"
v() { awk -v k="$1:" '$1 == k {print $2}' "$WORK/scan/fit.txt"; }
expect_close half_angle "$(v cone_half_angle_deg)" 68.5 0.1
expect_close apex_x "$(v cone_apex_x_mm)" 1.3 0.05
expect_close apex_y "$(v cone_apex_y_mm)" -0.7 0.05
expect_close apex_z "$(v cone_apex_z_mm)" 6 0.05
expect_close tilt "$(v cone_axis_tilt_deg)" 0 0.1
gbx=$(v gauss_bonnet_expected)
expect_close gauss_bonnet "$(v gauss_bonnet_integral)" "$gbx" "$(awk -v e="$gbx" 'BEGIN {print 0.02 * e}')"
for k in cone_rms_mm sphere_radius_mm plane_rms_mm gauss_bonnet_radius_mm; do
  [ -n "$(v $k)" ] && pass || fail "fit.txt lacks $k"
done
for p in height gaussian_curvature cone_residual; do
  head -c 8 "$WORK/scan/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "$p.png"
done
# a solver's profile: the closed-form cone at 3 kV, half-angle atan(R / apex)
"$BIN" cone -plots 0 -output_dir "$WORK/cone" > /dev/null || fail "cone"
"$BIN" curvature "$WORK/cone/profile_3000V.csv" -plots 0 -output_dir "$WORK/prof" > /dev/null 2>&1 || fail "profile input"
expect_close profile_half_angle "$(awk '/^cone_half_angle_deg:/ {print $2}' "$WORK/prof/fit.txt")" 60.0393 0.001
expect_close profile_apex "$(awk '/^cone_apex_z_mm:/ {print $2}' "$WORK/prof/fit.txt")" 8.9348 0.001

# bad input
expect_reject 2 "cannot read" curvature "$WORK/none.csv"
printf 'x_mm,y_mm,z_mm\n0,0,0\n1,0,0\n0,1,0\n' > "$WORK/few.csv"
expect_reject 2 "at least 10 points" curvature "$WORK/few.csv"
expect_reject 2 "window_mm" curvature "$WORK/sphere.csv" -window_mm 0.15
printf 'a,b\n1,2\n3,4\n' > "$WORK/other.csv"
expect_reject 2 "not a height map" curvature "$WORK/other.csv"
printf 'r_mm,z_mm\n0,5\n2,4\n1,3\n4,2\n' > "$WORK/badprof.csv"
expect_reject 2 "badprof.csv:4: r_mm must increase" curvature "$WORK/badprof.csv"
printf 'x_mm,y_mm,z_mm\n0,0,abc\n' > "$WORK/text.csv"
expect_reject 2 "text.csv:2: column 3 (z_mm): 'abc'" curvature "$WORK/text.csv"
expect_reject 2 "exactly one" curvature
finish
