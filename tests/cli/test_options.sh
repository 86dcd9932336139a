# Options: a YAML file equals the same run on the command line, the command
# line overrides the file, help lists every option with default and unit.
source "$(dirname "$0")/lib.sh" "$@"
cat > "$WORK/run.yaml" <<'YAML'
actuator:
  radius: 20e-3
  electrode_radius: 19e-3
  layer_thickness: 50e-6
elastomer:
  model: gent
  jlim: 8
  permittivity: 6.5
voltage:
  max: 2600
  steps: 13
  report: [1300, 2600]
forcemap:
  displacement_steps: 20
plots: false
YAML
"$BIN" cone -options_file "$WORK/run.yaml" -output_dir "$WORK/yaml" > /dev/null || fail "yaml run"
"$BIN" cone -actuator_radius 20e-3 -actuator_electrode_radius 19e-3 -actuator_layer_thickness 50e-6 \
  -elastomer_model gent -elastomer_jlim 8 -elastomer_permittivity 6.5 -voltage_max 2600 \
  -voltage_steps 13 -voltage_report 1300,2600 -forcemap_displacement_steps 20 -plots 0 \
  -output_dir "$WORK/cli" > /dev/null || fail "command-line run"
for f in apex.csv profile_1300V.csv profile_2600V.csv forcemap.csv; do
  cmp -s "$WORK/yaml/$f" "$WORK/cli/$f" && pass || fail "$f differs between YAML and command line"
done
[ "$(wc -l < "$WORK/yaml/apex.csv")" -eq 15 ] && pass || fail "yaml voltage_steps"
[ ! -e "$WORK/yaml/apex.png" ] && pass || fail "plots: false"
# the command line wins over the file
"$BIN" cone -options_file "$WORK/run.yaml" -voltage_steps 4 -output_dir "$WORK/over" > /dev/null || fail "override run"
[ "$(wc -l < "$WORK/over/apex.csv")" -eq 6 ] && pass || fail "command line does not override"
# the paper example reproduces the defaults
"$BIN" cone -options_file "$SRC/examples/paper.yaml" -plots 0 -output_dir "$WORK/paper" > /dev/null || fail "paper.yaml"
"$BIN" cone -plots 0 -output_dir "$WORK/default" > /dev/null || fail "defaults"
cmp -s "$WORK/paper/apex.csv" "$WORK/default/apex.csv" && pass || fail "paper.yaml differs from defaults"

"$BIN" help > "$WORK/help" && grep -q "^  cone" "$WORK/help" && pass || fail "demorph help"
"$BIN" cone -help > "$WORK/chelp" || fail "cone -help exit"
# every command's help runs and ends with its last option group
for c in cone simulate fit-material fit-permittivity curvature; do
  "$BIN" $c -help > "$WORK/help_$c" 2>&1 && grep -q "default:" "$WORK/help_$c" && pass || fail "$c -help: $(tail -2 "$WORK/help_$c")"
done
grep -q -- "-support " "$WORK/help_simulate" && grep -q -- "-continuation_pseudo_steps " "$WORK/help_simulate" && pass || fail "simulate -help lacks the new options"
grep -q -- "-fit_fe_steps " "$WORK/help_fit-permittivity" && grep -q -- "-mesh_radial_size " "$WORK/help_fit-permittivity" && pass || fail "fit-permittivity -help lacks the fe options"
for o in actuator_radius actuator_electrode_radius actuator_layers actuator_active_layers \
  actuator_layer_thickness elastomer_model elastomer_shear_modulus elastomer_bulk_ratio \
  elastomer_jlim elastomer_permittivity rings_count rings_width rings_height rings_profile \
  rings_shear_modulus voltage_max voltage_steps voltage_report forcemap_voltage_max \
  forcemap_voltage_steps forcemap_displacement_max forcemap_displacement_steps output_dir; do
  grep -q -- "-$o " "$WORK/chelp" && pass || fail "cone -help lacks -$o"
done
grep -A1 -- "-actuator_radius " "$WORK/chelp" | grep -q "default: 15.5e-3  unit: m" && pass || fail "help default/unit"
"$BIN" version | grep -q "^demorph [0-9]" && pass || fail "version"
finish
