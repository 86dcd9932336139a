# solution_*V.vtu in its three encodings (-vtu_format ascii|binary|zlib),
# read back by VTK's own XML reader (python3-vtk9, what ParaView uses): the
# same mesh and arrays from each; the prescribed-field file (PETSc's
# appended binary writer) read the same way.
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
$PY -c "import vtkmodules.vtkIOXML" 2> /dev/null || { fail "python3-vtk9 missing (scripts/install-deps installs it)"; finish; }
a="-electrostatics coupled -rings_count 3 -mesh_radial_size 0.5e-3 -voltage_max 600 -voltage_steps 2 -voltage_report 600 -plots 0"
for f in auto ascii binary zlib; do
  # shellcheck disable=SC2086
  "$BIN" simulate $a -vtu_format $f -output_dir "$WORK/$f" > "$WORK/$f.log" 2>&1 || fail "$f exited $?: $(tail -3 "$WORK/$f.log")"
done
"$BIN" simulate ${a#-electrostatics coupled } -output_dir "$WORK/pres" > "$WORK/pres.log" 2>&1 || fail "prescribed exited $?"
grep -q 'format="ascii"' "$WORK/auto/solution_600V.vtu" && pass || fail "auto on 927 points is not ASCII"
grep -q 'compressor="vtkZLibDataCompressor"' "$WORK/zlib/solution_600V.vtu" && pass || fail "zlib file lacks the compressor"
sa=$(wc -c < "$WORK/ascii/solution_600V.vtu"); sb=$(wc -c < "$WORK/binary/solution_600V.vtu"); sz=$(wc -c < "$WORK/zlib/solution_600V.vtu")
[ "$sz" -lt "$sb" ] && [ "$sb" -lt "$sa" ] && pass || fail "sizes ascii $sa, binary $sb, zlib $sz bytes"
cat > "$WORK/read.py" << 'PYEOF'
import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.util.numpy_support import vtk_to_numpy as arr
def read(p):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(p)
    r.Update()
    if r.GetErrorCode():
        sys.exit("%s: reader error %d" % (p, r.GetErrorCode()))
    return r.GetOutput()
def arrays(g):
    d = {"points": arr(g.GetPoints().GetData())}
    for k in range(g.GetPointData().GetNumberOfArrays()):
        d["p:" + g.GetPointData().GetArrayName(k)] = arr(g.GetPointData().GetArray(k))
    for k in range(g.GetCellData().GetNumberOfArrays()):
        d["c:" + g.GetCellData().GetArrayName(k)] = arr(g.GetCellData().GetArray(k))
    d["conn"] = arr(g.GetCells().GetConnectivityArray())
    return d
base = read(sys.argv[1])
ref = arrays(base)
# 6 + 3 cell arrays since the true field (issue 30): points, 2 point arrays, 9 cell arrays, connectivity
if base.GetNumberOfPoints() != 927 or base.GetNumberOfCells() != 840 or len(ref) != 13:
    sys.exit("ascii: %d points, %d cells, %d arrays" % (base.GetNumberOfPoints(), base.GetNumberOfCells(), len(ref)))
for p in sys.argv[2:4]:
    g = read(p)
    d = arrays(g)
    if sorted(d) != sorted(ref):
        sys.exit("%s: arrays %s" % (p, sorted(d)))
    for k in ref:
        a, b = ref[k].astype(float), d[k].astype(float)
        if a.shape != b.shape or abs(a - b).max() > 1e-9 * (abs(a).max() + 1e-300):
            sys.exit("%s: %s differs from the ASCII file" % (p, k))
    if abs(g.GetFieldData().GetArray("voltage_V").GetValue(0) - 600) > 1e-9:
        sys.exit("%s: voltage_V field data" % p)
g = read(sys.argv[4])
u = arr(g.GetPointData().GetArray("displacement_m"))
if g.GetNumberOfPoints() < 100 or not (abs(u).max() > 1e-5) or not (abs(u).max() < 1e-2):
    sys.exit("prescribed file: %d points, max |u| %g" % (g.GetNumberOfPoints(), abs(u).max()))
print("ok")
PYEOF
out=$($PY "$WORK/read.py" "$WORK/ascii/solution_600V.vtu" "$WORK/binary/solution_600V.vtu" "$WORK/zlib/solution_600V.vtu" "$WORK/pres/solution_600V.vtu" 2>&1)
[ "$out" = "ok" ] && pass || fail "VTK reader: $out"
expect_reject 2 "vtu_format" simulate -vtu_format hdf5
finish
