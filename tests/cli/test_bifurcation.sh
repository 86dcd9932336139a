# Bifurcations (about 15 s): the clamped ring-free disk with electrodes to
# the rim buckles where the clamped plate's closed form says, on two meshes,
# by arclength and by voltage steps; the location is classified a
# bifurcation and costs at most 10 factorisations; the branch switched onto
# is stable, its apex grows, and it is lower in enthalpy than the flat state.
source "$(dirname "$0")/lib.sh" "$@"
common=(-options_file "$SRC/examples/paper.yaml" -rings_count 0 -support clamped
  -actuator_electrode_radius 15.5e-3 -voltage_max 800 -voltage_steps 8 -voltage_report 800 -plots 0)
# closed form (PHYSICS: in-plane blocked Maxwell stress eps V^2 n / t_l against
# 14.68 D / R^2, D = mu t^3 / 3): about 474 V
vcr=$(awk 'BEGIN { e = 8 * 8.8541878128e-12; mu = 327e3; t = 12 * 61e-6; tl = 61e-6; R = 15.5e-3
  printf "%.4f", sqrt(14.682 * mu * t^3 / 3 / R^2 * tl / (10 * e)) }')
expect_close closed_form "$vcr" 474 1
for h in 1e-3 5e-4; do
  out="$WORK/arc$h"
  # the first critical point by name (auto) and by its number (1)
  sw=auto && [ $h = 5e-4 ] && sw=1
  "$BIN" simulate "${common[@]}" -mesh_radial_size $h -continuation arclength -continuation_switch $sw \
    -output_dir "$out" > "$out.log" 2>&1 || fail "arclength $h: $(tail -3 "$out.log")"
  # path.csv: column 11 critical, 12 its type, 10 factorisations, 16 branch
  crit=$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $2; exit}' "$out/path.csv")
  expect_close "critical_voltage_$h" "${crit:-nan}" "$vcr" "$(awk -v v="$vcr" 'BEGIN {print 0.03 * v}')"
  [ "$(awk -F, 'NR > 1 && $11 == 1 && $16 == 0 {print $12; exit}' "$out/path.csv")" = bifurcation ] && pass || fail "$h: not classified bifurcation"
  awk -F, 'NR > 1 && $11 == 1 && $16 == 0 && $10 + 1 > 10 {bad = 1} END {exit bad}' "$out/path.csv" && pass || fail "$h: location over 10 factorisations"
  # the flat state beyond it has one unstable mode; the switched branches
  # (1, 2: the mirror) end at 800 V stable with the apex growing
  awk -F, 'NR > 1 && $16 == 0 && $2 == 800 && $11 == 0 {exit !($8 == 1)}' "$out/path.csv" && pass || fail "$h: flat state at 800 V not one unstable mode"
  for b in 1 2; do
    awk -F, -v b=$b 'NR > 1 && $16 == b && $11 == 0 {n++; if ($2 > 600 && $3 <= last) bad = 1; last = $3; end = $2; st = $4}
      END {exit !(n > 3 && !bad && end == 800 && st == 1 && last > 1.0)}' "$out/path.csv" && pass || fail "$h: branch $b not stable and growing to 800 V"
  done
  grep -q "^lowest_branch_at_last_voltage: [12] " "$out/summary.txt" && pass || fail "$h: the switched branch is not the lowest"
  [ -s "$out/mode1_profile_$(awk -F, 'NR > 1 && $11 == 1 {printf "%g", $2; exit}' "$out/path.csv")V.csv" ] && pass || fail "$h: mode profile missing"
  grep -q "^n_phi: [0-9]" "$out/summary.txt" && pass || fail "$h: n_phi"
done
# the same point by voltage steps (located between two accepted steps)
"$BIN" simulate "${common[@]}" -mesh_radial_size 1e-3 -output_dir "$WORK/v" > "$WORK/v.log" 2>&1 || fail "voltage: $(tail -3 "$WORK/v.log")"
crit=$(awk -F, 'NR > 1 && $11 == 1 {print $2; exit}' "$WORK/v/path.csv")
expect_close critical_voltage_steps "${crit:-nan}" "$vcr" "$(awk -v v="$vcr" 'BEGIN {print 0.03 * v}')"
[ "$(awk -F, 'NR > 1 && $11 == 1 {print $12; exit}' "$WORK/v/path.csv")" = bifurcation ] && pass || fail "voltage steps: not a bifurcation"
expect_reject 2 "continuation_switch" simulate "${common[@]}" -continuation arclength -continuation_switch sideways
expect_reject 2 "continuation_switch" simulate "${common[@]}" -continuation_switch auto
finish
