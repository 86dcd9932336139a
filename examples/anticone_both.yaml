# Anticone with the radial ribs printed on both faces of the sheet (the
# paper's Fig. 6, radial stiffeners), on the paper's actuator:
#   demorph simulate -options_file examples/paper.yaml -dimension 3 \
#     -symmetry quarter -stiffeners_file examples/anticone_both.yaml \
#     -voltage_max 3000 -imperfection_amplitude 5e-6 -imperfection_mode 4
# The same 16 ribs as examples/anticone.yaml (200 x 50 um circular-segment
# lines every 22.5 degrees from r = 2 mm to r = 14.5 mm), each printed on
# the top and on the bottom face (face: both), the two prints aligned.
#
# Why both faces: a rib on one face holds only that face, and the sheet
# curls along the rib like a bilayer (examples/anticone.yaml gives a wavy
# dome). A rib on each face holds the sheet's radial stretch through the
# whole thickness without bending it, which is the state the paper
# describes: no radial growth, free hoop growth, more circumference than a
# plane at every radius. The flat sheet then carries hoop compression until
# it buckles out of its plane into waves: negative Gaussian curvature away
# from the centre (docs/validation.md, "Fig. 6 designs"). The flat sheet
# turns unstable at 2-2.25 kV; a perfect sheet stays on the unstable flat
# branch, so pick the mode with a small lift of the reference sheet: with
# 4 waves (above) the path is stable throughout and ends, at 3 kV, in the
# lowest state found: 4 waves of 0.75 mm (half crest-to-trough on
# r = 8 mm, mesh-converged), median K < 0 over 3 < r < 12 mm, total
# curvature -0.9 to -1.0 over r < 10 mm. With the rim free (-support
# centre, -continuation arclength -continuation_switch auto, no
# imperfection) the flat sheet buckles at 829 V into the paper's two-fold
# saddle, stable and the lowest state at 3 kV (cos 2 theta of 2.6 mm on
# r = 8 mm; docs/validation.md, "The free-rim anticone"). Symmetric about
# y = 0 and x = 0 (-symmetry quarter).
width: 200e-6
height: 50e-6
profile: segment
face: both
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
