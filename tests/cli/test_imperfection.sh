#!/bin/bash
# The 3D geometric imperfection (-imperfection_amplitude A -imperfection_mode
# m): the reference sheet lifted by A 4 rho^2 (1 - rho^2) cos(m theta), rho =
# r / R, stress-free. On a coarse quarter of the both-face anticone: the 0 V
# top surface is the lift (to 1 % of A) and its enthalpy zero; at 1 kV the
# hoop compression grows the lift (0.100 -> 0.136 mm) and lowers the
# enthalpy 0.16 % below the flat sheet's (a lift that put the field in the
# wrong layers, or lost the ribs, would move it by far more); bad input
# exits 2. About 10 s.
source "$(dirname "$0")/lib.sh" "$@"
common="-options_file $SRC/examples/paper.yaml -dimension 3 -symmetry quarter -stiffeners_file $SRC/examples/anticone_both.yaml -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -mesh_stack_elements 1 -voltage_max 1000 -voltage_steps 1 -plots 0"
rep="-voltage_report 1000"
# shellcheck disable=SC2086
"$BIN" simulate $common -voltage_report 0,1000 -imperfection_amplitude 1e-4 -imperfection_mode 2 \
  -output_dir "$WORK/lift" > "$WORK/lift.log" 2>&1 || fail "lifted run exited $?: $(tail -3 "$WORK/lift.log")"
# shellcheck disable=SC2086
"$BIN" simulate $common $rep -output_dir "$WORK/flat" > "$WORK/flat.log" 2>&1 || fail "flat run exited $?: $(tail -3 "$WORK/flat.log")"
grep -q "^imperfection_amplitude_m: 0.0001$" "$WORK/lift/summary.txt" && grep -q "^imperfection_mode: 2$" "$WORK/lift/summary.txt" &&
  pass || fail "summary lacks the imperfection"
grep -q "^stack_layout: conforming$" "$WORK/lift/summary.txt" && pass || fail "the imperfection did not get the conforming stack"
# the 0 V top face against the lift (either sign: heights are positive
# towards the larger excursion), R = 15.5 mm
dev=$(awk -F, 'NR > 1 {r2 = ($1 * $1 + $2 * $2) / 240.25; w = 0.1 * 4 * r2 * (1 - r2) * cos(2 * atan2($2, $1))
  a = $3 - w; b = $3 + w; if (a < 0) a = -a; if (b < 0) b = -b; if (a > ma) ma = a; if (b > mb) mb = b; n++}
  END {print (n > 1000 ? (ma < mb ? ma : mb) : 1)}' "$WORK/lift/heightmap_0V.csv")
expect_close lift_0V_max_deviation_mm "$dev" 0 0.001
col() { awk -F, -v v="$2" -v c="$3" 'NR > 1 && $1 == v {print $c}' "$1/apex.csv"; }
expect_close lift_0V_enthalpy_J "$(col "$WORK/lift" 0 7)" 0 1e-12
expect_close lift_0V_apex_mm "$(col "$WORK/lift" 0 2)" 0.1 0.001
expect_close lift_1kV_apex_mm "$(col "$WORK/lift" 1000 2)" 0.136 0.003
ratio=$(awk -v a="$(col "$WORK/lift" 1000 7)" -v b="$(col "$WORK/flat" 1000 7)" 'BEGIN {print a / b}')
expect_close lift_1kV_enthalpy_over_flat "$ratio" 1.0016 0.0005
expect_close flat_1kV_enthalpy_J "$(col "$WORK/flat" 1000 7)" -4.16545e-3 2e-7

# bad input: nothing written, exit 2
# shellcheck disable=SC2086
expect_reject 2 "odd mode" simulate $common $rep -imperfection_amplitude 1e-5 -imperfection_mode 3
# shellcheck disable=SC2086
expect_reject 2 "mesh_stack_layout conforming" simulate $common $rep -imperfection_amplitude 1e-5 -mesh_stack_layout layered
# shellcheck disable=SC2086
expect_reject 2 "imperfection_mode: 65" simulate $common $rep -imperfection_amplitude 1e-5 -imperfection_mode 65
# shellcheck disable=SC2086
expect_reject 2 "imperfection_amplitude: must be" simulate $common $rep -imperfection_amplitude 2e-3
expect_reject 2 "only with -dimension 3" simulate -options_file "$SRC/examples/paper.yaml" -imperfection_amplitude 1e-5
# the free-rim support is a 3D one (half and whole disk: test_zone_masks)
expect_reject 2 "support centre: only with" simulate -options_file "$SRC/examples/paper.yaml" -support centre
finish
