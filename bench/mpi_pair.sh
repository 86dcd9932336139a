#!/usr/bin/env bash
# The issue-9 MPI target on an idle machine: the full-disk oblique case
# (examples/oblique.yaml, 3 / 1 mm, layered stack, 0-2.5 kV in 10 steps)
# on 1 rank, then on 2 ranks, back to back; prints both wall times, the
# ratio, the -log_view times of the parts (factorisation, Jacobian, the
# one-off COO set-up, the analysis, the triangular solves) and MUMPS's
# operation count per rank. First it checks what the machine itself allows:
# the same single-rank MUMPS factorisation run alone and twice at once (two
# independent processes, no communication); if two at once take longer
# than one alone, the two cores do not give twice the dense-BLAS throughput
# and no MPI code can reach 2x (docs/performance.md).
# MUMPS's own operation counts (RINFO(3) per rank, RINFOG(3) in all) give
# the factorisation's attainable speed-up without a clock: the 1-rank total
# against the busiest rank's share. PAIR_EXTRA adds options to both runs
# (e.g. a short check of the script: PAIR_EXTRA="-voltage_max 250
# -voltage_steps 1 -voltage_report 250").
# Candidates (session 7, docs/performance.md), each a further 1 / 2 rank
# pair after the default one, named after the build directory:
#   fine   the finer full-disk mesh, 2 / 0.5 mm (78 698 unknowns)
#   bind   mpiexec --bind-to core --mca btl self,vader (both runs)
#   blr    MUMPS block low-rank, -mat_mumps_icntl_35 2 -mat_mumps_cntl_7 1e-8
#          (-mat_mumps_icntl_14 40: at the default 20 % 2 ranks often stop with
#          INFOG(1) = -20, a too small reception buffer)
#   bench/mpi_pair.sh [build-dir [candidate...]]
set -uo pipefail
b=${1:-build}
shift $(($# > 0 ? 1 : 0))
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
out="$b/mpi-pair"
mkdir -p "$out"
la() { cut -d' ' -f1-3 /proc/loadavg; }
# time of an event (max over ranks) from a -log_view file, summed over stages
ev() { awk -v e="$1" '$1 == e {s += $4} END {printf "%.2f", s}' "$2"; }

echo "== the machine: one MUMPS LU (bench_factor3d, 33 k unknowns) alone, then two at once"
f3="$b/bench/bench_factor3d -dm_plex_box_faces 25,25,2 -bench_repeat 3"
echo "load average: $(la)"
t1=$($f3 | sed -n 's/.*factorisation \([0-9.]*\) s.*/\1/p')
$f3 > "$out/f3a.txt" & pa=$!
$f3 > "$out/f3b.txt" & pb=$!
wait $pa $pb
t2a=$(sed -n 's/.*factorisation \([0-9.]*\) s.*/\1/p' "$out/f3a.txt")
t2b=$(sed -n 's/.*factorisation \([0-9.]*\) s.*/\1/p' "$out/f3b.txt")
echo "alone ${t1} s; two at once ${t2a} / ${t2b} s" \
  "(ratio $(awk -v a="$t1" -v b="$t2a" -v c="$t2b" 'BEGIN {printf "%.2f", (b > c ? b : c) / a}'):" \
  "1.0 = two independent cores, 2.0 = one core's throughput shared)"

# pair NAME "MPIEXEC ARGS" "MESH OPTIONS" "SOLVER OPTIONS": the 1 and 2
# rank runs of one configuration, logs in $out/NAME-{1,2}.log
pair() {
  local name=$1 margs=$2 mesh=$3 opts=$4
  echo "== $name: full disk, examples/oblique.yaml, 1 then 2 ranks ($margs $mesh $opts)"
  declare -A wall
  for n in 1 2; do
    log="$out/$name-$n.log"
    echo "load average before $n rank(s): $(la)"
    # shellcheck disable=SC2086 # the option lists are word lists
    /usr/bin/time -f "wall %e s, cpu %U s, max RSS %M kB" -o "$out/time-$name-$n.txt" \
      mpiexec $margs -n $n "$b/demorph" simulate -options_file examples/paper.yaml -dimension 3 \
      -stiffeners_file examples/oblique.yaml -voltage_max 2500 -voltage_steps 10 \
      -voltage_report 2500 $mesh -plots 0 \
      -output_dir "$out/$name-$n" -log_view -ksp_view ::ascii_info_detail $opts ${PAIR_EXTRA:-} > "$log" 2>&1
    wall[$n]=$(sed -n 's/^wall \([0-9.]*\) s.*/\1/p' "$out/time-$name-$n.txt")
    grep -E "^V =  2500" "$log" | tail -1
    echo "$n rank(s): $(cat "$out/time-$name-$n.txt"); factorisation $(ev MatCholFctrNum "$log") s," \
      "Jacobian $(ev SNESJacobianEval "$log") s, COO set-up $(ev MatSetPreallCOO "$log") s," \
      "analysis $(ev MatCholFctrSym "$log") s, triangular solves $(ev MatSolve "$log") s"
    grep -E "^(factorizations|newton_iterations):" "$out/$name-$n/summary.txt" | tr '\n' ' '
    echo
    # MUMPS's operations per rank of the first factorisation (RINFO(3)), in
    # all (RINFOG(3)), and the pivots each rank eliminated (INFO(23): they sum
    # to the unknowns, else the factored matrix is not the assembled one)
    awk '/KSP Object/ {k++} k != 1 {next}
         /RINFO\(3\)/ {r = 3; next} /INFO\(23\)/ {r = 23; next}
         r && /^ *\[/ {if (r == 3) {f = f " " $2; if ($2 > m) m = $2} else {p = p " " $2; np += $2}; next}
         {r = 0} /RINFOG\(3\)/ {g = $NF}
         END {printf "MUMPS flops per rank:%s (busiest %.4g), total %s; pivots per rank:%s (sum %d)\n", f, m, g, p, np}' \
      "$log" | tee "$out/flops-$name-$n.txt"
  done
  # attainable factorisation speed-up from the operation counts alone: the
  # 1-rank total over the busiest rank's share on 2 ranks
  f1=$(sed -n 's/.*total \([0-9.e+]*\);.*/\1/p' "$out/flops-$name-1.txt")
  m2=$(sed -n 's/.*(busiest \([0-9.e+]*\)).*/\1/p' "$out/flops-$name-2.txt")
  echo "$name: factorisation speed-up attainable by the operation counts: $(awk -v a="$f1" -v b="$m2" 'BEGIN {printf "%.2f", a / b}')x"
  echo "$name: speed-up 2 ranks against 1: $(awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN {printf "%.2f", a / b}')x" \
    "(target 1.5x), factorisation $(awk -v a="$(ev MatCholFctrNum "$out/$name-1.log")" \
      -v b="$(ev MatCholFctrNum "$out/$name-2.log")" 'BEGIN {printf "%.2f", a / b}')x"
}

coarse="-mesh_inplane_size 3e-3 -mesh_edge_size 1e-3"
pair disk "" "$coarse" ""
for c in "$@"; do
  case $c in
    fine) pair fine "" "-mesh_inplane_size 2e-3 -mesh_edge_size 5e-4" "" ;;
    bind) pair bind "--bind-to core --mca btl self,vader" "$coarse" "" ;;
    blr) pair blr "" "$coarse" "-mat_mumps_icntl_35 2 -mat_mumps_cntl_7 1e-8 -mat_mumps_icntl_14 40" ;;
    *) echo "unknown candidate $c (fine, bind, blr)" >&2; exit 2 ;;
  esac
done
