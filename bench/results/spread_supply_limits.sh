#!/usr/bin/env bash
# PREP, P-cohesion and GA laid on the bare plate from an ample pile with the cohesion scaling
# `washino_limits` (Washino's γ_sim in the normal force, the physical pull-off in the sliding,
# twisting and rolling limits): the set-up of the presets from an ample pile, with the scaling
# that came closest to the physical modulus on the cohesive heap and the small spread; then GA and
# PREP again at a four times stiffer softened modulus (GA trips the overlap guard at 5 MPa).
source "$(dirname "$0")/_lib.bash"
# the study exits 1 when a run failed (GA's runs at 5 MPa do; each is a row of its table) and 2
# when it could not run: only the first is this section's result
tolerate_failed_runs() { local rc=$?; [ "$rc" -eq 1 ] || exit "$rc"; }
PRESETS=${PRESETS:-"p-cohesion prep ga"}
SEEDS=${SEEDS:-"1 2 3"}
echo "## Spreading: the cohesive presets from an ample pile with the physical pull-off in the friction limits"
echo
echo "\`COHESION_SCALING=washino_limits PRESETS=\"$PRESETS\" SEEDS=\"$SEEDS\" bash bench/spread_presets_supply.sh\`:"
echo "the set-up of \"Spreading: the paper's presets from an ample pile, on the bare plate\" (quick"
echo "scale, each preset with its clumps, 0.5 mm between glass walls, E_sim 5 MPa, the travel 5 mm, a"
echo "pile of 4500 bodies, the packing window beyond the initial pile's footprint, 2.9–5.0 mm) with"
echo "\`[domain] cohesion_scaling = \"washino_limits\"\` in place of the default \`washino\`: the normal"
echo "DMT attraction keeps Washino's γ_sim = γ (E*_sim/E*)^(2/5), and the Coulomb limits of the"
echo "sliding, twisting and rolling springs count the physical pull-off (on the cohesive heap and the"
echo "small spread the treatment closest to the physical modulus, sections \"Cohesion that survives"
echo "softening\"). P-cohesion and GA carry γ = 0.013 J/m², PREP 0.0005 J/m² (its limits barely"
echo "change: the control). Electrostatics off. The paper's column is its simulated packing at 193 GPa;"
echo "the measured column the paper's powder beds. A run that fails is listed with the last line of its"
echo "error, kept in the study's record beside the finished runs' summaries."
echo
COHESION_SCALING=washino_limits PRESETS="$PRESETS" SEEDS="$SEEDS" BIN="$BIN" \
  OUT="${LSUPPLY_OUT:-$WORK/supply_limits}" \
  KEEP="$ROOT/bench/results/runs/spread_supply_limits" bash "$ROOT/bench/spread_presets_supply.sh" || tolerate_failed_runs
STIFF_PRESETS=${STIFF_PRESETS:-"prep ga"}
STIFF_SEEDS=${STIFF_SEEDS:-"1 2"}
echo
echo "### At E_sim 20 MPa"
echo
echo "\`SIM_E=2e7 COHESION_SCALING=washino_limits PRESETS=\"$STIFF_PRESETS\" SEEDS=\"$STIFF_SEEDS\" bash bench/spread_presets_supply.sh\`:"
echo "the same set-up at a softened modulus of 20 MPa (overlaps at a given force (20/5)^⅔ = 2.5×"
echo "smaller than at 5 MPa, a shorter time step, γ_sim by Washino's rule of the new modulus),"
echo "for GA, which trips the overlap guard at 5 MPa, and PREP at the same modulus to compare it with."
echo
SIM_E=2e7 COHESION_SCALING=washino_limits PRESETS="$STIFF_PRESETS" SEEDS="$STIFF_SEEDS" BIN="$BIN" \
  OUT="${LSUPPLY_STIFF_OUT:-$WORK/supply_limits_20mpa}" \
  KEEP="$ROOT/bench/results/runs/spread_supply_limits_20mpa" bash "$ROOT/bench/spread_presets_supply.sh" || tolerate_failed_runs
