# The same binary under mpiexec -n 2 writes the same results as one rank.
source "$(dirname "$0")/lib.sh" "$@"
"$BIN" cone -plots 0 -output_dir "$WORK/one" > /dev/null || fail "serial"
mpiexec -n 2 "$BIN" cone -plots 0 -output_dir "$WORK/two" > "$WORK/log" 2>&1 || fail "mpiexec -n 2: $(tail -3 "$WORK/log")"
for f in apex.csv profile_3000V.csv forcemap.csv; do
  cmp -s "$WORK/one/$f" "$WORK/two/$f" && pass || fail "$f differs with 2 ranks"
done
[ "$(grep -c '^step ' "$WORK/log")" -eq 31 ] && pass || fail "progress printed once"
finish
