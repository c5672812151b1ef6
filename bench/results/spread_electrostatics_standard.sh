#!/usr/bin/env bash
# Electrostatics off against on at the standard scale with the conductor model, PREP (GA:
# spread_electrostatics_standard_ga.sh). Up to an hour per run, resumable: ES_STD_OUT keeps the
# runs' folders and checkpoints; the finished runs' summaries are kept in
# bench/results/runs/spread_electrostatics_standard/ and not re-run.
source "$(dirname "$0")/_lib.bash"
PRESETS=${PRESETS:-"prep"}
SEEDS=${SEEDS:-"1 2"}
echo "## Spreading: ${ES_STD_TITLE:-electrostatics off against on at the standard scale}"
echo
echo "\`PRESETS=\"$PRESETS\" SEEDS=\"$SEEDS\" bash bench/spread_electrostatics_standard.sh\`: each run"
echo "\`tribospread spread --preset P --scale standard --seed S [--electrostatics on] --json\`, one"
echo "thread (a run resumed on a freer machine may use two: the result does not depend on the"
echo "thread count), checkpointed every 300 s of wall time and resumed after a kill. The standard scale: 6000"
echo "bodies with their shape mix as multi-sphere clumps, 1 mm between glass walls, 5 mm of travel,"
echo "E_sim 5 MPa with the cohesion scaling (γ and the in-contact electrostatic attractions scaled by"
echo "the same factor; the long-range Coulomb force is not). With electrostatics on: the conductor"
echo "charge model (metal cores under the oxide films, relaxation to ΔV = V_c through the film"
echo "conductance at the pressed cell's load), V_c = 0.5 V against the steel plate and blade (assumed,"
echo "\`data/contact_potentials.toml\`), none between particles of one powder, the near field of"
echo "conducting cores across the films and their induced dipoles. The second table: per"
echo "measurement the change on − off with its standard error, and in units of the seed sd pooled"
echo "over both modes (two independent realisations differ by √2 sd on average; with two seeds per"
echo "mode the pooled sd has two degrees of freedom, so a |z| below about 3 is no effect that these"
echo "runs can show). A row \"not run\" or \"not finished\" is a run this table does not"
echo "have: its verdict is not made. Wall time is that of the run's last segment: a resumed run"
echo "counts only what it computed after its resume."
echo
PRESETS="$PRESETS" SEEDS="$SEEDS" BIN="$BIN" OUT="${ES_STD_OUT:-$WORK/es-std}" \
  KEEP="$ROOT/bench/results/runs/spread_electrostatics_standard" \
  bash "$ROOT/bench/spread_electrostatics_standard.sh"
