# Fixed-size limits (issue 13): every over-long or over-many input is refused
# with exit 2 naming the option, or honoured whole; never cut silently. Also:
# summary.txt lists each file once, deep new output folders are removed again
# when a run fails, and a bad factorisation package on the continuation and
# path solvers (forcemap, -continuation arclength) is exit 2 with no leak
# (this test runs under ASan in make check-asan).
source "$(dirname "$0")/lib.sh" "$@"
cd "$WORK" || exit 1
Q="-plots false"
printf 'stretch,nominal_stress_Pa\n1,0\n1.1,30000\n1.2,55000\n1.3,76000\n1.4,90000\n' > ok.csv

# --- option names, string values, lists
long=$(head -c 5000 /dev/zero | tr '\0' a)
i=$CHECKS
expect_reject 2 "unknown option -aaaa" cone $Q "-$long" 1
[ "$(wc -c < "$WORK/reject.$i/stderr")" -lt 400 ] && pass || fail "a 5000-character option name is quoted whole ($(wc -c < "$WORK/reject.$i/stderr") bytes)"
expect_reject 2 "elastomer_model: value longer than 255" cone $Q -elastomer_model "${long:0:300}"
"$BIN" cone $Q -output_dir "$WORK/${long:0:300}" > od.log 2>&1
[ $? -eq 2 ] && grep -q "output_dir: value longer than 255" od.log && [ -z "$(ls -A | grep '^aaa\|^\.aaa')" ] && pass || fail "long -output_dir: $(head -c 300 od.log)"
expect_reject 2 "voltage_report: at most 64 values" cone $Q -voltage_report "$(seq -s, 10 10 650)"
# 64 reported voltages: all 64 profiles written and listed in summary.txt
"$BIN" cone $Q -voltage_report "$(seq -s, 40 40 2560)" -output_dir r64 > r64.log 2>&1 || fail "64 voltages: $(tail -1 r64.log)"
[ "$(ls r64/profile_*V.csv | wc -l)" -eq 64 ] && [ "$(sed -n '/^\[files\]$/,/^$/p' r64/summary.txt | grep -c '^profile_')" -eq 64 ] && pass || fail "64 profiles: $(ls r64 | wc -l) files, $(grep -c '^profile_' r64/summary.txt) listed"
# summary.txt's [run] files: every file once (summary.txt was listed twice)
for d in r64; do
  dup=$(sed -n 's/^files: //p' $d/summary.txt | tr ' ' '\n' | sort | uniq -d)
  [ -z "$dup" ] && sed -n 's/^files: //p' $d/summary.txt | grep -qw summary.txt && pass || fail "$d [run] files: twice: $dup"
done
"$BIN" fit-material ok.csv $Q -output_dir fm > fm.log 2>&1 || fail "fit-material: $(cat fm.log)"
dup=$(sed -n 's/^files: //p' fm/summary.txt | tr ' ' '\n' | sort | uniq -d)
[ -z "$dup" ] && [ "$(sed -n 's/^files: //p' fm/summary.txt | tr ' ' '\n' | grep -c '^summary.txt$')" -eq 1 ] && pass || fail "fit-material [run] files: $(grep '^files:' fm/summary.txt)"
# a previous run's long file list is read whole: the folder is accepted again
"$BIN" cone $Q -voltage_report "$(seq -s, 40 40 2560)" -output_dir r64 > r64b.log 2>&1 && pass || fail "re-run into a 64-profile folder: $(tail -1 r64b.log)"

# --- campaign finds: an empty list entry, a dangling symbolic link as the
# output folder (was exit 1 after the whole run), one voltage measured often
# (was a fit with a zero standard error)
expect_reject 2 "has an empty entry between commas" cone $Q -voltage_report "1000,,2000"
ln -s "$WORK/missing" dangling
"$BIN" cone $Q -output_dir dangling > dl.log 2>&1
[ $? -eq 2 ] && grep -q "symbolic link to a missing folder" dl.log && [ ! -e missing ] && pass || fail "dangling -output_dir: $(cat dl.log)"
printf 'voltage_V,apex_mm\n1000,1\n1000,1\n1000,1\n' > same.csv
expect_reject 2 "needs at least 2 distinct voltages" fit-permittivity "$WORK/same.csv"

# --- sweep: more values than it runs, values longer than a folder name, two
# values that would share a sub-folder: refused before any run
expect_reject 2 "sweep_values: at most 32 values" sweep $Q -sweep_command cone -sweep_option rings_count -sweep_values "$(seq -s, 1 40)"
expect_reject 2 "longer than 63 characters" sweep $Q -sweep_command cone -sweep_option elastomer_model -sweep_values "gent,${long:0:70}"
expect_reject 2 "would share the sub-folder" sweep $Q -sweep_command cone -sweep_option voltage_max -sweep_values "2e+3,2e 3"

# --- deep output folders a failed run created are removed again (were: 16 levels)
deep="$WORK/deep$(printf '/d%.0s' $(seq 1 24))/out"
"$BIN" fit-material "$WORK/none.csv" $Q -output_dir "$deep" > deep.log 2>&1
[ $? -eq 2 ] && [ ! -e "$WORK/deep" ] && pass || fail "deep output folder left: $(ls -d "$WORK"/deep 2>&1) $(cat deep.log)"
"$BIN" fit-material ok.csv $Q -output_dir "$deep" > deep2.log 2>&1 && [ -f "$deep/fit.csv" ] && pass || fail "deep output folder: $(cat deep2.log)"

# --- bad factorisation package: the continuation (forcemap) and path
# (arclength) solvers free their work vectors on the error (was a leak, exit 1)
C="-rings_count 1 -mesh_radial_size 1e-3 -actuator_layers 2 -actuator_active_layers 1 -pc_factor_mat_solver_type bogus"
i=$CHECKS
expect_reject 2 "pc_factor_mat_solver_type bogus" forcemap $Q $C -forcemap_voltage_steps 1 -forcemap_displacement_steps 1
[ "$(wc -l < "$WORK/reject.$i/stderr")" -eq 1 ] && pass || fail "forcemap: not one line: $(head -c 600 "$WORK/reject.$i/stderr")"
i=$CHECKS
expect_reject 2 "pc_factor_mat_solver_type bogus" simulate $Q $C -continuation arclength
[ "$(wc -l < "$WORK/reject.$i/stderr")" -eq 1 ] && pass || fail "arclength: not one line: $(head -c 600 "$WORK/reject.$i/stderr")"
finish
