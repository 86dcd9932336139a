# The paper's Fig. 6 designs (examples/oblique.yaml, anticone.yaml,
# segments.yaml) in 3D at 2.5 kV on a coarse mesh (in-plane 4 mm, 1 element
# through the active layers) with the mirror symmetry each pattern has, and
# the checks of docs/validation.md ("Fig. 6 designs"): the oblique cone's apex
# off the centre towards the dense rings, the anticone's negative Gaussian
# curvature (from `demorph curvature` on the run's height map) and one wave
# per web between neighbouring ribs, the segments' four lobes. About 20 s of
# CPU per design.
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

# oblique: apex (the highest node of the 0.25 mm height map; apex.csv gives
# the highest mesh node) towards +x, the dense side, by 2.84 mm on this mesh
# and on the full disk at 3 mm (the uniform-stretch oblique cone predicts
# 4 lambda^2 = 4.6 mm and the height 5.60 mm: docs/validation.md), on y = 0
run oblique half
hm="$WORK/oblique/heightmap_2500V.csv"
grep -q "^stiffener_pattern: oblique.yaml" "$WORK/oblique/summary.txt" && pass || fail "summary does not name the pattern"
c=$(centre "$hm")
top=$(awk -F, 'NR > 1 && (NR == 2 || $3 > z) {z = $3; x = $1; y = $2} END {print x, y, z}' "$hm")
set -- $top
expect_close oblique_apex_offset_mm "$(awk -v a="$1" -v c="${c% *}" 'BEGIN {print a - c}')" 2.84 0.25
expect_close oblique_apex_y_mm "$2" 0 0.13
expect_close oblique_apex_height_mm "$3" 5.64 0.15

# anticone: median K < 0 for 3 < r < 12 mm; 16 crests (one per web between
# ribs, midway between them) on circles from r = 8 to 12 mm
run anticone quarter
hm="$WORK/anticone/heightmap_2500V.csv"
"$BIN" curvature "$hm" -plots 0 -output_dir "$WORK/anticone_k" > "$WORK/anticone_k.log" 2>&1 || fail "curvature: $(tail -2 "$WORK/anticone_k.log")"
c=$(centre "$hm")
kmed=$(awk -F, -v cx="${c% *}" -v cy="${c#* }" 'NR > 1 && $4 == $4 {r = sqrt(($1 - cx)^2 + ($2 - cy)^2); if (r > 3 && r < 12) print $4}' "$WORK/anticone_k/curvature.csv" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
awk -v k="$kmed" 'BEGIN {exit !(k < -1e-5)}' && pass || fail "anticone median K for 3 < r < 12 mm = $kmed per mm2, want < 0"
for r in 8 10 12; do
  m=$(circle "$c" $r 0.005 "$hm")
  [ "${m%% *}" = 16 ] && pass || fail "anticone: ${m%% *} crests on r = $r mm, want 16 ($m)"
  # each crest within 4 degrees of a web's middle, 11.25 + 22.5 k degrees
  echo "$m" | awk '{for (i = 4; i <= NF; i++) {split($i, p, ":"); d = (p[1] - 11.25) % 22.5; if (d < 0) d += 22.5; if (d > 11.25) d = 22.5 - d; if (d > 4) bad = 1}} END {exit bad}' && pass || fail "anticone crests off the webs' middles on r = $r mm: $m"
done

# segments: four lobes, the four local maxima of the height on the circle of
# the sets' centres (r = 6.5 mm), at 45 + 90 k degrees
run segments quarter
hm="$WORK/segments/heightmap_2500V.csv"
m=$(circle "$(centre "$hm")" 6.5 0.01 "$hm")
[ "${m%% *}" = 4 ] && pass || fail "segments: ${m%% *} maxima on r = 6.5 mm, want 4 ($m)"
echo "$m" | awk '{for (i = 4; i <= NF; i++) {split($i, p, ":"); d = (p[1] - 45) % 90; if (d < 0) d += 90; if (d > 45) d = 90 - d; if (d > 5) bad = 1}} END {exit bad}' && pass || fail "segments lobes not at 45 + 90 k degrees: $m"
"$BIN" curvature "$hm" -plots 0 -output_dir "$WORK/segments_k" > "$WORK/segments_k.log" 2>&1 || fail "curvature: $(tail -2 "$WORK/segments_k.log")"
grep -q "^height_maxima: 4$" "$WORK/segments_k/fit.txt" && pass || fail "segments: curvature finds $(grep height_maxima "$WORK/segments_k/fit.txt")"
finish
