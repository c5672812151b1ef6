"""One Markdown table row per `tribospread loop --json` report (used by loop.sh, loop_dem.sh).

usage: python3 loop_fmt.py LABEL COMMAND REPORT.json [WALL_S]
"""
import json
import sys


def g(x, p=3):
    return "–" if x is None else f"{x:.{p}g}"


label, cmd, path = sys.argv[1:4]
wall = sys.argv[4] if len(sys.argv) > 4 else None
j = json.load(open(path))
chosen = j.get("chosen")
rows = {c["effect"]: c for c in j.get("candidates", [])}
if chosen:
    c = rows.get(chosen, {})
    lo, hi = c.get("ci95", [None, None])
    adm = (c.get("admissible") or {}).get("hi")
    fit = f'{g(c.get("fitted"))} ± {g(c.get("sigma"), 2)} (95 %: {g(lo)}–{g(hi)}; admissible ≤ {g(adm)})'
    named = f"**{chosen}**"
else:
    fit = "–"
    named = "nothing added"
rejected = [e for e, c in rows.items() if c.get("status") == "rejected"]
if rejected:
    named += " (rejected: " + ", ".join(rejected) + ")"
z = "; ".join(
    f'{o["observable"]} {o["z_before"]:+.2f} → {o["z_after"]:+.2f}' for o in j.get("observables", [])
)
cells = [label, named, fit, f'{g(j.get("chi2_before"))} → {g(j.get("chi2_after"))}', z, str(j.get("runs", "–"))]
if wall is not None:
    cells.append(wall)
cells.append(f"`{cmd}`")
print("| " + " | ".join(cells) + " |")
