#!/usr/bin/env bash
# The DEM contact laws against their closed forms (dem/examples/contact_laws.rs) and a small
# scenario through the CLI (data/scenarios/settle.toml).
source "$(dirname "$0")/_lib.bash"
cargo build --release -p dem --example contact_laws >&2
echo "## DEM contact laws against closed forms"
echo
echo "\`cargo run --release -p dem --example contact_laws\` (R = 50 µm SS304 spheres, E_sim 193 MPa):"
echo
"$ROOT/target/release/examples/contact_laws"
echo
timed "$BIN" dem run data/scenarios/settle.toml --out "$WORK/settle" --json
echo "\`tribospread dem run data/scenarios/settle.toml --out DIR --json\`, ${WALL_S} s wall, ${CPU_S} s CPU:"
echo
python3 - "$WORK/out" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print("| key | value |")
print("|---|---|")
for k, v in j.items():
    if k != "out_dir" and isinstance(v, (int, float, str)) and not isinstance(v, bool):
        print(f"| `{k}` | {v:.6g} |" if isinstance(v, float) else f"| `{k}` | {v} |")
PY
