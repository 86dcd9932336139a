#!/usr/bin/env bash
# The default FE model (docs/fe_model.md) against the coupled potential, in
# one run so that the ratios share the machine's state: the paper sweep on
# the default and refined meshes, the 8-zone design, a Fig. 6 pattern in 3D,
# 1 and 2 ranks. Usage: bash bench/model_choice.sh [BUILD_DIR] (about 10
# minutes of CPU; run it on an idle machine for absolute times).
set -u
b=$(readlink -f "${1:-build}")
cd "$(dirname "$0")/.."
out="$b/bench-model-choice"
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
P="-options_file examples/paper.yaml -plots 0"
R84="-mesh_ring_elements 8 -mesh_ring_height_elements 4"
run() {
  local n=$1
  shift
  /usr/bin/time -f "cpu %U s, wall %e s, max RSS %M kB" "$b/demorph" "$@" -output_dir "$out/$n" > "$out/$n.log" 2>&1
  printf '%-14s %s | %s\n' "$n" "$(grep -h '^unknowns\|^apex_mm\|^electrostatics' "$out/$n/summary.txt" 2>/dev/null | tr '\n' ' ')" "$(tail -1 "$out/$n.log")"
}
echo "== paper sweep 0-3 kV, 30 steps"
run stack simulate $P
run stack_logview simulate $P -log_view
grep -E "^(SNESSolve|MatCholFctrNum|SNESJacobianEval|SNESFunctionEval|MatSolve) " "$out/stack_logview.log"
run coupled simulate $P -electrostatics coupled
run stack_r84 simulate $P $R84
run stack_fine simulate $P $R84 -mesh_radial_size 0.125e-3 -mesh_stack_elements 4
run coupled_fine simulate $P $R84 -mesh_radial_size 0.125e-3 -mesh_layer_elements 2 -electrostatics coupled
# graded into the ring corners: the cheapest mesh found within 0.1 % of the
# converged coupled apex (8.2425 mm, docs/fe_model.md)
run stack_graded simulate $P -mesh_passive_elements 3 -mesh_ring_edge_size 12.5e-6 -mesh_grading 2.5 -mesh_stack_elements 3
run stack_again simulate $P
echo "== 2 ranks, default model"
run stack_2ranks_ref simulate $P
/usr/bin/time -f "cpu %U s, wall %e s, max RSS %M kB" mpiexec -n 2 "$b/demorph" simulate $P -output_dir "$out/stack_2ranks" > "$out/stack_2ranks.log" 2>&1
echo "stack_2ranks   $(grep -h '^apex_mm' "$out/stack_2ranks/summary.txt") | $(tail -1 "$out/stack_2ranks.log")"
echo "== zones (3 rings, 0.5 mm)"
Z="-rings_count 3 -mesh_radial_size 0.5e-3 -voltage_max 1000 -voltage_steps 2 -voltage_report 1000 -plots 0"
run zs simulate $Z -electrodes_zone_radii 5e-3,15e-3 -electrodes_zone_scale 0.5,1
run zs_coupled simulate $Z -electrodes_zone_radii 5e-3,15e-3 -electrodes_zone_scale 0.5,1 -electrostatics coupled
run zl simulate $Z -electrodes_zone_radii 5e-3,15e-3 -electrodes_zone_layers 4,10
run zl_stack simulate $Z -electrodes_zone_radii 5e-3,15e-3 -electrodes_zone_layers 4,10 -electrostatics prescribed
echo "== 8-zone cap design"
run design design -target_shape cap -target_height 4e-3 -design_zones 8 -plots 0
run design_coupled design -target_shape cap -target_height 4e-3 -design_zones 8 -plots 0 -electrostatics coupled
grep -h "^fe_final" "$out/design/summary.txt" "$out/design_coupled/summary.txt"
echo "== Fig. 6 pattern (anticone_both, quarter, 4 / 2 mm, 0-1.5 kV)"
F="-options_file examples/paper.yaml -dimension 3 -symmetry quarter -stiffeners_file examples/anticone_both.yaml -mesh_inplane_size 4e-3 -mesh_edge_size 2e-3 -voltage_max 1500 -voltage_steps 3 -voltage_report 1500 -plots 0"
run fig6 simulate $F
run fig6_coupled simulate $F -electrostatics coupled
for n in fig6 fig6_coupled; do
  awk -F, -v n=$n 'NR > 1 && $3 == $3 {if (mx == "" || $3 > mx) mx = $3; if (mn == "" || $3 < mn) mn = $3; s += $3 * $3; k++}
    END {printf "%-14s height max %.6f min %.6f rms %.6f mm\n", n, mx, mn, sqrt(s / k)}' "$out/$n/heightmap_1500V.csv"
done
