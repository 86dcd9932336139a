# demorph paper -paper_quality quick (issue 29): every figure of the paper on
# coarse meshes (about 3-4 min of CPU on one core), then the report checked
# for completeness (every figure file it lists present, every paper.csv row
# filled, each figure's YAML beside its folder and rerunnable), the key
# numbers within tolerances (quick meshes: docs/paper.md), and report.html
# rendered by a real browser (headless Chromium: every embedded figure
# decoded, the screenshot not blank; chromium from scripts/install-deps).
source "$(dirname "$0")/../cli/lib.sh" "$@"
out="$WORK/paper"
(cd "$WORK" && "$BIN" paper -paper_quality quick -output_dir "$out" > "$WORK/log" 2>&1) || fail "paper exited $?: $(tail -5 "$WORK/log")"
# progress per figure with the elapsed time
[ "$(grep -c '^paper \[[0-9]*/19\] .* done in [0-9.]* s (elapsed [0-9.]* s; CPU [0-9.]* s)$' "$WORK/log")" -eq 19 ] && pass || fail "progress lines: $(grep -c 'done in' "$WORK/log") of 19"
for f in report.md report.html paper.csv summary.txt; do [ -s "$out/$f" ] && pass || fail "$f missing"; done
grep -q "^figures_missing: 0$" "$out/summary.txt" && pass || fail "figures missing: $(grep figures_missing "$out/summary.txt")"
grep -q "^rows_not_computed: 0$" "$out/summary.txt" && pass || fail "rows: $(grep rows_not "$out/summary.txt")"
# every figure the report names exists (PNG signature)
n=0
for p in $(grep -o '](\([^)]*\.png\))' "$out/report.md" | sed 's/^](//; s/)$//'); do
  n=$((n + 1))
  head -c 8 "$out/$p" 2>/dev/null | od -An -c | grep -q "P   N   G" || fail "figure $p missing"
done
[ "$n" -ge 20 ] && pass || fail "report.md names $n figures, want >= 20"
# paper.csv: the header, every row 7 fields, none empty or "not computed"
head -1 "$out/paper.csv" | grep -qx "figure,quantity,paper_value,demorph_value,unit,deviation,note" && pass || fail "paper.csv header"
python3 - "$out/paper.csv" > "$WORK/csvcheck" 2>&1 <<'PY' && pass || fail "paper.csv: $(cat "$WORK/csvcheck")"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
bad = [r["quantity"] for r in rows if len(r) != 7 or any(not (v or "").strip() or v == "not computed" for v in r.values())]
assert len(rows) >= 25, f"{len(rows)} rows"
assert not bad, f"incomplete rows: {bad}"
PY
val() { python3 -c "import csv,sys; print([r['demorph_value'] for r in csv.DictReader(open('$out/paper.csv')) if r['figure'] == sys.argv[1] and r['quantity'].startswith(sys.argv[2])][0])" "$1" "$2"; }
# key numbers (quick meshes): apex ~8 mm at 3 kV, strains, force, Fig. 6
expect_close apex_3kV_fe "$(val 4c 'FE apex at 3 kV')" 8.19 0.1
expect_close apex_3kV_3d "$(val 2c 'apex at 3 kV')" 8.2 0.3
expect_close strain_radial "$(val 4d 'first principal')" 14.2 1.0
expect_close strain_hoop "$(val 4d 'second principal')" 4.0 1.0
expect_close strain_thickness "$(val 4d 'third principal')" -18.2 1.0
expect_close closed_form_3kV "$(val 4b-c 'closed-form apex at 3 kV')" 9.1 1.5
expect_close rings3_vs_15 "$(val 3b-c 'apex at 3 kV, 3 rings')" -13.9 1.5
expect_close permittivity "$(val fit 'relative permittivity')" 8.0 0.02
awk -v f="$(val 5a-b 'largest FE force')" 'BEGIN {exit !(f > 0.2 && f < 0.35)}' && pass || fail "FE force at 2.5 kV $(val 5a-b 'largest FE force') N"
awk -v d="$(val 5b 'plate position')" 'BEGIN {exit !(d > 0.1)}' && pass || fail "FE force maximum at $(val 5b 'plate position') mm, want away from flat"
awk -v f="$(val 5c 'largest closed-form')" 'BEGIN {exit !(f > 0.5)}' && pass || fail "closed-form force $(val 5c 'largest closed-form') N"
awk -v x="$(val '6 oblique' 'highest point')" 'BEGIN {exit !(x > 1.5 && x < 4)}' && pass || fail "oblique apex offset $(val '6 oblique' 'highest point') mm"
expect_close lobes "$(val '6 segments' 'local maxima')" 4 0
# the free-rim two-fold saddle of the ribs on both faces: -0.35 on the 3 mm
# mesh (docs/validation.md, the free-rim anticone study)
expect_close anticone_saddle_K "$(val '6 anticone' 'total Gaussian curvature r < 10 mm')" -0.3515 0.03
awk -v k="$(val 2d 'share of the Gaussian')" 'BEGIN {exit !(k > 50)}' && pass || fail "2d curvature share $(val 2d 'share of the Gaussian') %"
# each figure's YAML reruns it alone: the cone's, in the report's folder
grep -q "^#   demorph cone -options_file cone.yaml -output_dir cone$" "$out/cone.yaml" && pass || fail "cone.yaml rerun line"
(cd "$out" && "$BIN" cone -options_file cone.yaml -output_dir "$WORK/cone_again" > /dev/null 2>&1) || fail "cone.yaml does not rerun"
cmp -s "$out/cone/apex.csv" "$WORK/cone_again/apex.csv" && pass || fail "rerun of cone.yaml differs"
# the browser: every image decoded, a screenshot with content
if command -v chromium > /dev/null; then
  chrome() { timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir="$WORK/chrome" "$@" 2> /dev/null; }
  chrome --virtual-time-budget=10000 --dump-dom "file://$out/report.html" > "$WORK/dom.html"
  tag=$(grep -o '<body[^>]*>' "$WORK/dom.html")
  ni=$(echo "$tag" | sed -n 's/.*data-images="\([0-9]*\)".*/\1/p')
  nd=$(echo "$tag" | sed -n 's/.*data-images-decoded="\([0-9]*\)".*/\1/p')
  [ -n "$ni" ] && [ "$ni" -ge 20 ] && [ "$ni" = "$nd" ] && pass || fail "browser decoded ${nd:-?} of ${ni:-?} images ($tag)"
  chrome --hide-scrollbars --window-size=1200,3000 --screenshot="$WORK/shot.png" "file://$out/report.html" > /dev/null
  python3 "$SRC/tests/cli/pngstats.py" "$WORK/shot.png" > "$WORK/shot.txt" 2>&1 || fail "screenshot: $(cat "$WORK/shot.txt")"
  awk '{exit !($1 > 0.05 && $2 > 50)}' "$WORK/shot.txt" && pass || fail "screenshot blank? (non-white fraction, colours) $(cat "$WORK/shot.txt")"
else
  fail "chromium not installed (scripts/install-deps installs it): report.html not rendered"
fi
finish
