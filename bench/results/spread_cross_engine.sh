#!/usr/bin/env bash
# Three small spreading set-ups (spheres with DMT; GA clumps; spheres with SJKR) in this engine and
# in LAMMPS and LIGGGHTS from the exported decks (1 and 2 MPI ranks) where the engine's laws carry
# the set-up, all measured by `tribospread measure` (bench/spread_cross_engine.sh; about five
# minutes on two busy cores, most of it the engines on 2 ranks).
source "$(dirname "$0")/_lib.bash"
echo "## Spreading across engines: this engine, LAMMPS and LIGGGHTS on the exported decks"
echo
echo "\`SCN=FILE bash bench/spread_cross_engine.sh\` (\`tribospread spread --scenario FILE --out ours"
echo "--dumps\`; \`tribospread spread --scenario FILE --export lammps|liggghts deck\` then"
echo "\`bash deck/run.sh N\`; each folder measured by \`tribospread measure DIR --scenario FILE"
echo "--json\`; an engine whose export refuses the set-up is named with the refusal). The engines"
echo "share the pile, walls, blade motion, gate, phases and contact laws (Hertz–Mindlin, no rolling"
echo "resistance; DMT with the scaled surface energy or SJKR); they integrate differently, so a"
echo "spread of a few hundred bodies agrees in its averages, not particle by particle."
echo "Particle-steps/s: spheres × steps / wall time of the whole run command, dumps included; the"
echo "runs follow one another on the same machine. Two MPI ranks on two cores that other work also"
echo "uses (the load average above) measure that contention as much as the engine: Open MPI's ranks"
echo "poll while they wait."
echo
echo "**Spheres, DMT** (\`data/spread/scenarios/tiny_spheres.toml\`):"
echo
SCN="$ROOT/data/spread/scenarios/tiny_spheres.toml" OUT="$ROOT/bench/out/spread_cross_engine" \
  bash "$ROOT/bench/spread_cross_engine.sh"
echo
echo "**GA's shape mix as multi-sphere clumps** (\`data/spread/scenarios/tiny_clumps.toml\`: 150"
echo "bodies, members damped with the body's mass, \`clump_mass = \"body\"\`, as LAMMPS does for rigid"
echo "bodies), each clump a \`fix rigid/small\` body in the LAMMPS deck with this engine's mass,"
echo "centre and inertia:"
echo
SCN="$ROOT/data/spread/scenarios/tiny_clumps.toml" OUT="$ROOT/bench/out/spread_cross_engine_clumps" \
  bash "$ROOT/bench/spread_cross_engine.sh"
echo
echo "**Spheres, SJKR** (\`data/spread/scenarios/tiny_sjkr.toml\`, k_c = 1e5 J/m³):"
echo
SCN="$ROOT/data/spread/scenarios/tiny_sjkr.toml" OUT="$ROOT/bench/out/spread_cross_engine_sjkr" \
  bash "$ROOT/bench/spread_cross_engine.sh"
