#!/usr/bin/env bash
# One blade-spreading case (bench/spread/vs_liggghts.toml: 2000 PREP spheres, Hertz-Mindlin,
# Coulomb friction, EPSD rolling resistance, SJKR cohesion, glass sides) in this engine (1 and 2
# threads) and, exported (`spread --export liggghts`), in LIGGGHTS-PUBLIC 3.8 on 1 and 2 MPI
# ranks; every run measured by `tribospread measure` (the code `spread` measures with): the
# observables side by side and particle-steps per second per core of each.
#
# Runs one after the other on the same machine. Particle-steps/s = spheres x steps of the whole
# run (settle, spread, relax) / wall time of the run's command (this engine: `spread --dumps`,
# its measure phase and outputs included; LIGGGHTS: `bash run.sh N`, its dumps included); per
# core: divided by the threads or ranks. This engine's runs at 1 and 2 threads are the same run
# (bit-identical), so only one column of its observables is printed.
#
# usage: bench/spread_vs_liggghts.sh     (SCN=scenario.toml, BIN=path/to/tribospread to change)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SCN=${SCN:-$ROOT/bench/spread/vs_liggghts.toml}
OUT=${OUT:-$ROOT/bench/out/spread_vs_liggghts}
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
command -v liggghts >/dev/null 2>&1 || {
  echo "bench/spread_vs_liggghts.sh: \`liggghts\` is not on the PATH (Debian package liggghts)" >&2
  exit 2
}
rm -rf "$OUT"
mkdir -p "$OUT"
source "$ROOT/bench/_peer_runs.bash"

"$BIN" spread --scenario "$SCN" --export liggghts "$OUT/deck" >"$OUT/export.txt"
steps=$(sed -n 's/.* \([0-9]*\) steps of .*/\1/p' "$OUT/export.txt")
spheres=$(sed -n 's/.*: \([0-9]*\) spheres, .*/\1/p' "$OUT/export.txt")
cp -r "$OUT/deck" "$OUT/liggghts_np1"
cp -r "$OUT/deck" "$OUT/liggghts_np2"

echo "load average before the runs: $(cut -d' ' -f1-3 /proc/loadavg)"
wall ours_t1 env RAYON_NUM_THREADS=1 "$BIN" spread --scenario "$SCN" --out "$OUT/ours_t1" --dumps --json
wall ours_t2 env RAYON_NUM_THREADS=2 "$BIN" spread --scenario "$SCN" --out "$OUT/ours" --dumps --json
wall liggghts_np1 bash "$OUT/liggghts_np1/run.sh" 1
wall liggghts_np2 bash "$OUT/liggghts_np2/run.sh" 2
echo "load average after the runs: $(cut -d' ' -f1-3 /proc/loadavg)"
for run in ours liggghts_np1 liggghts_np2; do
  "$BIN" measure "$OUT/$run" --scenario "$SCN" --json >"$OUT/$run.measure.json"
done

python3 - "$OUT" "$steps" "$spheres" "$SCN" "$ROOT/bench" <<'PY'
import sys
sys.path.insert(0, sys.argv[5])
from measure_rows import ROWS, load, table, unavailable
out, steps, spheres, scn = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
runs = ["ours", "liggghts_np1", "liggghts_np2"]
names = {"ours": "tribospread", "liggghts_np1": "LIGGGHTS 1 rank", "liggghts_np2": "LIGGGHTS 2 ranks"}
m = load(out, runs)
walls = dict(l.split() for l in open(f"{out}/walls"))
print(f"Scenario `{scn.split('/')[-1]}`: {spheres} spheres, {steps} steps (settle, spread, relax).")
print()
table(m, runs, names, ROWS)
print()
print("| run | cores | wall time [s] | particle-steps/s | particle-steps/s per core |")
print("|---|---:|---:|---:|---:|")
for r, label, cores in [("ours_t1", "tribospread, 1 thread", 1), ("ours_t2", "tribospread, 2 threads", 2),
                        ("liggghts_np1", "LIGGGHTS, 1 MPI rank", 1), ("liggghts_np2", "LIGGGHTS, 2 MPI ranks", 2)]:
    w = float(walls[r])
    ps = spheres * steps / w
    print(f"| {label} | {cores} | {w:.2f} | {ps:.3e} | {ps / cores:.3e} |")
unavailable(m, runs)
PY
