#!/usr/bin/env bash
# The clump effective-mass approximation on settled quick-scale piles (examples/clump_mass.rs;
# a few minutes in release per powder).
source "$(dirname "$0")/_lib.bash"
cargo build --release --example clump_mass >&2
echo "## Clump members in the damping: body mass against the exact effective mass"
echo
echo "\`cargo run --release --example clump_mass -- PRESET 1\` (the quick-scale pile after its settle"
echo "phase; every contact's m*_used under \`[contact] clump_mass = \"body\"\` (members carry the"
echo "body mass M, LIGGGHTS' convention) over m*_exact (1/m = 1/M + (r×n)ᵀI⁻¹(r×n) per body, the"
echo "default), and the restitution a contact with that ratio really gets for the target e):"
echo
first=1
for p in ${PRESETS:-ga p-shape}; do
  if [ $first = 1 ]; then
    "$ROOT/target/release/examples/clump_mass" "$p" 1
    first=0
  else
    "$ROOT/target/release/examples/clump_mass" "$p" 1 | tail -n 1
  fi
done
