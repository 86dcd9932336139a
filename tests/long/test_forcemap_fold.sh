# demorph forcemap past the fold of the descent (paper actuator, default
# mesh, 1250 and 2500 V, plate 0..6 mm in 0.25 mm steps). At 2.5 kV the
# descent from the free apex (5.79 mm) stops at a fold near 1.93 mm; the
# positions below are reached from the other end: the 1250 V flat state
# carried to 2500 V with the plate held flat, then the plate raised. Checks:
# the run completes (exit 0) with the positions between the two branches
# flagged (converged = 0, counted in summary.txt), the lower branch from
# flat to 1 mm converged, F >= 0, the 2.5 kV maximum not at the flat
# position (the paper's observation), the energy balance
# Pi(h_lo) - Pi(h_hi) = int F dh on the lower branch's intervals above
# flat, regression values of both branches. Stability (-forcemap_stability):
# no unstable mode at any converged state, and both branches end at a fold
# (summary.txt [branch ends]): the descent's near 1.95 mm, the raise from
# flat at 1.24 mm, with the smallest eigenvalue there a small fraction of
# its value 0.25 mm before (lambda_min -> 0: a limit point, not a solver
# failure), and the lower branch's force at its end (0.2727 N).
source "$(dirname "$0")/../cli/lib.sh" "$@"
d="$WORK/fold"
"$BIN" forcemap -electrostatics coupled -options_file "$SRC/examples/paper.yaml" -forcemap_voltage_max 2500 \
  -forcemap_voltage_steps 2 -forcemap_stability 30 -plots 0 -output_dir "$d" > "$d.log" 2>&1 ||
  fail "forcemap exited $?: $(tail -3 "$d.log")"
csv="$d/forcemap.csv"
grep -q "warning: .* plate positions not converged" "$d.log" && pass || fail "no warning about the flagged positions"
grep -q "^status: complete" "$d/summary.txt" && pass || fail "summary status: $(grep '^status' "$d/summary.txt")"
awk '/^\[per voltage\]/ {s = 1; next} s && $1 == 2500 {exit !($6 >= 1 && $6 <= 4)}' "$d/summary.txt" && pass ||
  fail "flagged positions at 2500 V: $(sed -n '/^\[per voltage\]/,$p' "$d/summary.txt")"
awk -F, '$1 == 1250 && $5 != 1 {bad = 1} $1 == 2500 && $2 <= 1.0001 && $5 != 1 {bad = 1} END {exit bad}' "$csv" && pass ||
  fail "1250 V or the lower branch at 2500 V not converged"
awk -F, 'NR > 1 && $5 == 1 && !($3 >= 0) {bad = 1} END {exit bad}' "$csv" && pass || fail "negative force"
F() { awk -F, -v v="$1" -v x="$2" '$1 == v && $2 == x {print $3}' "$csv"; }
# lower branch (from flat) and the descent's lowest position
expect_close force_2500V_flat_N "$(F 2500 0)" 0.1962 0.004
expect_close force_2500V_1mm_N "$(F 2500 1)" 0.2583 0.005
expect_close force_2500V_2mm_N "$(F 2500 2)" 0.2575 0.005
awk -F, -v a="$(F 2500 1)" -v b="$(F 2500 0)" 'BEGIN {exit !(a > 1.2 * b)}' && pass || fail "2.5 kV maximum at the flat position"
# energy balance on the lower branch, 0.25..1 mm
awk -F, '$1 == 2500 && $2 >= 0.25 && $2 <= 1.0001 && $5 == 1 {n++; h[n] = $2; f[n] = $3; e[n] = $6}
  END {for (k = 2; k <= n; k++) {w = 0.5 * (f[k] + f[k - 1]) * (h[k] - h[k - 1]) * 1e-3; de = e[k - 1] - e[k];
         if (!(de - w < 0.02 * w && w - de < 0.02 * w)) bad = 1; c++}
       exit bad || c < 3}' "$csv" && pass || fail "energy balance on the lower branch"
# stability: columns 14 (unstable modes) and 15 (smallest eigenvalue)
awk -F, 'NR > 1 && $5 == 1 && $3 > 0 && !($14 == 0 && $15 + 0 > 0) {bad = 1} END {exit bad}' "$csv" && pass ||
  fail "an unstable or unchecked converged state"
L() { awk -F, -v v="$1" -v x="$2" '$1 == v && $2 == x {print $15}' "$csv"; }
ends=$(awk '/^\[branch ends\]/ {s = 1; next} /^\[/ {s = 0} s && $1 == 2500' "$d/summary.txt")
set -- $ends
expect_close descent_end_mm "$2" 1.95 0.05
expect_close flat_branch_end_mm "$5" 1.24 0.02
expect_close flat_branch_end_force_N "$6" 0.2727 0.005
awk -v e="$4" -v a="$(L 2500 2.25)" 'BEGIN {exit !(e > 0 && e < 0.35 * a)}' && pass ||
  fail "descent end lambda $4 against $(L 2500 2.25) at 2.25 mm"
awk -v e="$7" -v a="$(L 2500 1)" 'BEGIN {exit !(e > 0 && e < 0.15 * a)}' && pass ||
  fail "flat branch end lambda $7 against $(L 2500 1) at 1 mm"
finish
