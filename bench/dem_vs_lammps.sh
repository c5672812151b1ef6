#!/usr/bin/env bash
# DEM throughput and physics side by side with LAMMPS (GRANULAR) and LIGGGHTS on the peer case of
# ../shared/bench/dem-peer/: a settled bed of 10,000 polydisperse SS304 spheres, Hertz-Mindlin
# DMT, E = 193 MPa, e = 0.3 (tsuji), mu_s = 0.4, rolling sds mu_r = 0.1, twisting marshall,
# gamma = 0.013 J/m2, dt = 8.7276e-8 s, 3000 steps (bench/dem/peer_10k.toml mirrors in.steel_dense).
# The engines run one after the other on the same machine. Printed per run: particle-steps/s,
# mean coordination number and kinetic energy after the run, peak memory. Also 2 threads / 2 MPI
# ranks on 10k, and 2.5k / 10k / 40k particles on one thread for linearity. Last line:
# ratio_vs_lammps=X (ours / LAMMPS, particle-steps/s, 10k bed, one thread each).
# LIGGGHTS-PUBLIC 3.8 (Debian package liggghts) runs ../shared/bench/dem-peer/in.lig_dense on the
# 10k bed (hertz, tangential history, SJKR, epsd2: similar, not identical physics) beside this
# engine on bench/dem/peer_10k_liggghts.toml, the same laws in this engine's keys, interleaved,
# one thread / one rank, then 2 threads / 2 ranks: ratio_vs_liggghts=X on the last line.
#
# usage: bench/dem_vs_lammps.sh            (STEPS=3000 SIZES="2.5k 10k 40k" to change)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PEER="$ROOT/../shared/bench/dem-peer"
OUT="$ROOT/bench/out/dem"
STEPS=${STEPS:-3000}
SIZES=${SIZES:-"2.5k 10k 40k"}
mkdir -p "$OUT"

if ! command -v lmp >/dev/null 2>&1; then
  echo "installing LAMMPS (Debian package lammps)..." >&2
  apt-get install -y lammps >/dev/null
fi
if ! command -v liggghts >/dev/null 2>&1; then
  echo "installing LIGGGHTS (Debian package liggghts)..." >&2
  apt-get install -y liggghts >/dev/null
fi
cargo build --release -p tribospread >&2
BIN="$ROOT/target/release/tribospread"
python3 "$ROOT/bench/dem/make_beds.py" "$PEER/settled_bed_10k.data" "$OUT" >&2

peak_kb() { grep "Maximum resident set size" "$1" | awk '{print $NF}'; }
cpu_s() { grep -E "User time|System time" "$1" | awk '{s += $NF} END {print s}'; }

ours() { # size threads [scenario template] [tag]
  local size=$1 th=$2 tpl=${3:-$ROOT/bench/dem/peer_10k.toml} tag=${4:-} scn
  scn="$OUT/peer${tag}_$1.toml"
  sed "s|^file = .*|file = \"$OUT/bed_$size.data\"|; s|^steps = .*|steps = $STEPS|" "$tpl" > "$scn"
  local base="$OUT/ours${tag}_${size}_t$th"
  /usr/bin/time -v "$BIN" dem run "$scn" --threads "$th" --json --out "$OUT/run${tag}_${size}_t$th" > "$base.json" 2> "$base.time"
  python3 - "$base.json" "$(peak_kb "$base.time")" "$size" "$th" "$(cpu_s "$base.time")" "${tag#_}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
cpu = float(sys.argv[5])
case = f" case={sys.argv[6]}" if sys.argv[6] else ""
print(f"engine=tribospread{case} size={sys.argv[3]} particles={s['particles']} threads={sys.argv[4]} steps={s['steps']} "
      f"particle_steps_per_s={s['particle_steps_per_s']:.4e} mean_coordination={s['mean_coordination']:.4f} "
      f"kinetic_energy_J={s['kinetic_energy_J']:.6e} peak_memory_MB={int(sys.argv[2])/1024:.1f} wall_s={s['wall_time_s']:.2f} "
      f"particle_steps_per_cpu_s={s['particles'] * s['steps_this_run'] / cpu:.4e}")
PY
}

lammps() { # size ranks
  local size=$1 np=$2 log="$OUT/lammps_${1}_np$2.log" cmd
  cmd=(lmp -in "$PEER/in.steel_dense" -var nrun "$STEPS" -var bed "$OUT/bed_$size.data" -log none)
  if [ "$np" -gt 1 ]; then cmd=(mpirun --allow-run-as-root --oversubscribe -np "$np" "${cmd[@]}"); fi
  (cd "$OUT" && /usr/bin/time -v "${cmd[@]}" > "$log" 2> "$log.time")
  python3 - "$log" "$(peak_kb "$log.time")" "$size" "$np" "$(cpu_s "$log.time")" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
n = tsps = None; last = None; head = None
for i, l in enumerate(lines):
    t = l.split()
    if l.startswith("Performance:"):
        tsps = float(l.split(",")[1].split()[0])
    if t[:2] == ["Step", "Atoms"]:
        head = t
    elif head and len(t) == len(head):
        try:
            last = [float(x) for x in t]
        except ValueError:
            head = None
n = int(last[1])
print(f"engine=lammps size={sys.argv[3]} particles={n} ranks={sys.argv[4]} steps={int(last[0])} "
      f"particle_steps_per_s={tsps * n:.4e} mean_coordination={last[3]:.4f} kinetic_energy_J={last[2]:.6e} "
      f"peak_memory_MB={int(sys.argv[2])/1024:.1f} (per rank) particle_steps_per_cpu_s={n * int(last[0]) / float(sys.argv[5]):.4e}")
PY
}

liggghts() { # ranks (10k bed)
  local np=$1 log="$OUT/liggghts_10k_np$1.log" cmd
  sed 's/^Atoms # sphere/Atoms/' "$OUT/bed_10k.data" > "$OUT/bed_lig.data"
  cmd=(liggghts -in "$PEER/in.lig_dense" -var nrun "$STEPS" -log none)
  if [ "$np" -gt 1 ]; then cmd=(mpirun --allow-run-as-root --oversubscribe -np "$np" "${cmd[@]}"); fi
  (cd "$OUT" && /usr/bin/time -v "${cmd[@]}" > "$log" 2> "$log.time")
  python3 - "$log" "$(peak_kb "$log.time")" "$np" "$(cpu_s "$log.time")" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
loop = None; last = None; head = None
for l in lines:
    t = l.split()
    if l.startswith("Loop time of"):
        loop = (float(t[3]), int(t[8]), int(t[11]))
    if t[:2] == ["Step", "Atoms"]:
        head = t
    elif head and len(t) == len(head):
        try:
            last = [float(x) for x in t]
        except ValueError:
            head = None
sec, steps, n = loop
print(f"engine=liggghts size=10k particles={n} ranks={sys.argv[3]} steps={steps} "
      f"particle_steps_per_s={n * steps / sec:.4e} mean_coordination={last[3]:.4f} kinetic_energy_J={last[2]:.6e} "
      f"peak_memory_MB={int(sys.argv[2])/1024:.1f} (per rank) particle_steps_per_cpu_s={n * steps / float(sys.argv[4]):.4e}")
PY
}

echo "# one thread each, one after the other ($STEPS steps); load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# particle_steps_per_s is wall-clock (what LAMMPS's Performance line reports); particle_steps_per_cpu_s"
echo "# divides by the process's user+system CPU time (start-up included), less sensitive to a shared machine"
declare -A OURS LMP OURSC LMPC
for size in $SIZES; do
  line=$(ours "$size" 1); echo "$line"; OURS[$size]=$(sed 's/.* particle_steps_per_s=\([^ ]*\).*/\1/' <<<"$line"); OURSC[$size]=$(sed 's/.*particle_steps_per_cpu_s=\([^ ]*\).*/\1/' <<<"$line")
  line=$(lammps "$size" 1); echo "$line"; LMP[$size]=$(sed 's/.* particle_steps_per_s=\([^ ]*\).*/\1/' <<<"$line"); LMPC[$size]=$(sed 's/.*particle_steps_per_cpu_s=\([^ ]*\).*/\1/' <<<"$line")
done
echo "# two threads (ours) / two MPI ranks (LAMMPS), 10k"
ours 10k 2
if command -v mpirun >/dev/null 2>&1; then lammps 10k 2; else echo "engine=lammps ranks=2 skipped (no mpirun)"; fi
echo "# linearity: particle-steps/s per size (constant = cost linear in N)"
for size in $SIZES; do echo "size=$size ours=${OURS[$size]} lammps=${LMP[$size]} ours_cpu=${OURSC[$size]} lammps_cpu=${LMPC[$size]}"; done
python3 -c "print(f'ratio_vs_lammps_cpu_time={${OURSC[10k]}/${LMPC[10k]}:.3f}')"
python3 -c "print(f'ratio_vs_lammps={${OURS[10k]}/${LMP[10k]}:.3f}')"
echo "# LIGGGHTS case (in.lig_dense; ours: bench/dem/peer_10k_liggghts.toml), 10k, interleaved"
line=$(ours 10k 1 "$ROOT/bench/dem/peer_10k_liggghts.toml" _lig); echo "$line"
OL=$(sed 's/.* particle_steps_per_s=\([^ ]*\).*/\1/' <<<"$line"); OLC=$(sed 's/.*particle_steps_per_cpu_s=\([^ ]*\).*/\1/' <<<"$line")
line=$(liggghts 1); echo "$line"
LL=$(sed 's/.* particle_steps_per_s=\([^ ]*\).*/\1/' <<<"$line"); LLC=$(sed 's/.*particle_steps_per_cpu_s=\([^ ]*\).*/\1/' <<<"$line")
ours 10k 2 "$ROOT/bench/dem/peer_10k_liggghts.toml" _lig
if command -v mpirun >/dev/null 2>&1; then liggghts 2; else echo "engine=liggghts ranks=2 skipped (no mpirun)"; fi
python3 -c "print(f'ratio_vs_liggghts_cpu_time={$OLC/$LLC:.3f}')"
python3 -c "print(f'ratio_vs_liggghts={$OL/$LL:.3f}')"
