# design -dimension 3 with FE on the issue's targets, coarse (2.5 mm
# elements, 1.5 mm at the edge, one element through the stack), the paper
# actuator at 3 kV, 4 channels, the rim free (about 3 minutes on the loaded
# box). Measured (docs/design3d.md): the saddle z = 15 (x^2 - y^2) /m on the
# quarter model 2.6 % registered RMS of the closed form (no refinement
# needed), the bump and dip on the half model 4.3 %, the off-centre cap
# (2 mm over 10 mm at (3, 0) mm, half model) 18.1 % -> 8.4 % after the
# refinement (TAO converged): asserted with margins a wrong design breaks.
# 546 s wall when run beside two other 3D runs on the shared box.
source "$(dirname "$0")/../cli/lib.sh" "$@"
key() { awk -v k="$2:" '$1 == k {print $2}' "$1/summary.txt"; }
cd "$WORK" || exit 1
P="-options_file $SRC/examples/paper.yaml -dimension 3 -mesh_inplane_size 2.5e-3 -mesh_edge_size 1.5e-3 -mesh_stack_elements 1 -design_fe_steps 6 -design_max_it 20 -plots 0"
# shellcheck disable=SC2086
nice "$BIN" design $P -target_shape saddle -target_saddle 15 -symmetry quarter -output_dir sad > sad.log 2>&1 || fail "saddle exited $?: $(tail -2 sad.log)"
awk -v a="$(key sad registered_rms_percent_of_height)" 'BEGIN {exit !(a == a && a < 4)}' && pass || fail "saddle RMS $(key sad registered_rms_percent_of_height) %"
grep -q "^accepted: yes" sad/summary.txt && pass || fail "saddle not accepted"
# shellcheck disable=SC2086
nice "$BIN" design $P -target_shape bumps -target_width 3e-3 -target_bump_centers -6e-3,0,6e-3,0 -target_bump_heights 1.5e-3,-1.5e-3 -symmetry half -output_dir bd > bd.log 2>&1 || fail "bumps exited $?: $(tail -2 bd.log)"
awk -v a="$(key bd registered_rms_percent_of_height)" 'BEGIN {exit !(a == a && a < 6)}' && pass || fail "bump and dip RMS $(key bd registered_rms_percent_of_height) %"
# shellcheck disable=SC2086
nice "$BIN" design $P -target_shape cap -target_height 2e-3 -target_width 10e-3 -target_center 3e-3,0 -symmetry half -output_dir oc > oc.log 2>&1 || fail "off-centre cap exited $?: $(tail -2 oc.log)"
cf=$(key oc fe_closed_form_rms_percent)
rg=$(key oc registered_rms_percent_of_height)
awk -v c="$cf" -v r="$rg" 'BEGIN {exit !(c > 10 && r == r && r <= 0.5 * c && r < 10)}' && pass || fail "off-centre cap: closed form $cf %, refined $rg %"
echo "saddle $(key sad registered_rms_percent_of_height) %, bump and dip $(key bd registered_rms_percent_of_height) %, off-centre cap $cf -> $rg %"
finish
