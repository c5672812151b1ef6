#!/usr/bin/env bash
# One blade-spreading case (2000 spheres, EPSD rolling, SJKR cohesion) in this engine and in
# LIGGGHTS from the exported deck (1 and 2 MPI ranks), all measured by `tribospread measure`
# (bench/spread_vs_liggghts.sh; about six minutes on two busy cores).
source "$(dirname "$0")/_lib.bash"
echo "## Spreading against LIGGGHTS: this engine and LIGGGHTS-PUBLIC 3.8 on the exported deck"
echo
echo "\`bash bench/spread_vs_liggghts.sh\` (\`tribospread spread --scenario"
echo "bench/spread/vs_liggghts.toml --out ours --dumps\` at 1 and 2 threads; \`tribospread spread"
echo "--scenario bench/spread/vs_liggghts.toml --export liggghts deck\` then \`bash deck/run.sh N\`;"
echo "each folder measured by \`tribospread measure DIR --scenario bench/spread/vs_liggghts.toml"
echo "--json\`). The engines share the pile, walls, blade motion, phases and contact laws"
echo "(Hertz–Mindlin with the restitution's dashpot, Coulomb friction, EPSD rolling resistance with"
echo "Ai et al.'s stiffness, SJKR cohesion); they differ where LIGGGHTS' laws do (docs/dem.md,"
echo "\"Export to LIGGGHTS\": the tangential and rolling dashpots, the Coulomb limits with the normal"
echo "dashpot), and they integrate differently, so the spread agrees in its averages, not particle by"
echo "particle. Particle-steps/s: spheres × steps / wall time of the whole run command, dumps"
echo "included; per core: divided by the threads or MPI ranks; the runs follow one another on the"
echo "same machine, which other work also uses (the load averages printed)."
echo
bash "$ROOT/bench/spread_vs_liggghts.sh"
