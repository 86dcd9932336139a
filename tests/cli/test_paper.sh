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
# a folder an earlier paper run wrote (its per-figure runs are folders it
# lists, each a demorph run's folder) is replaced by the next run; a folder
# not listed, or listed but not a demorph run's, is refused as before
prev() { # DIR: a fake earlier paper run with the sub-run "cone"
  mkdir -p "$1/cone"
  printf 'demorph paper\n\n[run]\nfiles: cone cone.yaml summary.txt\n' > "$1/summary.txt"
  echo "# old" > "$1/cone.yaml"
  printf 'demorph cone\n\n[run]\nfiles: apex.csv summary.txt\n' > "$1/cone/summary.txt"
  echo old > "$1/cone/apex.csv"
}
prev "$WORK/again"
"$BIN" cone -output_dir "$WORK/again" > "$WORK/again.log" 2>&1 && [ ! -e "$WORK/again/cone" ] && [ -s "$WORK/again/apex.csv" ] && pass || fail "a paper run's folder not replaced: $(tail -2 "$WORK/again.log")"
prev "$WORK/foreign1" && mkdir "$WORK/foreign1/mine"
"$BIN" cone -output_dir "$WORK/foreign1" > "$WORK/foreign1.log" 2>&1
[ $? -eq 2 ] && grep -q "holds 'mine'" "$WORK/foreign1.log" && [ -e "$WORK/foreign1/cone/apex.csv" ] && pass || fail "unlisted folder: $(tail -2 "$WORK/foreign1.log")"
prev "$WORK/foreign2" && rm "$WORK/foreign2/cone/summary.txt"
"$BIN" cone -output_dir "$WORK/foreign2" > "$WORK/foreign2.log" 2>&1
[ $? -eq 2 ] && grep -q "holds 'cone'" "$WORK/foreign2.log" && [ -e "$WORK/foreign2/cone/apex.csv" ] && pass || fail "listed folder that is not a run's: $(tail -2 "$WORK/foreign2.log")"
grep -q "paper" < <("$BIN" help) && pass || fail "paper not in demorph help"
"$BIN" paper -help | grep -q -- "-paper_quality" && pass || fail "paper -help"
finish
