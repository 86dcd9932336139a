# fit-material and fit-permittivity from the command line: recovery of known
# parameters, mean/std over files, column variants, bad input, and the
# cone -> fit-permittivity round trip.
source "$(dirname "$0")/lib.sh" "$@"
# gent_curve MU JLIM FILE [true|force]: noise-free incompressible uniaxial data
gent_curve() {
  awk -v mu="$1" -v J="$2" -v kind="${4:-nominal}" 'BEGIN {
    if (kind == "true") print "stretch,true_stress_Pa,comment";
    else if (kind == "force") print "displacement_m,force_N";
    else print "stretch,nominal_stress_Pa";
    for (i = 0; i < 40; i++) {
      l = 1 + 1.5 * i / 39; g = 1 - (l * l + 2 / l - 3) / J; s = mu * (l - 1 / (l * l)) / g;
      if (kind == "true") printf "%.12g,%.12g,x\n", l, s * l;
      else if (kind == "force") printf "%.12g,%.12g\n", (l - 1) * 0.015, s * 2e-6;
      else printf "%.12g,%.12g\n", l, s;
    } }' > "$3"
}
gent_curve 320e3 5.7 "$WORK/s1.csv"
gent_curve 327e3 5.7 "$WORK/s2.csv"
gent_curve 334e3 5.7 "$WORK/s3.csv"
out="$WORK/fm"
"$BIN" fit-material "$WORK/s1.csv" "$WORK/s2.csv" "$WORK/s3.csv" -fit_model gent -output_dir "$out" > "$WORK/fm.log" 2>&1 || fail "fit-material exited $?: $(tail -3 "$WORK/fm.log")"
[ "$(head -1 "$out/fit.csv")" = "file,model,mu_Pa,mu_stderr_Pa,jlim,jlim_stderr,c2_Pa,c2_stderr_Pa,r2,rms_Pa,bound" ] && pass || fail "fit.csv header"
[ "$(wc -l < "$out/fit.csv")" -eq 6 ] && pass || fail "fit.csv rows"
expect_close mu_file1 "$(sed -n 2p "$out/fit.csv" | cut -d, -f3)" 320e3 0.5
expect_close jlim_file1 "$(sed -n 2p "$out/fit.csv" | cut -d, -f5)" 5.7 1e-5
expect_close mean_mu "$(grep '^mean,' "$out/fit.csv" | cut -d, -f3)" 327e3 0.5
expect_close std_mu "$(grep '^std,' "$out/fit.csv" | cut -d, -f3)" 7000 0.5
expect_close mean_jlim "$(grep '^mean,' "$out/fit.csv" | cut -d, -f5)" 5.7 1e-5
expect_close std_jlim "$(grep '^std,' "$out/fit.csv" | cut -d, -f5)" 0 1e-5
[ -z "$(grep '^mean,' "$out/fit.csv" | cut -d, -f7)" ] && pass || fail "unused c2 not empty"
grep -q "shear_modulus: 327000" "$out/fit.yaml" && grep -q "jlim: 5.7" "$out/fit.yaml" && pass || fail "fit.yaml"
grep -q "^elastomer:" "$WORK/fm.log" && grep -q "model: gent" "$WORK/fm.log" && pass || fail "YAML snippet printed"
head -c 8 "$out/fit.png" | od -An -c | grep -q "P   N   G" && pass || fail "fit.png"
# the fitted YAML drives the solvers
"$BIN" cone -options_file "$out/fit.yaml" -plots 0 -output_dir "$WORK/fromfit" > /dev/null && pass || fail "fit.yaml not usable by cone"
# true stress, and force/displacement with specimen geometry
gent_curve 327e3 5.7 "$WORK/t.csv" true
"$BIN" fit-material "$WORK/t.csv" -plots 0 -output_dir "$WORK/ft" > /dev/null || fail "true stress fit"
expect_close mu_true "$(sed -n 2p "$WORK/ft/fit.csv" | cut -d, -f3)" 327e3 0.5
gent_curve 327e3 5.7 "$WORK/f.csv" force
"$BIN" fit-material "$WORK/f.csv" -specimen_area 2e-6 -gauge_length 0.015 -plots 0 -output_dir "$WORK/ff" > /dev/null || fail "force fit"
expect_close mu_force "$(sed -n 2p "$WORK/ff/fit.csv" | cut -d, -f3)" 327e3 0.5
# ring acrylic: neo-Hookean on the first 1 % only
awk 'BEGIN { print "stretch,nominal_stress_Pa"; for (i = 0; i <= 50; i++) { l = 1 + 0.001 * i;
  s = 136e6 * (l - 1 / (l * l)); if (l > 1.0105) s = 0.5 * s; printf "%.12g,%.12g\n", l, s } }' > "$WORK/ring.csv"
"$BIN" fit-material "$WORK/ring.csv" -fit_model neohookean -fit_strain_max 0.01 -fit_target rings -output_dir "$WORK/fr" > "$WORK/fr.log" 2>&1 || fail "ring fit"
expect_close mu_ring "$(sed -n 2p "$WORK/fr/fit.csv" | cut -d, -f3)" 136e6 100
grep -q "^rings:" "$WORK/fr/fit.yaml" && pass || fail "rings yaml"

# bad input
printf 'stretch,force\n1,2\n1.1,3\n' > "$WORK/nocol.csv"
expect_reject 2 "needs a column stretch" fit-material "$WORK/nocol.csv"
printf 'stretch,nominal_stress_Pa\n1,0\n1.1,3e4\nx2,5\n' > "$WORK/nonnum.csv"
expect_reject 2 "nonnum.csv:4: column 1 (stretch): 'x2' is not a number" fit-material "$WORK/nonnum.csv"
printf 'stretch,nominal_stress_Pa\n1,0\n1.1,3e4\n' > "$WORK/few.csv"
expect_reject 2 "needs at least 3" fit-material "$WORK/few.csv" -fit_model gent
printf 'stretch,nominal_stress_Pa\n1,0\n-1.1,3e4\n1.2,5e4\n1.3,7e4\n' > "$WORK/neg.csv"
expect_reject 2 "neg.csv:3: stretch must be > 0" fit-material "$WORK/neg.csv"
printf 'stretch,nominal_stress_Pa\n1,0\n1.1,3e4,7\n' > "$WORK/ragged.csv"
expect_reject 2 "ragged.csv:3: 3 fields" fit-material "$WORK/ragged.csv"
expect_reject 2 "specimen_area" fit-material "$WORK/f.csv" -gauge_length 0.015
expect_reject 2 "cannot read" fit-material "$WORK/missing.csv"
expect_reject 2 "at least one CSV" fit-material
expect_reject 2 "not one of" fit-material "$WORK/s1.csv" -fit_model ogden
expect_reject 2 "fit_target rings" fit-material "$WORK/s1.csv" -fit_target rings

# permittivity round trip: eps_r = 8 -> cone -> fit recovers it
"$BIN" cone -plots 0 -output_dir "$WORK/cone" > /dev/null || fail "cone"
"$BIN" fit-permittivity "$WORK/cone/apex.csv" -elastomer_permittivity 5 -output_dir "$WORK/fp" > "$WORK/fp.log" 2>&1 || fail "fit-permittivity: $(tail -3 "$WORK/fp.log")"
expect_close permittivity "$(awk '/^permittivity:/ {print $2}' "$WORK/fp/permittivity.txt")" 8 0.04
expect_close permittivity_exact "$(awk '/^permittivity:/ {print $2}' "$WORK/fp/permittivity.txt")" 8 1e-5
grep -q "^permittivity_stderr: " "$WORK/fp/permittivity.txt" && pass || fail "stderr line"
grep -q "permittivity: 8" "$WORK/fp.log" && pass || fail "YAML snippet"
for p in fit_apex fit_residual; do
  head -c 8 "$WORK/fp/$p.png" | od -An -c | grep -q "P   N   G" && pass || fail "$p.png"
done
"$BIN" fit-permittivity "$WORK/cone/apex.csv" -fit_parameter shear_modulus -elastomer_shear_modulus 200e3 -plots 0 -output_dir "$WORK/fpm" > /dev/null || fail "fit shear modulus"
expect_close shear_modulus "$(awk '/^shear_modulus_Pa:/ {print $2}' "$WORK/fpm/permittivity.txt")" 327e3 1
expect_reject 2 "fits the permittivity only" fit-permittivity "$WORK/cone/apex.csv" -fit_backend fe -fit_parameter shear_modulus
expect_reject 2 "fit_fe_scale_max" fit-permittivity "$WORK/cone/apex.csv" -fit_backend fe -fit_fe_scale_max 0.5
expect_reject 2 "mesh_ring_elements" fit-permittivity "$WORK/cone/apex.csv" -fit_backend fe -mesh_ring_elements 2
expect_reject 2 "needs columns voltage_V and apex_mm" fit-permittivity "$WORK/s1.csv"
printf 'voltage_V,apex_mm\n0,0\n1000,2.4\n' > "$WORK/one.csv"
expect_reject 2 "at least 2" fit-permittivity "$WORK/one.csv"
finish
