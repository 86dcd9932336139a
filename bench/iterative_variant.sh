#!/bin/bash
# One variant of the 3D iterative solver on the Fig. 6 oblique full disk
# (4 / 2 mm, 27 573 unknowns, 0-500 V in one step; IN, ED, VM, VS change it):
# GMRES iterations, apex (8 digits), CPU, peak RSS, -log_view in build/scale/TAG.logview.
# Usage: bash bench/iterative_variant.sh TAG [options], e.g. TAG -solver iterative -ksp_rtol 1e-4
cd "$(dirname "$0")/.." || exit 1
mkdir -p build/scale
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tag=$1; shift
A="-options_file examples/paper.yaml -dimension 3 -stiffeners_file examples/oblique.yaml -mesh_inplane_size ${IN:-4e-3} -mesh_edge_size ${ED:-2e-3} -voltage_max ${VM:-500} -voltage_steps ${VS:-1} -voltage_report ${VM:-500} -plots 0"
O=build/scale/$tag; B=${BIN:-build/demorph}
/usr/bin/time -v nice timeout ${TMO:-1500} $B simulate $A -ksp_converged_reason -log_view :$O.logview -output_dir $O "$@" > $O.log 2>&1
rc=$?; echo "$tag rc=$rc apex8=$(tail -1 $O/apex.csv | cut -d, -f1-3) $(grep -h '^unknowns\|^apex_mm\|^linear_solver' $O/summary.txt | tr '\n' ' ') its: $(grep -o 'iterations [0-9]*' $O.log | awk '{s+=$2; n++; if($2>m)m=$2} END {printf "%d solves, sum %d mean %.0f, max %d", n, s, s/(n+1e-9), m}') $(grep -E 'User time|Maximum resident|Elapsed' $O.log | awk -F': ' '{printf "%s ", $2}')"
