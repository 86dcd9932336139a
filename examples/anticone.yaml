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
# What it should do: the opposite of the rings. Ribs do not stretch, so the
# sheet cannot grow radially along them but grows around: every circle of
# radius r would become longer than 2 pi r (by the hoop stretch, about 5 % at
# 3 kV). A surface with more circumference than a plane at every distance
# from its centre has negative Gaussian curvature, relieved by waving out of
# plane. The ribs are the stiff lines, so the excess length is in the webs
# between neighbouring ribs: each web bows out between its two ribs, all the
# same way (the ribs on the top face make the sheet a bilayer), so expect one
# wave per web, 16 crests around a circle midway between the ribs, with the
# ribs in the troughs, and K < 0 between r = 3 and 12 mm. (A two-fold saddle,
# cos 2 theta, also fits the pattern; the voltage continuation follows the
# 16-fold branch it starts on.) The radial bending of the bilayer along the
# ribs lifts the whole sheet into a low dome (2.4 mm at 2.5 kV) with the
# waves on it. Symmetric about y = 0 and x = 0 (-symmetry quarter).
# Computed at 2.5 kV: docs/validation.md ("Fig. 6 designs").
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
