# Four lobes (the paper's Fig. 6, four sets of ring segments), on the paper's
# actuator:
#   demorph simulate -options_file examples/paper.yaml -dimension 3 \
#     -stiffeners_file examples/segments.yaml
# Printable lines: 200 um wide, 50 um high circular-segment profile, the
# paper's stiffener material. Lengths in m, angles in degrees.
#
# Four sets, one per quadrant, centred 6.5 mm from the disk centre at 45, 135,
# 225 and 315 degrees. Each set is 5 concentric arcs of radius 0.8, 1.6, 2.4,
# 3.2 and 4.0 mm around its own centre, sweeping 240 degrees and open
# (120 degrees) towards the disk centre. The sets do not touch: neighbouring
# centres are 9.19 mm apart, more than two outer radii and a width (8.2 mm);
# the farthest point is at r = 10.5 mm, well inside the 15 mm electrode.
#
# What it should do: inside each set the arcs block hoop growth as the
# paper's rings do, so each set rises into a small cone around its own
# centre, while the elastomer between the sets grows freely in every
# direction. Expect four lobes: four local maxima of the height near the set
# centres (r ~ 6.5 mm at 45 + 90 k degrees), each a few tenths of the height a
# 4 mm cone would reach (~ 4 mm sqrt(lambda^2 - 1), 1.3 mm for a 5 % radial
# stretch), the open side of each set lower. Symmetric about y = 0 and x = 0
# (-symmetry quarter). Computed at 2.5 kV (docs/validation.md): four lobes,
# 2.5 mm high at r = 7.2 mm, 0.6 mm above the saddles between them.
width: 200e-6
height: 50e-6
profile: segment
curves:
  # set 1: centre at 45 degrees
  - {type: arc, center: [4.59619408e-3, 4.59619408e-3], radius: 0.8e-3, start_deg: -75, end_deg: 165}
  - {type: arc, center: [4.59619408e-3, 4.59619408e-3], radius: 1.6e-3, start_deg: -75, end_deg: 165}
  - {type: arc, center: [4.59619408e-3, 4.59619408e-3], radius: 2.4e-3, start_deg: -75, end_deg: 165}
  - {type: arc, center: [4.59619408e-3, 4.59619408e-3], radius: 3.2e-3, start_deg: -75, end_deg: 165}
  - {type: arc, center: [4.59619408e-3, 4.59619408e-3], radius: 4e-3, start_deg: -75, end_deg: 165}
  # set 2: centre at 135 degrees
  - {type: arc, center: [-4.59619408e-3, 4.59619408e-3], radius: 0.8e-3, start_deg: 15, end_deg: 255}
  - {type: arc, center: [-4.59619408e-3, 4.59619408e-3], radius: 1.6e-3, start_deg: 15, end_deg: 255}
  - {type: arc, center: [-4.59619408e-3, 4.59619408e-3], radius: 2.4e-3, start_deg: 15, end_deg: 255}
  - {type: arc, center: [-4.59619408e-3, 4.59619408e-3], radius: 3.2e-3, start_deg: 15, end_deg: 255}
  - {type: arc, center: [-4.59619408e-3, 4.59619408e-3], radius: 4e-3, start_deg: 15, end_deg: 255}
  # set 3: centre at 225 degrees
  - {type: arc, center: [-4.59619408e-3, -4.59619408e-3], radius: 0.8e-3, start_deg: 105, end_deg: 345}
  - {type: arc, center: [-4.59619408e-3, -4.59619408e-3], radius: 1.6e-3, start_deg: 105, end_deg: 345}
  - {type: arc, center: [-4.59619408e-3, -4.59619408e-3], radius: 2.4e-3, start_deg: 105, end_deg: 345}
  - {type: arc, center: [-4.59619408e-3, -4.59619408e-3], radius: 3.2e-3, start_deg: 105, end_deg: 345}
  - {type: arc, center: [-4.59619408e-3, -4.59619408e-3], radius: 4e-3, start_deg: 105, end_deg: 345}
  # set 4: centre at 315 degrees
  - {type: arc, center: [4.59619408e-3, -4.59619408e-3], radius: 0.8e-3, start_deg: 195, end_deg: 435}
  - {type: arc, center: [4.59619408e-3, -4.59619408e-3], radius: 1.6e-3, start_deg: 195, end_deg: 435}
  - {type: arc, center: [4.59619408e-3, -4.59619408e-3], radius: 2.4e-3, start_deg: 195, end_deg: 435}
  - {type: arc, center: [4.59619408e-3, -4.59619408e-3], radius: 3.2e-3, start_deg: 195, end_deg: 435}
  - {type: arc, center: [4.59619408e-3, -4.59619408e-3], radius: 4e-3, start_deg: 195, end_deg: 435}
