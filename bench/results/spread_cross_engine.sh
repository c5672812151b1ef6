#!/usr/bin/env bash
# Two spreading set-ups (spheres; GA clumps) in this engine and in LAMMPS from the exported deck (1 and 2 MPI
# ranks), all measured by `tribospread measure` (bench/spread_cross_engine.sh; about two minutes
# on two busy cores, most of it LAMMPS on 2 ranks).
source "$(dirname "$0")/_lib.bash"
echo "## Spreading across engines: this engine and LAMMPS on the exported deck"
echo
echo "\`bash bench/spread_cross_engine.sh\` (\`tribospread spread --scenario"
echo "data/spread/scenarios/tiny_spheres.toml --out ours --dumps\`; \`tribospread spread --scenario"
echo "data/spread/scenarios/tiny_spheres.toml --export lammps deck\` then \`bash deck/run.sh N\`;"
echo "each folder measured by \`tribospread measure DIR --scenario"
echo "data/spread/scenarios/tiny_spheres.toml --json\`). The engines share the pile, walls, blade"
echo "motion, gate, phases and contact laws (Hertz–Mindlin DMT with the scaled surface energy, no"
echo "rolling resistance); they integrate differently, so a 200-sphere spread agrees in its"
echo "averages, not particle by particle. Particle-steps/s: spheres × steps / wall time of the whole"
echo "run command, dumps included; the runs follow one another on the same machine. Two MPI ranks"
echo "on two cores that other work also uses (the load average above) measure that contention as"
echo "much as LAMMPS: Open MPI's ranks poll while they wait."
echo
bash "$ROOT/bench/spread_cross_engine.sh"
echo
echo "The same with GA's shape mix as multi-sphere clumps (\`data/spread/scenarios/tiny_clumps.toml\`:"
echo "150 bodies, members damped with the body's mass, \`clump_mass = \"body\"\`, as LAMMPS does for"
echo "rigid bodies), each clump a \`fix rigid/small\` body in the deck with this engine's mass, centre"
echo "and inertia (\`SCN=data/spread/scenarios/tiny_clumps.toml bash bench/spread_cross_engine.sh\`):"
echo
SCN="$ROOT/data/spread/scenarios/tiny_clumps.toml" OUT="$ROOT/bench/out/spread_cross_engine_clumps" \
  bash "$ROOT/bench/spread_cross_engine.sh"
