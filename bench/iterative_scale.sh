#!/usr/bin/env bash
# The 3D iterative solver against MUMPS by size (issue 24): the Fig. 6
# oblique full disk (examples/oblique.yaml on examples/paper.yaml, no
# symmetry), one voltage step to $VM V (default 500) unless VS is given.
# Usage: bash bench/iterative_scale.sh SOLVER INPLANE EDGE [extra options]
#   SOLVER iterative | direct; sizes in m (3e-3 1e-3: 43k unknowns,
#   1.2e-3 0.4e-3: about 160k, 0.6e-3 0.25e-3: about 520k).
# Prints unknowns, apex (8 digits), Newton iterations, linear solves and
# GMRES iterations, user CPU, wall, peak RSS; -log_view goes to
# $OUT/<tag>.logview. NP=2 runs on 2 ranks (mpiexec). The run is killed
# when its resident memory passes $MAXKB (default 12 GB, the share of the
# 24 GB machine one job may take).
cd "$(dirname "$0")/.." || exit 1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
OUT=${OUT:-build/bench-scale}
mkdir -p "$OUT"
solver=$1 in=$2 ed=$3
shift 3
np=${NP:-1}
tag=${TAG:-${solver}_${in}_${ed}_np$np}
O=$OUT/$tag
A="-options_file examples/paper.yaml -dimension 3 -stiffeners_file examples/oblique.yaml
   -mesh_inplane_size $in -mesh_edge_size $ed -voltage_max ${VM:-500}
   -voltage_steps ${VS:-1} -voltage_report ${VM:-500} -plots 0"
bin=${BIN:-build/demorph}
run=("$bin")
[ "$np" -gt 1 ] && run=(mpiexec -n "$np" "$bin")
free -g | sed -n 2p
/usr/bin/time -v nice timeout "${TMO:-3600}" "${run[@]}" simulate $A -solver "$solver" \
  -ksp_converged_reason -log_view ":$O.logview" -output_dir "$O" "$@" >"$O.log" 2>&1 &
pid=$!
peak=0
while kill -0 $pid 2>/dev/null; do
  # resident memory of this run's process tree (1 or 2 ranks)
  kb=$(ps -eo pid=,ppid=,rss= | awk -v root=$pid '{p[$1]=$2; r[$1]=$3}
    END {for (q in p) {x=q; while (x && x!=root) x=p[x]; if (x==root) s+=r[q]} print s+0}')
  [ "$kb" -gt "$peak" ] && peak=$kb
  if [ "$kb" -gt "${MAXKB:-12000000}" ]; then
    echo "$tag: killed at $kb KB resident (MAXKB)" | tee -a "$O.log"
    kill -- $(ps -eo pid=,ppid= | awk -v root=$pid '{p[$1]=$2}
      END {for (q in p) {x=q; while (x && x!=root) x=p[x]; if (x==root) print q}}')
  fi
  sleep 2
done
wait $pid
rc=$?
its=$(grep -o 'solve converged due to [A-Z_]* iterations [0-9]*' "$O.log" |
  awk '{s+=$NF; n++; if($NF>m)m=$NF} END {printf "%d solves, %d GMRES its, mean %.0f, max %d", n, s, s/(n+1e-9), m}')
div=$(grep -c 'solve did not converge' "$O.log")
echo "$tag rc=$rc $(grep -h '^unknowns' "$O/summary.txt" 2>/dev/null) apex $(tail -1 "$O/apex.csv" 2>/dev/null | cut -d, -f1-3)" \
  "newton/factorisations $(grep -h '^newton_iterations\|^factorizations' "$O/summary.txt" 2>/dev/null | awk '{printf "%s ", $2}')" \
  "| $its, not converged $div | user $(grep 'User time' "$O.log" | awk -F': ' '{print $2}') s," \
  "wall $(grep 'Elapsed' "$O.log" | awk -F': ' '{print $2}'), peak RSS $(grep 'Maximum resident' "$O.log" | awk -F': ' '{print $2}') KB (all ranks $peak KB)"
