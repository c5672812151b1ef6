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
echo
echo "Two conducting spheres (\`dem::laws::conductors\`):"
for args in "electrostatics pair --radius-a 50e-6 --radius-b 50e-6 --gap 20e-9 --charge-a 1e-14 --charge-b 0" \
            "electrostatics pair --radius-a 12.5e-6 --radius-b 90e-6 --gap 1e-6 --charge-a 1e-14 --charge-b 1e-15" \
            "electrostatics pair --radius-a 50e-6 --radius-b 50e-6 --gap 0 --charge-a 1e-14 --charge-b -1e-14 --film-thickness 18.9e-9 --film-permittivity 12"; do
  echo
  echo "\`tribospread $args\`:"
  echo
  echo '```text'
  # shellcheck disable=SC2086
  "$BIN" $args
  echo '```'
done
