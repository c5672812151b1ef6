#!/usr/bin/env bash
# The paper's whole experiment (20 g) as a DEM run: particles, steps, particle-steps and the
# projected wall time per engine, from per-core rates measured here on the peer bed (a short
# bench/dem_vs_lammps.sh at 10k spheres, 1000 steps; about a minute).
source "$(dirname "$0")/_lib.bash"
echo "## The whole experiment on a cluster: cost of 20 g of powder"
echo
echo "Rates: \`SIZES=10k STEPS=1000 bash bench/dem_vs_lammps.sh\` (the peer bed, one thread or rank"
echo "each; particle-steps per CPU second; LIGGGHTS runs its own case of the same bed, hertz + SJKR +"
echo "epsd2). Projection: \`cargo run --release --example spread_cost -- --rate ENGINE=R ...\` with those"
echo "rates. This engine runs one machine's threads (its sweeps go over MPI, a single run does not),"
echo "so its rows have no cluster columns."
echo
log=$(mktemp)
SIZES=10k STEPS=1000 bash "$ROOT/bench/dem_vs_lammps.sh" > "$log"
echo '```'
grep '^engine=' "$log"
echo '```'
field() { sed -n "s/.*$2=\([^ ]*\).*/\1/p" <<<"$1"; }
o1=$(grep '^engine=tribospread size=10k particles=[0-9]* threads=1' "$log" | head -1)
o2=$(grep '^engine=tribospread size=10k particles=[0-9]* threads=2' "$log" | head -1)
l1=$(grep '^engine=lammps size=10k particles=[0-9]* ranks=1' "$log" | head -1)
l2=$(grep '^engine=lammps size=10k particles=[0-9]* ranks=2' "$log" | head -1)
g1=$(grep '^engine=liggghts size=10k particles=[0-9]* ranks=1' "$log" | head -1)
g2=$(grep '^engine=liggghts size=10k particles=[0-9]* ranks=2' "$log" | head -1)
rm -f "$log"
r_ours=$(field "$o1" particle_steps_per_cpu_s)
r_lmp=$(field "$l1" particle_steps_per_cpu_s)
r_lig=$(field "$g1" particle_steps_per_cpu_s)
speedup=$(python3 -c "print(f'{$(field "$o2" particle_steps_per_s)/$(field "$o1" particle_steps_per_s):.3f}')")
eff_lmp=$(python3 -c "print(f'{$(field "$l2" particle_steps_per_s)/(2*$(field "$l1" particle_steps_per_s)):.2f}')")
eff_lig=$(python3 -c "print(f'{$(field "$g2" particle_steps_per_s)/(2*$(field "$g1" particle_steps_per_s)):.2f}')")
b_ours=$(python3 -c "print(f'{$(field "$o1" peak_memory_MB)*1048576/$(field "$o1" particles):.0f}')")
b_lmp=$(python3 -c "print(f'{$(field "$l1" peak_memory_MB)*1048576/$(field "$l1" particles):.0f}')")
echo
echo "Measured here: two-thread speed-up of this engine $speedup; two-rank parallel efficiency"
echo "(wall-clock rate over twice the one-rank rate, on two cores other work also uses) LAMMPS"
echo "$eff_lmp, LIGGGHTS $eff_lig; peak memory per sphere of the 10k bed (start-up included, an upper"
echo "bound) $b_ours B (this engine) and $b_lmp B (LAMMPS, per rank)."
echo "The cluster columns assume a parallel efficiency of 0.8 on every core count: domain"
echo "decomposition keeps near that while each rank holds well over 10⁴ spheres, which every column"
echo "here does (the smallest share is 2 × 10⁴ per core at 1024 cores). It is not measured beyond"
echo "two ranks on this machine."
echo
cmd=(cargo run --release --quiet --example spread_cost -- --rate "tribospread=$r_ours"
  --rate "lammps=$r_lmp" --rate "liggghts=$r_lig" --bytes "tribospread=$b_ours" --bytes "lammps=$b_lmp"
  --threads-speedup "$speedup" --efficiency 0.8)
echo "\`${cmd[*]}\`:"
echo
(cd "$ROOT" && "${cmd[@]}")
