# Anticone (the paper's Fig. 6, radial stiffeners), on the paper's actuator:
#   demorph simulate -options_file examples/paper.yaml -dimension 3 \
#     -stiffeners_file examples/anticone.yaml
# Printable lines: 200 um wide, 50 um high circular-segment profile, the
# paper's stiffener material. Lengths in m.
#
# 16 straight radial ribs, every 22.5 degrees starting on +x, from r = 2 mm to
# r = 14.5 mm (inside the 15 mm electrode; the 2 mm hub stays free so the ribs
# do not crowd: 0.59 mm between neighbours at r = 2 mm).
#
# What it was meant to do: the opposite of the rings. Ribs do not stretch,
# so the sheet cannot grow radially along them but grows around: every
# circle of radius r would become longer than 2 pi r (by the hoop stretch,
# about 9 % at 2.5 kV). A surface with more circumference than a plane at
# every distance from its centre has negative total curvature: the paper's
# saddle-like anticone.
# What the model does at 2.5 kV (docs/validation.md, "Fig. 6 designs"): a
# wavy dome, 2.5 mm high, total curvature +0.74 (an anticone: -0.59). The
# ribs hold only the top face; the sheet below them grows radially and curls
# along each rib like a bilayer, which an open rib does not resist. The webs
# between neighbouring ribs bow out all the same way: one wave per web, 16
# crests midway between the ribs (0.06 mm crest to trough at r = 10 mm),
# K < 0 along the ribs and > 0 in the webs near the rim (median K over
# 3 < r < 12 mm slightly negative). Denser ribs (examples/anticone_dense.yaml)
# give a smoother dome. Symmetric about y = 0 and x = 0 (-symmetry quarter).
width: 200e-6
height: 50e-6
profile: segment
curves:
  - {type: line, from: [0.002, 0], to: [0.0145, 0]}
  - {type: line, from: [0.00184775907, 0.000765366865], to: [0.0133962532, 0.00554890977]}
  - {type: line, from: [0.00141421356, 0.00141421356], to: [0.0102530483, 0.0102530483]}
  - {type: line, from: [0.000765366865, 0.00184775907], to: [0.00554890977, 0.0133962532]}
  - {type: line, from: [0, 0.002], to: [0, 0.0145]}
  - {type: line, from: [-0.000765366865, 0.00184775907], to: [-0.00554890977, 0.0133962532]}
  - {type: line, from: [-0.00141421356, 0.00141421356], to: [-0.0102530483, 0.0102530483]}
  - {type: line, from: [-0.00184775907, 0.000765366865], to: [-0.0133962532, 0.00554890977]}
  - {type: line, from: [-0.002, 0], to: [-0.0145, 0]}
  - {type: line, from: [-0.00184775907, -0.000765366865], to: [-0.0133962532, -0.00554890977]}
  - {type: line, from: [-0.00141421356, -0.00141421356], to: [-0.0102530483, -0.0102530483]}
  - {type: line, from: [-0.000765366865, -0.00184775907], to: [-0.00554890977, -0.0133962532]}
  - {type: line, from: [0, -0.002], to: [0, -0.0145]}
  - {type: line, from: [0.000765366865, -0.00184775907], to: [0.00554890977, -0.0133962532]}
  - {type: line, from: [0.00141421356, -0.00141421356], to: [0.0102530483, -0.0102530483]}
  - {type: line, from: [0.00184775907, -0.000765366865], to: [0.0133962532, -0.00554890977]}
