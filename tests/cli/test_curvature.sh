# demorph curvature on generated files: gridded sphere, scanner-like point
# cloud of an offset cone with 5 % missing points, a solver profile, a wavy
# anticone and four bumps (no cones: maps and Gauss-Bonnet, fits reported),
# levelling and section of an 8 mm cone, units (bad input:
# test_curvature_input.sh).
source "$(dirname "$0")/lib.sh" "$@"
# gridded sphere R = 20 mm, 0.1 mm grid over [-8, 8] mm
awk 'BEGIN { printf "y\\x"; for (i = 0; i <= 160; i++) printf ",%.4f", -8 + 0.1 * i; print "";
  for (j = 0; j <= 160; j++) { y = -8 + 0.1 * j; printf "%.4f", y;
    for (i = 0; i <= 160; i++) { x = -8 + 0.1 * i; printf ",%.9f", sqrt(400 - x * x - y * y) } print "" } }' > "$WORK/sphere.csv"
"$BIN" curvature "$WORK/sphere.csv" -window 4e-3 -plots 0 -output_dir "$WORK/sph" > "$WORK/sph.log" 2>&1 || fail "sphere: $(tail -2 "$WORK/sph.log")"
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
"$BIN" curvature "$WORK/scan.csv" -grid_spacing 1e-4 -window 1e-3 -plots 0 -output_dir "$WORK/scan" > "$WORK/scan.log" 2>&1 || fail "scan: $(tail -2 "$WORK/scan.log")"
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
# summary.txt in the layout every command shares, its numbers those of fit.txt
expect_summary "$WORK/scan" curvature fit.txt
sv() { sed -n '/^\[result\]$/,/^\[files\]$/p' "$WORK/scan/summary.txt" | awk -v k="$1:" '$1 == k {print $2}'; }
expect_close summary_half_angle "$(sv cone_half_angle_deg)" 68.5 0.1
expect_close summary_vs_fit "$(sv cone_half_angle_deg)" "$(v cone_half_angle_deg)" 1e-6
expect_close summary_total_curvature "$(sv total_curvature)" "$(v total_curvature)" 1e-6
grep -q "^input: $WORK/scan.csv$" "$WORK/scan/summary.txt" && grep -q "^status: complete$" "$WORK/scan/summary.txt" && pass || fail "curvature summary parameters/status"
# a solver's profile: the closed-form cone at 3 kV, half-angle atan(R / apex)
"$BIN" cone -plots 0 -output_dir "$WORK/cone" > /dev/null || fail "cone"
"$BIN" curvature "$WORK/cone/profile_3000V.csv" -plots 0 -output_dir "$WORK/prof" > /dev/null 2>&1 || fail "profile input"
expect_close profile_half_angle "$(awk '/^cone_half_angle_deg:/ {print $2}' "$WORK/prof/fit.txt")" 60.0393 0.001
expect_close profile_apex "$(awk '/^cone_apex_z_mm:/ {print $2}' "$WORK/prof/fit.txt")" 8.9348 0.001

# wavy anticone z = 0.25 r cos(2 theta), 31 mm disk, 0.25 mm x,y,z grid: no
# cone; maps written, the cone fit reported, the total curvature of r < 12 mm
# against 2 pi - (length of the unit direction curve) = -0.272672
awk 'BEGIN { print "x_mm,y_mm,z_mm"; for (j = -62; j <= 62; j++) for (i = -62; i <= 62; i++) {
  x = 0.25 * i; y = 0.25 * j; r = sqrt(x * x + y * y); if (r > 15.5) continue;
  printf "%.4f,%.4f,%.8f\n", x, y, 0.25 * r * cos(2 * atan2(y, x)) } }' > "$WORK/wavy.csv"
"$BIN" curvature "$WORK/wavy.csv" -gauss_bonnet_radius 12e-3 -output_dir "$WORK/wavy" > "$WORK/wavy.log" 2>&1 || fail "wavy anticone: exit $?: $(tail -2 "$WORK/wavy.log")"
w() { awk -v k="$1:" '$1 == k {print $2}' "$WORK/wavy/fit.txt"; }
grep -q '^cone_fit: not applicable' "$WORK/wavy/fit.txt" && pass || fail "wavy: $(grep cone_fit "$WORK/wavy/fit.txt")"
expect_close wavy_total_curvature "$(w total_curvature)" -0.272672 "$(awk 'BEGIN {print 0.02 * 0.272672}')"
expect_close wavy_gauss_bonnet_sum "$(w gauss_bonnet_sum)" 6.283185 0.01
expect_close wavy_spacing "$(w grid_spacing_mm)" 0.25 1e-9
[ "$(w rim_lobes) $(w rim_troughs)" = "2 2" ] && pass || fail "wavy: lobes $(w rim_lobes), troughs $(w rim_troughs)"
grep -q '^input_kind: .*read as it is' "$WORK/wavy/fit.txt" && pass || fail "wavy: the regular grid was resampled"
[ "$(wc -l < "$WORK/wavy/curvature.csv")" -eq 12062 ] && pass || fail "wavy: curvature.csv rows"
expect_close wavy_K_nodes "$(awk -F, 'NR > 1 && $4 != "nan" {n++} END {print n}' "$WORK/wavy/curvature.csv")" 10153 50
for p in height gaussian_curvature mean_curvature principal_curvature_k1 principal_curvature_k2; do
  head -c 8 "$WORK/wavy/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "wavy: $p.png"
done
# -fits none: nothing fitted, said so
"$BIN" curvature "$WORK/wavy.csv" -fits none -plots 0 -output_dir "$WORK/wavy0" > /dev/null 2>&1 || fail "-fits none"
[ "$(grep -c ': not requested$' "$WORK/wavy0/fit.txt")" -eq 3 ] && pass || fail "-fits none: $(grep _fit: "$WORK/wavy0/fit.txt")"
[ ! -e "$WORK/wavy0/cone_residual.png" ] && pass || fail "-fits none wrote cone_residual.png"

# four bumps at known places: four maxima within one grid spacing
awk 'BEGIN { print "x_mm,y_mm,z_mm"; split("5.3 -4.1 -6.2 3.35", bx, " "); split("3.1 6.05 -5.4 -6.3", by, " ");
  for (j = -48; j <= 48; j++) for (i = -48; i <= 48; i++) { x = 0.25 * i; y = 0.25 * j; z = 0;
    for (b = 1; b <= 4; b++) z += exp(-((x - bx[b]) ^ 2 + (y - by[b]) ^ 2) / 4.5);
    printf "%.4f,%.4f,%.8f\n", x, y, z } }' > "$WORK/bumps.csv"
"$BIN" curvature "$WORK/bumps.csv" -level none -plots 0 -output_dir "$WORK/bumps" > /dev/null 2>&1 || fail "bumps"
[ "$(awk '$1 == "height_maxima:" {print $2}' "$WORK/bumps/fit.txt")" = 4 ] && pass || fail "bumps: $(grep height_ "$WORK/bumps/fit.txt")"
for b in "5.3 3.1" "-4.1 6.05" "-6.2 -5.4" "3.35 -6.3"; do
  d=$(awk -v p="$b" 'BEGIN { split(p, q, " ") } /^height_max_[0-9]+_xyz_mm:/ { e = sqrt(($2 - q[1]) ^ 2 + ($3 - q[2]) ^ 2); if (m == "" || e < m) m = e } END { print m }' "$WORK/bumps/fit.txt")
  expect_close "bump ($b)" "$d" 0 0.25
done

# an 8 mm cone on a tilted base, in metres: levelled apex 8 mm, edge 0, and a
# section through the apex comparable with a simulate profile
awk 'BEGIN { print "x_m,y_m,z_m"; for (j = -62; j <= 62; j++) for (i = -62; i <= 62; i++) {
  x = 0.25 * i; y = 0.25 * j; r = sqrt(x * x + y * y); if (r > 15.5) continue;
  printf "%.7f,%.7f,%.10f\n", x / 1e3, y / 1e3, (8 * (1 - r / 15.5) + 0.2 + 0.01 * x) / 1e3 } }' > "$WORK/cone8.csv"
"$BIN" curvature "$WORK/cone8.csv" -section 90 -output_dir "$WORK/cone8" > /dev/null 2>&1 || fail "cone8"
c() { awk -v k="$1:" '$1 == k {print $2}' "$WORK/cone8/fit.txt"; }
[ "$(head -1 "$WORK/cone8/section.csv")" = "r_mm,z_mm" ] && pass || fail "section.csv header"
expect_close section_apex "$(awk -F, 'NR == 2 {print $2}' "$WORK/cone8/section.csv")" 8 0.01
expect_close section_r10 "$(awk -F, '$1 == 10 {print $2}' "$WORK/cone8/section.csv")" "$(awk 'BEGIN {print 8 * (1 - 10 / 15.5)}')" 0.01
expect_close cone8_half_angle "$(c cone_half_angle_deg)" "$(awk 'BEGIN {print atan2(15.5, 8) * 45 / atan2(1, 1)}')" 0.01
expect_close cone8_level_slope "$(c level_plane_slope_x)" 0.01 1e-6
expect_close cone8_spacing "$(c grid_spacing_mm)" 0.25 1e-9
for p in height gaussian_curvature mean_curvature principal_curvature_k1 principal_curvature_k2 cone_residual; do
  head -c 8 "$WORK/cone8/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "cone8: $p.png"
done
expect_close cone8_levelled_apex "$(awk -F, '$1 == 0 && $2 == 0 {print $3}' "$WORK/cone8/curvature.csv")" 8 1e-4

finish
