# Oblique cone (the paper's Fig. 6, non-concentric rings), on the paper's
# actuator: run with the actuator, elastomer and voltage of examples/paper.yaml,
#   demorph simulate -options_file examples/paper.yaml -dimension 3 \
#     -stiffeners_file examples/oblique.yaml
# Printable lines: 200 um wide, 50 um high circular-segment profile, the
# paper's stiffener material (136 MPa). Lengths in m.
#
# 14 rings, ring k (k = 1..14) of radius 15/14 k mm centred at
# x = 4 (1 - k/14) mm, y = 0: the rings stay nested and touch no one (closest
# approach 0.79 mm, on the +x side), the outermost is the paper's 15 mm ring
# on the electrode edge. On the +x side the rings are 11/14 mm apart, on the
# -x side 19/14 mm; the innermost ring sits 4 mm off the centre at +x.
#
# What it should do: the rings do not stretch, so, as with concentric rings,
# the elastomer between them expands across them (by the pure-shear stretch
# lambda) and the sheet rises into a cone; but the gaps are narrower on +x
# (11/14 mm) than on -x (19/14 mm). To first order in that difference each
# gap fixes only a sum: ring k's centre c_k (from the rim ring's) and the
# tilt a_k of its plane (half the height difference of its -x and +x sides)
# obey c_k + sqrt(lambda^2 - 1) a_k = lambda^2 c0_k, c0_k = 4 (1 - k/14) mm.
# With horizontal rings (a = 0) that is the oblique circular cone whose apex
# lies over x = 4 lambda^2 mm (4.6 mm at 2.5 kV) at height
# sqrt(241 lambda^2 - 225 - 16 lambda^4) mm (5.6 mm); tilting the rings
# (-x side higher) moves the highest point back towards the centre. The
# pattern is mirror-symmetric about y = 0 (-symmetry half), not about x = 0.
# Computed at 2.5 kV (docs/validation.md, "Fig. 6 designs"): the relation
# holds to 1 % on rings 3-13 on every mesh and voltage tried; the centres
# carry 86-95 % of it and the tilt the rest, so the innermost ring's centre
# is at 4.09 mm (4.28 mm for horizontal rings) and the highest point, on
# its -x side, at 2.6-2.8 mm; height 5.64 mm.
width: 200e-6
height: 50e-6
profile: segment
curves:
  - {type: circle, center: [3.71428571e-3, 0], radius: 1.07142857e-3}
  - {type: circle, center: [3.42857143e-3, 0], radius: 2.14285714e-3}
  - {type: circle, center: [3.14285714e-3, 0], radius: 3.21428571e-3}
  - {type: circle, center: [2.85714286e-3, 0], radius: 4.28571429e-3}
  - {type: circle, center: [2.57142857e-3, 0], radius: 5.35714286e-3}
  - {type: circle, center: [2.28571429e-3, 0], radius: 6.42857143e-3}
  - {type: circle, center: [2e-3, 0], radius: 7.5e-3}
  - {type: circle, center: [1.71428571e-3, 0], radius: 8.57142857e-3}
  - {type: circle, center: [1.42857143e-3, 0], radius: 9.64285714e-3}
  - {type: circle, center: [1.14285714e-3, 0], radius: 10.7142857e-3}
  - {type: circle, center: [0.857142857e-3, 0], radius: 11.7857143e-3}
  - {type: circle, center: [0.571428571e-3, 0], radius: 12.8571429e-3}
  - {type: circle, center: [0.285714286e-3, 0], radius: 13.9285714e-3}
  - {type: circle, center: [0e-3, 0], radius: 15e-3}
