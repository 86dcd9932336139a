# The paper's Fig. 6 designs (examples/oblique.yaml, anticone.yaml,
# segments.yaml) in 3D at 2.5 kV on a coarse mesh (in-plane 4 mm, 1 element
# through the active layers) with the mirror symmetry each pattern has, and
# the checks of docs/validation.md ("Fig. 6 designs"): the oblique cone's apex
# obeying the local cone model ring by ring (tests/long/ring_track.sh reads
# the rings' deformed positions from the VTU) and its highest point off the
# centre towards the dense rings, the anticone's total and median Gaussian
# curvature (from `demorph curvature` on the run's height map) and one wave
# per web between neighbouring ribs, the segments' four lobes and their
# heights; and the ribs printed on both faces (anticone_both.yaml), whose
# stable buckled state (picked by a 4-wave imperfection) has 4 waves and
# negative Gaussian curvature. About 20 s of CPU per design (60 s for
# anticone_both, on a 3 mm mesh).
source "$(dirname "$0")/../cli/lib.sh" "$@"
CIRCLE="$SRC/tests/long/circle_maxima.awk"
common="-options_file $SRC/examples/paper.yaml -dimension 3 -voltage_max 2500 -voltage_steps 5 -voltage_report 2500 -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -mesh_stack_elements 1 -plots 0"
run() { # design symmetry
  "$BIN" simulate $common -symmetry "$2" -stiffeners_file "$SRC/examples/$1.yaml" -output_dir "$WORK/$1" > "$WORK/$1.log" 2>&1 ||
    fail "$1 exited $?: $(tail -3 "$WORK/$1.log")"
}
# centre of the deformed disk's footprint (x y): the mean of the height-map
# nodes (the rim stays a circle; the solver pins the centre's material
# point, which an oblique cone moves)
centre() { awk -F, 'NR > 1 {n++; x += $1; y += $2} END {printf "%.6f %.6f\n", x / n, y / n}' "$1"; }
# circle C R PROM: local maxima of the height on the circle of radius R about C
circle() { awk -F, -v cx="${1% *}" -v cy="${1#* }" -v r="$2" -v prom="$3" -f "$CIRCLE" "$4"; }

# oblique: the local cone model (docs/validation.md): ring k (reference
# centre c0 = 4 (1 - k/14) mm, radius 15 k/14 mm) keeps its length and each
# gap between rings stretches across by lambda, which fixes, ring by ring,
# c + sqrt(lambda^2 - 1) tilt = lambda^2 c0 (c the deformed centre from the
# rim ring's, tilt the cos theta amplitude of its height); lambda^2 = 1 +
# slope^2 from the rings' mean heights. Measured on this mesh: within
# 0.6 % on rings 3-13 (the tip rounds: -2.5 % on ring 1); the centre shift
# carries 86-95 % of it, the rest is the rings' tilt (-x side higher), which
# puts the highest point on the -x side of the innermost ring, 2.84 mm from
# the centre (2.60 mm on the 2 mm mesh), not over the rings' vanishing point
# (4 lambda^2 = 4.61 mm for horizontal rings).
run oblique half
hm="$WORK/oblique/heightmap_2500V.csv"
grep -q "^stiffener_pattern: oblique.yaml" "$WORK/oblique/summary.txt" && pass || fail "summary does not name the pattern"
rings=$(awk 'BEGIN {for (k = 1; k <= 14; k++) printf "%.6f:%.6f ", 4 * (1 - k / 14), 15 * k / 14}')
# shellcheck disable=SC2086
bash "$SRC/tests/long/ring_track.sh" "$WORK/oblique/solution_2500V.vtu" $rings > "$WORK/rings.txt" || fail "ring_track failed"
# per ring: k ratio shift_fraction (and lambda^2 first)
awk '{c0[NR] = $1; r[NR] = $2; c[NR] = $3; z[NR] = $4; a[NR] = $5}
  END {l2 = 1 + ((z[4] - z[12]) / (r[12] - r[4]))^2; print "lambda2", l2
    for (k = 1; k < NR; k++) print k, (c[k] - c[NR] + sqrt(l2 - 1) * a[k]) / (l2 * c0[k]), (c[k] - c[NR]) / (l2 * c0[k]), c[k] - c[NR], a[k]}' "$WORK/rings.txt" > "$WORK/model.txt"
expect_close oblique_lambda2 "$(awk '$1 == "lambda2" {print $2}' "$WORK/model.txt")" 1.153 0.01
bad=$(awk '$1 >= 3 && $1 <= 13 && ($2 < 0.985 || $2 > 1.015) {printf "%s:%s ", $1, $2}' "$WORK/model.txt")
[ -z "$bad" ] && pass || fail "oblique: local cone model off by more than 1.5 % on rings (k:ratio) $bad"
expect_close oblique_ring1_ratio "$(awk '$1 == 1 {print $2}' "$WORK/model.txt")" 0.975 0.015
expect_close oblique_ring1_centre_mm "$(awk '$1 == 1 {print $4}' "$WORK/model.txt")" 4.08 0.08
expect_close oblique_ring7_shift_fraction "$(awk '$1 == 7 {print $3}' "$WORK/model.txt")" 0.911 0.03
expect_close oblique_ring7_tilt_mm "$(awk '$1 == 7 {print $5}' "$WORK/model.txt")" 0.56 0.05
# the highest node of the 0.25 mm height map, from the footprint's centre
c=$(centre "$hm")
top=$(awk -F, 'NR > 1 && (NR == 2 || $3 > z) {z = $3; x = $1; y = $2} END {print x, y, z}' "$hm")
set -- $top
expect_close oblique_apex_offset_mm "$(awk -v a="$1" -v c="${c% *}" 'BEGIN {print a - c}')" 2.84 0.3
expect_close oblique_apex_y_mm "$2" 0 0.13
expect_close oblique_apex_height_mm "$3" 5.64 0.15

# anticone (16 ribs on the top face): what the model gives is a wavy dome,
# not the paper's saddle-like anticone (docs/validation.md): the total
# curvature of the disk (Gauss-Bonnet, from `demorph curvature`) is
# positive, +0.68 on this mesh (+0.744 / +0.740 on the 3 / 2 mm meshes; an
# anticone with the pure-shear hoop stretch 1.0945 has -0.59), with one wave
# per web between ribs: 16 crests midway between them on circles from r = 8
# to 12 mm, 0.05 mm crest to trough on r = 10 mm (0.060 on 3 and 2 mm). The
# median K over 3 < r < 12 mm is negative but small (quartiles -6e-4 and
# +1e-3 per mm2: 51-55 % of the nodes have K < 0).
run anticone quarter
hm="$WORK/anticone/heightmap_2500V.csv"
"$BIN" curvature "$hm" -plots 0 -output_dir "$WORK/anticone_k" > "$WORK/anticone_k.log" 2>&1 || fail "curvature: $(tail -2 "$WORK/anticone_k.log")"
c=$(centre "$hm")
kmed=$(awk -F, -v cx="${c% *}" -v cy="${c#* }" 'NR > 1 && $4 == $4 {r = sqrt(($1 - cx)^2 + ($2 - cy)^2); if (r > 3 && r < 12) print $4}' "$WORK/anticone_k/curvature.csv" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
awk -v k="$kmed" 'BEGIN {exit !(k < -1e-5)}' && pass || fail "anticone median K for 3 < r < 12 mm = $kmed per mm2, want < 0"
expect_close anticone_total_curvature "$(awk '/^gauss_bonnet_integral:/ {print $2}' "$WORK/anticone_k/fit.txt")" 0.677 0.05
for r in 8 10 12; do
  m=$(circle "$c" $r 0.005 "$hm")
  [ "${m%% *}" = 16 ] && pass || fail "anticone: ${m%% *} crests on r = $r mm, want 16 ($m)"
  # each crest within 4 degrees of a web's middle, 11.25 + 22.5 k degrees
  echo "$m" | awk '{for (i = 4; i <= NF; i++) {split($i, p, ":"); d = (p[1] - 11.25) % 22.5; if (d < 0) d += 22.5; if (d > 11.25) d = 22.5 - d; if (d > 4) bad = 1}} END {exit bad}' && pass || fail "anticone crests off the webs' middles on r = $r mm: $m"
  # crest to trough (the circle's highest and lowest heights)
  [ $r = 10 ] && expect_close anticone_wave_r10_mm "$(echo "$m" | awk '{print $3 - $2}')" 0.051 0.01
done

# anticone with the ribs on both faces (examples/anticone_both.yaml): radial
# growth blocked through the thickness, the flat sheet loses its stability
# under hoop compression between 2 and 2.25 kV (3 mm mesh). A perfect sheet
# follows the unstable flat branch (1-5 negative eigenvalues) to an
# unstable 8-wave state; a 5 um lift of the reference sheet with 4 waves
# (-imperfection_mode 4) gives the stable state (no negative eigenvalue on
# the whole path), the lowest of those found (docs/validation.md: -0.51 %
# below the 8-wave state's enthalpy, -0.09 % below the state an m = 2 seed
# reaches, unstable itself): 4 waves with crests on the ribs at 45 + 90 k
# degrees, 0.755 mm half crest-to-trough on r = 8 mm (0.74 on the 2 mm
# mesh), negative median Gaussian curvature over 3 < r < 12 mm. Conforming
# stack, 3 mm mesh, 3 kV.
"$BIN" simulate -options_file "$SRC/examples/paper.yaml" -dimension 3 -symmetry quarter \
  -stiffeners_file "$SRC/examples/anticone_both.yaml" -mesh_inplane_size 3e-3 -mesh_edge_size 1e-3 \
  -mesh_stack_elements 2 -voltage_max 3000 -voltage_steps 12 -imperfection_amplitude 5e-6 -imperfection_mode 4 \
  -voltage_report 2000,3000 -plots 0 -output_dir "$WORK/anticone_both" > "$WORK/anticone_both.log" 2>&1 ||
  fail "anticone_both exited $?: $(tail -3 "$WORK/anticone_both.log")"
grep -q "^stack_layout: conforming" "$WORK/anticone_both/summary.txt" && pass || fail "bottom-face stiffeners did not get the conforming stack"
range() { awk -F, 'NR > 1 {if (NR == 2 || $3 > mx) mx = $3; if (NR == 2 || $3 < mn) mn = $3} END {print mx - mn}' "$1"; }
r20=$(range "$WORK/anticone_both/heightmap_2000V.csv")
awk -v r="$r20" 'BEGIN {exit !(r < 0.15)}' && pass || fail "anticone_both height range at 2 kV $r20 mm, want nearly flat (< 0.15)"
unst=$(awk -F, 'NR > 1 && $7 > 0 {printf "%s:%s ", $2, $7}' "$WORK/anticone_both/path.csv")
[ -z "$unst" ] && pass || fail "anticone_both: states with negative eigenvalues (V:count) $unst"
st=$(bash "$SRC/tests/long/wave_stats.sh" "$BIN" "$WORK/anticone_both" 3000)
echo "anticone_both 3 kV: $st"
val() { echo "$st" | tr ' ' '\n' | awk -F= -v k="$1" '$1 == k {print $2}'; }
expect_close anticone_both_enthalpy_J "$(val E_J)" -4.33596e-2 2e-5
for r in 6 8; do
  [ "$(val n$r)" = 4 ] && pass || fail "anticone_both: $(val n$r) crests on r = $r mm, want 4"
done
expect_close anticone_both_wave_r8_mm "$(val a8)" 0.755 0.04
expect_close anticone_both_cos4_r8_mm "$(val c4_8)" 0.747 0.04
expect_close anticone_both_cos2_r8_mm "$(val c2_8)" 0 0.005
hm="$WORK/anticone_both/heightmap_3000V.csv"
m=$(circle "$(centre "$hm")" 8 0.02 "$hm")
echo "$m" | awk '{for (i = 4; i <= NF; i++) {split($i, p, ":"); d = (p[1] - 45) % 90; if (d < 0) d += 90; if (d > 45) d = 90 - d; if (d > 3) bad = 1}} END {exit bad}' && pass || fail "anticone_both crests not at 45 + 90 k degrees on r = 8 mm: $m"
awk -v k="$(val Kmed)" 'BEGIN {exit !(k < -1e-3)}' && pass || fail "anticone_both median K for 3 < r < 12 mm = $(val Kmed) per mm2, want < -1e-3"
awk -v f="$(val Kneg)" 'BEGIN {exit !(f > 0.6)}' && pass || fail "anticone_both: $(val Kneg) of the nodes with K < 0, want > 0.6"

# segments: four lobes, the four local maxima of the height on the circle of
# the sets' centres (r = 6.5 mm), at 45 + 90 k degrees
run segments quarter
hm="$WORK/segments/heightmap_2500V.csv"
m=$(circle "$(centre "$hm")" 6.5 0.01 "$hm")
[ "${m%% *}" = 4 ] && pass || fail "segments: ${m%% *} maxima on r = 6.5 mm, want 4 ($m)"
echo "$m" | awk '{for (i = 4; i <= NF; i++) {split($i, p, ":"); d = (p[1] - 45) % 90; if (d < 0) d += 90; if (d > 45) d = 90 - d; if (d > 5) bad = 1}} END {exit bad}' && pass || fail "segments lobes not at 45 + 90 k degrees: $m"
# lobe tops and the saddles between them on that circle (2.36 and 1.77 mm
# here; 2.47 and 1.89 mm on the 3 mm full disk)
expect_close segments_lobe_height_mm "$(echo "$m" | awk '{print $3}')" 2.364 0.05
expect_close segments_saddle_height_mm "$(echo "$m" | awk '{print $2}')" 1.773 0.05
"$BIN" curvature "$hm" -plots 0 -output_dir "$WORK/segments_k" > "$WORK/segments_k.log" 2>&1 || fail "curvature: $(tail -2 "$WORK/segments_k.log")"
grep -q "^height_maxima: 4$" "$WORK/segments_k/fit.txt" && pass || fail "segments: curvature finds $(grep height_maxima "$WORK/segments_k/fit.txt")"
finish
