#!/usr/bin/env bash
# Wall and CPU time of the demo (`tribospread demo`, release build).
source "$(dirname "$0")/_lib.bash"
timed "$BIN" demo --out "$WORK/demo-out"
echo "## Demo run time"
echo
echo "| command | wall s | CPU s (user + system) | threads |"
echo "|---|---|---|---|"
echo "| \`tribospread demo --out DIR\` | $WALL_S | $CPU_S | $(nproc) |"
echo
echo "It writes \`DIR/REPORT.md\`, \`DIR/summary.json\` and the PNG figures ($(find "$WORK/demo-out" -name '*.png' | wc -l) PNG files)."
