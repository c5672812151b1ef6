#!/usr/bin/env bash
# Cost of rigid multi-sphere clumps: the GA shape mix (data/powders/ga.toml: 69 % elongated clumps
# plus satellite clumps, ~2 member spheres per body) against spheres with the same number of
# bodies and the same drawn sizes, packed on a floor in a periodic box (thrown down at 0.4 m/s and
# run WARMUP_US µs of simulated time before the timed STEPS)
# (dem/examples/clump_bench.rs). Prints per case: bodies, member spheres, clumps, time step,
# wall time, µs per body-step, body-steps/s, sphere-steps/s; last line: the ratios of the cost per
# body-step and per simulated second (GA / spheres).
#
# usage: bench/dem_shapes.sh            (BODIES=5000 STEPS=2000 THREADS="1 2" WARMUP_US=1200 REPEATS=2 to change)
set -euo pipefail
cd "$(dirname "$0")/.."
BODIES=${BODIES:-5000}
STEPS=${STEPS:-2000}
THREADS=${THREADS:-"1"}
cargo build --release -p dem --example clump_bench >&2
echo "# load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for t in $THREADS; do
  target/release/examples/clump_bench "$BODIES" "$STEPS" "$t" "${WARMUP_US:-1200}" "${REPEATS:-2}"
done
