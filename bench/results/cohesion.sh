#!/usr/bin/env bash
# Electrostatic against van der Waals cohesion per particle size (GA, PREP), the Bond numbers at
# the GA d50, and the consistency of the paper's oxide inputs (`tribospread cohesion`, `charge`).
source "$(dirname "$0")/_lib.bash"
echo "## Electrostatic and van der Waals cohesion"
for args in "cohesion --powder ga" "cohesion --powder prep" "cohesion --powder ga --diameters 67" "charge --powder ga"; do
  echo
  echo "\`tribospread $args\`:"
  echo
  echo '```text'
  # shellcheck disable=SC2086
  "$BIN" $args
  echo '```'
done
