# -solver iterative (GMRES + GAMG with column smoothing) along the whole
# 0-3 kV sweep of the paper actuator on the coarse 3D quarter (30 steps):
# every linear solve converges, the voltage path takes the direct solver's
# Newton iterations (to 3 %), and the apex at every voltage is the direct one to
# 1e-6 (about 2 minutes of CPU; the direct run takes 8 s).
source "$(dirname "$0")/../cli/lib.sh" "$@"
q="-options_file $SRC/examples/paper.yaml -dimension 3 -symmetry quarter -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -mesh_stack_layout layered -mesh_stack_elements 1 -plots 0"
"$BIN" simulate $q -output_dir "$WORK/d" > "$WORK/d.log" 2>&1 || fail "direct exited $?: $(tail -3 "$WORK/d.log")"
"$BIN" simulate $q -solver iterative -ksp_converged_reason -output_dir "$WORK/i" > "$WORK/i.log" 2>&1 || fail "iterative exited $?: $(tail -3 "$WORK/i.log")"
# 8.2255 mm with the old 15-degree ring chords (1-degree chords since issue 27)
expect_close apex_3kV_direct "$(tail -1 "$WORK/d/apex.csv" | cut -d, -f2)" 8.2497 0.001
# the largest relative apex difference over the 30 voltages, and the Newton
# iterations (column 3) summed
worst=$(paste -d, <(cut -d, -f2 "$WORK/d/apex.csv") <(cut -d, -f2 "$WORK/i/apex.csv") | awk -F, 'NR > 2 {d = ($2 - $1) / $1; if (d < 0) d = -d; if (d > m) m = d} END {print m + 0}')
expect_close apex_rel_difference "$worst" 0 1e-6
nd=$(awk -F, 'NR > 1 {s += $3} END {print s}' "$WORK/d/apex.csv")
ni=$(awk -F, 'NR > 1 {s += $3} END {print s}' "$WORK/i/apex.csv")
[ "$(wc -l < "$WORK/i/apex.csv")" -eq 32 ] && pass || fail "iterative apex.csv has $(wc -l < "$WORK/i/apex.csv") lines, want 32"
# the Newton steps' linear tolerance is chosen per iteration (1e-4 until the
# step that can end Newton, docs/performance.md): 104 Newton iterations
# against the direct 103 measured (one step at 2.8 kV takes one more), 125
# with a fixed 1e-4; at most 3 % more
[ "$ni" -ge "$nd" ] && [ $((100 * ni)) -le $((103 * nd)) ] && pass || fail "Newton iterations: direct $nd, iterative $ni (want at most 3 % more)"
bad=$(grep -c "Linear solve did not converge" "$WORK/i.log")
maxit=$(awk '/Linear solve converged/ {if ($NF > m) m = $NF} END {print m + 0}' "$WORK/i.log")
[ "$bad" -eq 0 ] && [ "$maxit" -le 400 ] && pass || fail "linear solves: $bad did not converge, most iterations $maxit"
# 2 ranks (the columns stay whole on each rank): the 500 V state of the
# one-step run, against the direct apex of the sweep at 500 V (another
# path to the same state: to the Newton tolerance, 1.6e-6 measured)
q5="$q -voltage_max 500 -voltage_steps 1 -voltage_report 500"
mpiexec -n 2 "$BIN" simulate $q5 -solver iterative -ksp_converged_reason -output_dir "$WORK/p" > "$WORK/p.log" 2>&1 || fail "2 ranks exited $?: $(tail -3 "$WORK/p.log")"
a5=$(awk -F, '$1 == 500 {print $2}' "$WORK/d/apex.csv")
expect_close apex_500V_2ranks "$(tail -1 "$WORK/p/apex.csv" | cut -d, -f2)" "$a5" "$(awk -v a="$a5" 'BEGIN {print 1e-5 * a}')"
[ "$(grep -c "Linear solve did not converge" "$WORK/p.log")" -eq 0 ] && pass || fail "2 ranks: a linear solve did not converge"
finish
