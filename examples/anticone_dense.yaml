# Dense anticone attempt (docs/validation.md, "Fig. 6 designs"): radial ribs
# close enough everywhere that the sheet between them cannot grow radially,
# on the paper's actuator:
#   demorph simulate -options_file examples/paper.yaml -dimension 3 \
#     -stiffeners_file examples/anticone_dense.yaml -symmetry quarter
# Printable lines: 200 um wide, 50 um high circular-segment profile, the
# paper's stiffener material, on the top face. Lengths in m.
#
# A hub ring of radius 1.5 mm and 64 straight radial ribs ending at
# r = 14.5 mm, in three generations so that neighbouring ribs are 0.59 to
# 1.42 mm apart everywhere (the 15-ring design's 1 mm spacing turned by 90
# degrees), never closer than 0.59 mm (0.39 mm between the lines' edges):
#   16 ribs from the hub ring (r = 1.5 mm), every 22.5 degrees from +x;
#   16 ribs from r = 3 mm, midway between them (11.25 + 22.5 k degrees);
#   32 ribs from r = 6 mm, midway again (5.625 + 11.25 k degrees).
# The first 16 end on the hub ring (a junction), whose length is fixed, so
# the free hub cannot push the ribs outwards as it expands (without the ring
# it does: the hoop stretch at r = 2 mm was 1.19).
#
# What it was meant to do: block radial growth everywhere and leave hoop
# growth free, so that every circle wants more length than a plane gives
# (an anticone, negative total curvature). What the model does at 2.5 kV: a
# dome, as with 16 ribs, but without their waves. The ribs block the top
# face only; the sheet below grows radially and curls along the ribs (a
# bilayer), which the ribs do not resist. Symmetric about y = 0 and x = 0.
width: 200e-6
height: 50e-6
profile: segment
curves:
  - {type: circle, center: [0, 0], radius: 1.5e-3}
  - {type: line, from: [0.0015, 0], to: [0.0145, 0]}
  - {type: line, from: [0.0013858193, 0.000574025149], to: [0.0133962532, 0.00554890977]}
  - {type: line, from: [0.00106066017, 0.00106066017], to: [0.0102530483, 0.0102530483]}
  - {type: line, from: [0.000574025149, 0.0013858193], to: [0.00554890977, 0.0133962532]}
  - {type: line, from: [0, 0.0015], to: [0, 0.0145]}
  - {type: line, from: [-0.000574025149, 0.0013858193], to: [-0.00554890977, 0.0133962532]}
  - {type: line, from: [-0.00106066017, 0.00106066017], to: [-0.0102530483, 0.0102530483]}
  - {type: line, from: [-0.0013858193, 0.000574025149], to: [-0.0133962532, 0.00554890977]}
  - {type: line, from: [-0.0015, 0], to: [-0.0145, 0]}
  - {type: line, from: [-0.0013858193, -0.000574025149], to: [-0.0133962532, -0.00554890977]}
  - {type: line, from: [-0.00106066017, -0.00106066017], to: [-0.0102530483, -0.0102530483]}
  - {type: line, from: [-0.000574025149, -0.0013858193], to: [-0.00554890977, -0.0133962532]}
  - {type: line, from: [0, -0.0015], to: [0, -0.0145]}
  - {type: line, from: [0.000574025149, -0.0013858193], to: [0.00554890977, -0.0133962532]}
  - {type: line, from: [0.00106066017, -0.00106066017], to: [0.0102530483, -0.0102530483]}
  - {type: line, from: [0.0013858193, -0.000574025149], to: [0.0133962532, -0.00554890977]}
  - {type: line, from: [0.00294235584, 0.000585270966], to: [0.0142213866, 0.00282880967]}
  - {type: line, from: [0.00249440884, 0.0016667107], to: [0.0120563094, 0.00805576838]}
  - {type: line, from: [0.0016667107, 0.00249440884], to: [0.00805576838, 0.0120563094]}
  - {type: line, from: [0.000585270966, 0.00294235584], to: [0.00282880967, 0.0142213866]}
  - {type: line, from: [-0.000585270966, 0.00294235584], to: [-0.00282880967, 0.0142213866]}
  - {type: line, from: [-0.0016667107, 0.00249440884], to: [-0.00805576838, 0.0120563094]}
  - {type: line, from: [-0.00249440884, 0.0016667107], to: [-0.0120563094, 0.00805576838]}
  - {type: line, from: [-0.00294235584, 0.000585270966], to: [-0.0142213866, 0.00282880967]}
  - {type: line, from: [-0.00294235584, -0.000585270966], to: [-0.0142213866, -0.00282880967]}
  - {type: line, from: [-0.00249440884, -0.0016667107], to: [-0.0120563094, -0.00805576838]}
  - {type: line, from: [-0.0016667107, -0.00249440884], to: [-0.00805576838, -0.0120563094]}
  - {type: line, from: [-0.000585270966, -0.00294235584], to: [-0.00282880967, -0.0142213866]}
  - {type: line, from: [0.000585270966, -0.00294235584], to: [0.00282880967, -0.0142213866]}
  - {type: line, from: [0.0016667107, -0.00249440884], to: [0.00805576838, -0.0120563094]}
  - {type: line, from: [0.00249440884, -0.0016667107], to: [0.0120563094, -0.00805576838]}
  - {type: line, from: [0.00294235584, -0.000585270966], to: [0.0142213866, -0.00282880967]}
  - {type: line, from: [0.00597110836, 0.000588102842], to: [0.0144301785, 0.00142124853]}
  - {type: line, from: [0.00574164201, 0.00174170806], to: [0.0138756349, 0.00420912782]}
  - {type: line, from: [0.00529152759, 0.00282838042], to: [0.0127878583, 0.00683525268]}
  - {type: line, from: [0.00463806272, 0.0038063597], to: [0.0112086516, 0.00919870262]}
  - {type: line, from: [0.0038063597, 0.00463806272], to: [0.00919870262, 0.0112086516]}
  - {type: line, from: [0.00282838042, 0.00529152759], to: [0.00683525268, 0.0127878583]}
  - {type: line, from: [0.00174170806, 0.00574164201], to: [0.00420912782, 0.0138756349]}
  - {type: line, from: [0.000588102842, 0.00597110836], to: [0.00142124853, 0.0144301785]}
  - {type: line, from: [-0.000588102842, 0.00597110836], to: [-0.00142124853, 0.0144301785]}
  - {type: line, from: [-0.00174170806, 0.00574164201], to: [-0.00420912782, 0.0138756349]}
  - {type: line, from: [-0.00282838042, 0.00529152759], to: [-0.00683525268, 0.0127878583]}
  - {type: line, from: [-0.0038063597, 0.00463806272], to: [-0.00919870262, 0.0112086516]}
  - {type: line, from: [-0.00463806272, 0.0038063597], to: [-0.0112086516, 0.00919870262]}
  - {type: line, from: [-0.00529152759, 0.00282838042], to: [-0.0127878583, 0.00683525268]}
  - {type: line, from: [-0.00574164201, 0.00174170806], to: [-0.0138756349, 0.00420912782]}
  - {type: line, from: [-0.00597110836, 0.000588102842], to: [-0.0144301785, 0.00142124853]}
  - {type: line, from: [-0.00597110836, -0.000588102842], to: [-0.0144301785, -0.00142124853]}
  - {type: line, from: [-0.00574164201, -0.00174170806], to: [-0.0138756349, -0.00420912782]}
  - {type: line, from: [-0.00529152759, -0.00282838042], to: [-0.0127878583, -0.00683525268]}
  - {type: line, from: [-0.00463806272, -0.0038063597], to: [-0.0112086516, -0.00919870262]}
  - {type: line, from: [-0.0038063597, -0.00463806272], to: [-0.00919870262, -0.0112086516]}
  - {type: line, from: [-0.00282838042, -0.00529152759], to: [-0.00683525268, -0.0127878583]}
  - {type: line, from: [-0.00174170806, -0.00574164201], to: [-0.00420912782, -0.0138756349]}
  - {type: line, from: [-0.000588102842, -0.00597110836], to: [-0.00142124853, -0.0144301785]}
  - {type: line, from: [0.000588102842, -0.00597110836], to: [0.00142124853, -0.0144301785]}
  - {type: line, from: [0.00174170806, -0.00574164201], to: [0.00420912782, -0.0138756349]}
  - {type: line, from: [0.00282838042, -0.00529152759], to: [0.00683525268, -0.0127878583]}
  - {type: line, from: [0.0038063597, -0.00463806272], to: [0.00919870262, -0.0112086516]}
  - {type: line, from: [0.00463806272, -0.0038063597], to: [0.0112086516, -0.00919870262]}
  - {type: line, from: [0.00529152759, -0.00282838042], to: [0.0127878583, -0.00683525268]}
  - {type: line, from: [0.00574164201, -0.00174170806], to: [0.0138756349, -0.00420912782]}
  - {type: line, from: [0.00597110836, -0.000588102842], to: [0.0144301785, -0.00142124853]}
