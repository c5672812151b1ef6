#!/usr/bin/env bash
# One spreading set-up in this engine and, exported (`spread --export lammps|liggghts`), in
# LAMMPS (GRANULAR) and LIGGGHTS-PUBLIC on 1 and 2 MPI ranks where the engine's laws carry it
# (an engine whose export refuses the set-up is listed with the refusal); every run measured by
# `tribospread measure` (the code `spread` measures with): the observables side by side and
# particle-steps per second of each.
#
# Runs one after the other on the same machine. Particle-steps/s = spheres x steps of the whole
# run (settle, spread, relax) / wall time of the run's command (this engine: `spread --dumps`,
# its measure phase and outputs included; LAMMPS and LIGGGHTS: `bash run.sh N`, their dumps
# included).
#
# usage: bench/spread_cross_engine.sh     (SCN=scenario.toml, BIN=path/to/tribospread to change)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SCN=${SCN:-$ROOT/data/spread/scenarios/tiny_spheres.toml}
OUT=${OUT:-$ROOT/bench/out/spread_cross_engine}
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
rm -rf "$OUT"
mkdir -p "$OUT"
source "$ROOT/bench/_peer_runs.bash"

# each engine whose laws carry the scenario: its deck, or the one-line refusal in $OUT/ENGINE.refused
runs="ours"
: >"$OUT/walls"
for engine in lammps liggghts; do
  exe=lmp
  [ "$engine" = liggghts ] && exe=liggghts
  if ! command -v "$exe" >/dev/null 2>&1; then
    echo "\`$exe\` is not on the PATH (Debian package $engine)" >"$OUT/$engine.refused"
    continue
  fi
  if "$BIN" spread --scenario "$SCN" --export "$engine" "$OUT/deck_$engine" >"$OUT/export_$engine.txt" 2>"$OUT/$engine.refused"; then
    rm -f "$OUT/$engine.refused"
    cp "$OUT/export_$engine.txt" "$OUT/export.txt"
    cp -r "$OUT/deck_$engine" "$OUT/${engine}_np1"
    cp -r "$OUT/deck_$engine" "$OUT/${engine}_np2"
    runs="$runs ${engine}_np1 ${engine}_np2"
  fi
done
[ -f "$OUT/export.txt" ] || {
  echo "bench/spread_cross_engine.sh: no engine takes $SCN: $(cat "$OUT"/*.refused)" >&2
  exit 2
}
steps=$(sed -n 's/.* \([0-9]*\) steps of .*/\1/p' "$OUT/export.txt")
spheres=$(sed -n 's/.*: \([0-9]*\) spheres, .*/\1/p' "$OUT/export.txt")

for run in $runs; do
  case $run in
    ours) wall ours "$BIN" spread --scenario "$SCN" --out "$OUT/ours" --dumps --json ;;
    *_np1) wall "$run" bash "$OUT/$run/run.sh" 1 ;;
    *_np2) wall "$run" bash "$OUT/$run/run.sh" 2 ;;
  esac
  "$BIN" measure "$OUT/$run" --scenario "$SCN" --json >"$OUT/$run.measure.json"
done
echo "$runs" >"$OUT/runs"

python3 - "$OUT" "$steps" "$spheres" "$SCN" "$ROOT/bench" <<'PY'
import sys
sys.path.insert(0, sys.argv[5])
from measure_rows import ROWS, SHAPE_ROWS, load, table, unavailable
out, steps, spheres, scn = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
runs = open(f"{out}/runs").read().split()
names = {"ours": "tribospread (1 run)", "lammps_np1": "LAMMPS 1 rank", "lammps_np2": "LAMMPS 2 ranks",
         "liggghts_np1": "LIGGGHTS 1 rank", "liggghts_np2": "LIGGGHTS 2 ranks"}
m = load(out, runs)
walls = dict(l.split() for l in open(f"{out}/walls"))
bodies = m["ours"]["mass_balance"]["inserted"]
what = f"{spheres} spheres" if bodies == spheres else f"{bodies} bodies ({spheres} spheres; multi-sphere clumps as LAMMPS `fix rigid/small` bodies)"
print(f"Scenario `{scn.split('/')[-1]}`: {what}, {steps} steps (settle, spread, relax).")
print()
table(m, runs, names, ROWS + SHAPE_ROWS)
print("| wall time of the run [s] | " + " | ".join(f"{float(walls[r]):.2f}" for r in runs) + " |")
print("| particle-steps/s | " + " | ".join(f"{spheres * steps / float(walls[r]):.3e}" for r in runs) + " |")
import glob, os
for f in sorted(glob.glob(f"{out}/*.refused")):
    engine = {"lammps": "LAMMPS", "liggghts": "LIGGGHTS"}[os.path.basename(f).split(".")[0]]
    why = open(f).read().strip().splitlines()[-1].replace("tribospread: ", "")
    why = why.replace(os.getcwd() + "/", "")
    print()
    print(f"{engine}: not run; the export refuses the set-up: {why}")
unavailable(m, runs)
PY
