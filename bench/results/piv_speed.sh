#!/usr/bin/env bash
# PIV against OpenPIV 0.26.1 on the three real image pairs: agreement and speed
# (bench/piv_vs_openpiv.sh; needs the OpenPIV venv bench/.venv-piv, see that script).
source "$(dirname "$0")/_lib.bash"
echo "## PIV against OpenPIV"
echo
echo "\`bash bench/piv_vs_openpiv.sh 5\`:"
echo
echo '```'
bash "$ROOT/bench/piv_vs_openpiv.sh" 5
echo '```'
