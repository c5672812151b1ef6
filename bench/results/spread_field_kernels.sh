#!/usr/bin/env bash
# The field's kernels against a spreading run's chaos: a 200-sphere spread with electrostatics
# on under each `[electrostatics] field_kernel` (about 2 min of one core).
source "$(dirname "$0")/_lib.bash"
echo "## Spreading with electrostatics: the field's kernels against the run's chaos"
echo
echo "\`bash bench/spread_field_kernels.sh\`: the 200 PREP spheres of"
echo "\`data/spread/scenarios/tiny_spheres.toml\` with \`[electrostatics] mode = \"on\"\` (the conductor"
echo "model with PREP's film, the multipole field with images) and each \`field_kernel\` at seed 7,"
echo "beside the default kernels at seeds 8 and 9 and at seed 7 again; one thread per run. The"
echo "kernels give the same field to round-off (≤ 1e-12 relative, tested)."
echo "This processor: $(grep -m1 -o 'avx512f' /proc/cpuinfo >/dev/null && echo 'with AVX-512F (auto runs the eight-wide kernels)' || echo 'without AVX-512F (auto runs the four-wide kernels where it has AVX2)')."
echo
BIN="$BIN" OUT="$WORK/kernels" bash "$ROOT/bench/spread_field_kernels.sh"
