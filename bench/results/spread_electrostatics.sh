#!/usr/bin/env bash
# Electrostatics inside the spreading simulation at the paper's oxide data: a 400-particle
# scenario (0.5 mm wide, 1.5 mm travel), electrostatics off for seeds 1-4 and on for seeds 1-2,
# for PREP and GA, under the default cohesion scaling and with it off; the change on - off of
# each seed in units of the seed-to-seed sd.
source "$(dirname "$0")/_lib.bash"
echo "## Electrostatics in spreading"
echo
echo "Scenario \`base.toml\` (400 spheres, 0.5 mm wide, 1.5 mm travel, quick-scale modulus 5 MPa):"
echo "\`for s in 1 2 3 4; do tribospread spread --scenario base.toml --seed \$s --json; done\` and"
echo "\`for s in 1 2; do tribospread spread --scenario base.toml --seed \$s --electrostatics on --json; done\`;"
echo "the second pair of tables adds \`cohesion_scaling = \"off\"\` to the scenario's \`[domain]\`."
echo
for v in washino off; do
  for p in prep ga; do
    extra=""
    if [ "$v" = off ]; then extra='cohesion_scaling = "off"'; fi
    cat >"$WORK/${v}_$p.toml" <<TOML
preset = "$p"
scale = "quick"
[powder]
shape = "spheres"
[domain]
width_m = 0.5e-3
travel_m = 1.5e-3
pile_length_m = 0.8e-3
pile_height_m = 1.0e-3
pile_particles = 400
settle_time_s = 0.005
frames = 2
$extra
[measure]
mass_flow_bin_s = 1e-3
TOML
    for s in 1 2 3 4; do
      "$BIN" spread --scenario "$WORK/${v}_$p.toml" --seed "$s" --json >"$WORK/${v}_${p}_off_$s.json"
    done
    for s in 1 2; do
      "$BIN" spread --scenario "$WORK/${v}_$p.toml" --seed "$s" --electrostatics on --json \
        --out "$WORK/${v}_${p}_on_$s" >"$WORK/${v}_${p}_on_$s.json"
    done
  done
  if [ "$v" = washino ]; then
    echo "**Cohesion scaling on** (the default: DMT's γ and the in-contact electrostatic attractions"
    echo "× (E*_sim/E*)^(2/5) = 0.0146):"
  else
    echo "**Cohesion scaling off** (the physical γ and the unscaled attractions at 5 MPa):"
  fi
  echo
  python3 "$ROOT/bench/results/spread_electrostatics.py" "$WORK" "$v"
  echo
done
