# demorph paper: bad input is refused before any figure runs (exit 2, the
# output folder untouched), and the child runs do not join an MPI job the
# parent belongs to. The whole report is tests/long/test_paper_report.sh.
source "$(dirname "$0")/lib.sh" "$@"
expect_reject 2 "option -paper_quality: 'rough' is not one of quick|full" paper -paper_quality rough
expect_reject 2 "option -paper_figures: '7' is not one of 2,3,4,5,6,fit,all" paper -paper_figures 2,7
expect_reject 2 "option -paper_figures: give at least one figure" paper -paper_figures ,
expect_reject 2 "unexpected argument 'extra'" paper extra
expect_reject 2 "option -paper_patterns_dir: no readable oblique.yaml" paper -paper_figures 6 -paper_patterns_dir "$WORK"
# under mpiexec: refused on every rank, nothing written
mkdir -p "$WORK/mpi"
(cd "$WORK/mpi" && mpiexec -n 2 "$BIN" paper -output_dir out > log 2>&1)
rc=$?
[ "$rc" -eq 2 ] && grep -q "run demorph paper as one process" "$WORK/mpi/log" && [ ! -e "$WORK/mpi/out" ] && pass || fail "mpiexec -n 2: exit $rc, $(head -c 300 "$WORK/mpi/log")"
grep -q "paper" < <("$BIN" help) && pass || fail "paper not in demorph help"
"$BIN" paper -help | grep -q -- "-paper_quality" && pass || fail "paper -help"
finish
