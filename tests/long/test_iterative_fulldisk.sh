# -solver iterative on the Fig. 6 oblique full disk (examples/oblique.yaml,
# no symmetry, 4 / 2 mm in plane, 27 573 unknowns), 500 V in one step: the
# default iterative set-up (GAMG with column smoothing, the Newton steps'
# linear tolerance chosen per iteration between 1e-8 and 1e-4, predictor
# solves at 1e-4) must give MUMPS's apex to 1e-5 relative (2e-8 measured)
# in MUMPS's Newton iterations, every linear solve converged, and clearly
# fewer GMRES iterations than a fixed 1e-8 tolerance (8 solves: 819
# iterations at 1e-8, 454 with the default, 280 at a fixed 1e-4).
source "$(dirname "$0")/../cli/lib.sh" "$@"
q="-options_file $SRC/examples/paper.yaml -dimension 3 -stiffeners_file $SRC/examples/oblique.yaml -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -voltage_max 500 -voltage_steps 1 -voltage_report 500 -plots 0"
"$BIN" simulate $q -solver direct -output_dir "$WORK/d" > "$WORK/d.log" 2>&1 || fail "direct exited $?: $(tail -3 "$WORK/d.log")"
"$BIN" simulate $q -solver iterative -ksp_converged_reason -output_dir "$WORK/i" > "$WORK/i.log" 2>&1 || fail "iterative exited $?: $(tail -3 "$WORK/i.log")"
ad=$(tail -1 "$WORK/d/apex.csv" | cut -d, -f2)
expect_close apex_direct "$ad" 0.41679 0.0001
expect_close apex_iterative "$(tail -1 "$WORK/i/apex.csv" | cut -d, -f2)" "$ad" "$(awk -v a="$ad" 'BEGIN {print 1e-5 * a}')"
nd=$(tail -1 "$WORK/d/apex.csv" | cut -d, -f3)
ni=$(tail -1 "$WORK/i/apex.csv" | cut -d, -f3)
[ "$nd" -eq "$ni" ] && pass || fail "Newton iterations: direct $nd, iterative $ni"
bad=$(grep -c "Linear solve did not converge" "$WORK/i.log")
total=$(awk '/Linear solve converged/ {s += $NF} END {print s + 0}' "$WORK/i.log")
[ "$bad" -eq 0 ] && [ "$total" -le 550 ] && pass || fail "linear solves: $bad did not converge, $total GMRES iterations in all (want <= 550)"
finish
