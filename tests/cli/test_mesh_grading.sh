# The 2D stack's grading into the ring corners (docs/fe_model.md):
# -mesh_ring_edge_size puts cells of that size on both sides of every ring
# edge, -mesh_passive_elements n elements through the top passive layer, each
# half as thick as the one below (read back from the VTU's vertices); the
# apex moves towards the converged value; bad values are refused.
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
a="-rings_count 3 -mesh_radial_size 0.5e-3 -voltage_max 1500 -voltage_steps 2 -voltage_report 1500 -plots 0"
# shellcheck disable=SC2086
"$BIN" simulate $a -output_dir "$WORK/d" > "$WORK/d.log" 2>&1 || fail "default exited $?: $(tail -3 "$WORK/d.log")"
# shellcheck disable=SC2086
"$BIN" simulate $a -mesh_ring_edge_size 12.5e-6 -mesh_passive_elements 3 -output_dir "$WORK/g" > "$WORK/g.log" 2>&1 || fail "graded exited $?: $(tail -3 "$WORK/g.log")"
if $PY -c "import vtkmodules.vtkIOXML" 2> /dev/null; then
  cat > "$WORK/m.py" << 'PYEOF'
import sys
import numpy as np
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.util.numpy_support import vtk_to_numpy as arr
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
x = arr(r.GetOutput().GetPoints().GetData())
t = 61e-6
# the sheet's vertices (the rings sit above z = 12 t)
R = np.unique(np.round(x[x[:, 1] <= 12 * t + 1e-9, 0], 10))
Z = np.unique(np.round(x[:, 1], 10))
Z = Z[(Z > 11 * t + 1e-9) & (Z < 12 * t - 1e-9)]
# the smallest radial cell (the gaps' graded cells are scaled to fit, down
# to about 0.75 of the size asked for) and the top layer's node levels
h = float(sys.argv[2])
dr = np.diff(R).min()
print("%s %s" % ("ok" if 0.5 * h <= dr <= h * (1 + 1e-6) else "%.4g" % dr, " ".join("%.4f" % ((z - 11 * t) / t) for z in Z)))
PYEOF
  [ "$($PY "$WORK/m.py" "$WORK/d/solution_1500V.vtu" 50e-6)" = "ok " ] && pass || fail "default mesh: $($PY "$WORK/m.py" "$WORK/d/solution_1500V.vtu" 50e-6)"
  # 3 elements in the top layer: 4/7, 2/7, 1/7 of it from below
  [ "$($PY "$WORK/m.py" "$WORK/g/solution_1500V.vtu" 12.5e-6)" = "ok 0.5714 0.8571" ] && pass || fail "graded mesh: $($PY "$WORK/m.py" "$WORK/g/solution_1500V.vtu" 12.5e-6)"
else
  fail "python3-vtk9 missing (scripts/install-deps installs it)"
fi
ad=$(awk '/^apex_mm:/ {print $2}' "$WORK/d/summary.txt"); ag=$(awk '/^apex_mm:/ {print $2}' "$WORK/g/summary.txt")
# the default is below the converged value by the ring corners' error
awk -v d="$ad" -v g="$ag" 'BEGIN { exit !(g > d * 1.001 && g < d * 1.01) }' && pass || fail "apex default $ad, graded $ag mm"
expect_reject 2 "mesh_ring_edge_size" simulate $a -mesh_ring_edge_size -1e-6
expect_reject 2 "mesh_passive_elements" simulate $a -mesh_passive_elements 0
expect_reject 2 "mesh_passive_elements: only with the prescribed" simulate $a -mesh_passive_elements 2 -electrostatics coupled
expect_reject 2 "mesh_ring_edge_size: only with -dimension 2" simulate -rings_count 3 -dimension 3 -mesh_ring_edge_size 1e-5
finish
