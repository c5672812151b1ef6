#!/usr/bin/env bash
# Electrostatics inside the spreading simulation at the paper's oxide data: a 400-particle
# scenario (0.5 mm wide, 1.5 mm travel), electrostatics off for seeds 1-4 and on (with
# --compare-off) for seed 1, for PREP and GA; the change on - off in units of the seed-to-seed sd.
source "$(dirname "$0")/_lib.bash"
echo "## Electrostatics in spreading"
echo
echo "Scenario \`base.toml\` (400 spheres, 0.5 mm wide, 1.5 mm travel, quick-scale modulus 5 MPa):"
echo "\`for s in 1 2 3 4; do tribospread spread --scenario base.toml --seed \$s --json; done\` and"
echo "\`tribospread spread --scenario base.toml --seed 1 --electrostatics on --compare-off --json\`."
echo
for p in prep ga; do
  cat >"$WORK/$p.toml" <<TOML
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
[measure]
mass_flow_bin_s = 1e-3
TOML
  for s in 1 2 3 4; do
    "$BIN" spread --scenario "$WORK/$p.toml" --seed "$s" --json >"$WORK/${p}_off_$s.json"
  done
  "$BIN" spread --scenario "$WORK/$p.toml" --seed 1 --electrostatics on --compare-off --json \
    --out "$WORK/${p}_on" >"$WORK/${p}_on.json"
done
python3 "$ROOT/bench/results/spread_electrostatics.py" "$WORK"
