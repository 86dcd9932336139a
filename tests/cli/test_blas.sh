# The BLAS under MUMPS: the set-up (scripts/install-deps) makes it OpenBLAS,
# `demorph version` and summary.txt name the library really loaded, and the
# reference BLAS, when forced through the loader, is reported as such.
source "$(dirname "$0")/lib.sh" "$@"
ARCH=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)

v=$("$BIN" version | grep '^blas: ')
[ -n "$v" ] && pass || fail "version names no BLAS"
# the set-up's promise: an optimised BLAS, one thread per rank
echo "$v" | grep -q 'OpenBLAS .*(serial, core [A-Za-z0-9_]*, 1 thread)' && pass ||
  fail "set-up does not run on serial OpenBLAS: $v"
echo "$v" | grep -q "/openblas-serial/libblas.so.3; LAPACK /usr/lib/.*openblas" && pass ||
  fail "BLAS/LAPACK files not named: $v"

# the thread policy: a user's OPENBLAS_NUM_THREADS is theirs (serial ignores it)
OPENBLAS_NUM_THREADS=2 "$BIN" version | grep -q '^blas: OpenBLAS' && pass || fail "thread env"

ref=/usr/lib/$ARCH/blas
if [ -e "$ref/libblas.so.3" ]; then
  r=$(LD_LIBRARY_PATH=$ref "$BIN" version | grep '^blas: ')
  echo "$r" | grep -q "^blas: reference BLAS (netlib, unoptimised) $ref/libblas.so" && pass ||
    fail "reference BLAS not recognised: $r"
fi

# summary.txt of the solvers carries the same line
"$BIN" cone -plots false -voltage_steps 3 -voltage_report 3000 -output_dir "$WORK/cone" > /dev/null &&
  grep -q "^blas: OpenBLAS" "$WORK/cone/summary.txt" && pass || fail "cone summary.txt lacks blas"
finish
