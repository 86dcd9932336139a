# demorph design: input checks (exit 2, nothing written, before any FE
# solve). The FE runs are in tests/long/test_design_checks.sh.
source "$(dirname "$0")/lib.sh" "$@"
printf 'r_mm,z_mm\n0,3\n5,2\n10,abc\n15,0\n' > "$WORK/malformed.csv"
printf 'r_mm,z_mm\n0,3\n5,2\n10,1\n20,0\n' > "$WORK/outside.csv"
printf 'r_mm,z_mm\n0,3\n7,1\n15,0\n' > "$WORK/few.csv"
printf 'x,y\n0,3\n5,2\n10,1\n15,0\n' > "$WORK/header.csv"
expect_reject 2 "malformed.csv:4" design -target_profile "$WORK/malformed.csv"
expect_reject 2 "outside.csv:5: r = 20 mm is outside the disk" design -target_profile "$WORK/outside.csv"
expect_reject 2 "few.csv: 3 points; a target profile needs at least 4" design -target_profile "$WORK/few.csv"
expect_reject 2 "needs columns r_mm and z_mm" design -target_profile "$WORK/header.csv"
expect_reject 2 "cannot\|No such" design -target_profile "$WORK/missing.csv"
expect_reject 2 "narrower than the mesh" design -target_shape cap -target_height 3e-3 -design_zones 40
expect_reject 2 "narrower than the mesh" design -target_shape cap -target_height 3e-3 -design_zone_radii 1e-3,1.2e-3,15e-3
expect_reject 2 "must be the electrode radius" design -target_shape cap -target_height 3e-3 -design_zone_radii 5e-3,10e-3
expect_reject 2 "give one of -target_profile" design -target_height 3e-3
expect_reject 2 "not one of cone|cap" design -target_shape dome -target_height 3e-3
expect_reject 2 "not one of layers|voltages" design -target_shape cap -target_height 3e-3 -design_variables zones
expect_reject 2 "target_height" design -target_shape cap
# out of reach: 12 mm at 3 kV (the stack's stretch gives 8.647 mm as a cone)
expect_reject 2 "out of reach at r = .* the largest height reachable is 8.647 mm" design -target_shape cone -target_height 12e-3
expect_reject 2 "out of reach at r = " design -target_shape cap -target_height 4e-3 -design_voltage 1000 -design_variables layers
finish
