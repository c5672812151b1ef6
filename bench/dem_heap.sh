#!/usr/bin/env bash
# The angle-of-repose heap: the GA shape mix against spheres of the same drawn sizes and the same
# friction (dem/examples/heap.rs; the heap is described in dem/tests/heap/mod.rs). Prints a
# Markdown table per seed and the mean differences, and redraws docs/img/heap_profiles.svg.
# Several minutes in release for the six default seeds.
#
# usage: bench/dem_heap.sh          (BODIES=800 SEEDS=11,12,13,14,15,16 SVG=docs/img/heap_profiles.svg)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p dem --example heap >&2
exec target/release/examples/heap --bodies "${BODIES:-800}" --seeds "${SEEDS:-11,12,13,14,15,16}" \
  --svg "${SVG:-docs/img/heap_profiles.svg}"
