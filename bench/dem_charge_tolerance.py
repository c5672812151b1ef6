"""The table of dem_charge_tolerance.sh from its runs in DIR (summary.json and the last VTK frame
of each run).

usage: python3 dem_charge_tolerance.py DIR STEPS TOL...
"""
import base64
import json
import math
import re
import struct
import sys

d, steps, tols = sys.argv[1], int(sys.argv[2]), sys.argv[3:]


def array(path, name):
    """A binary DataArray of a .vtp frame (UInt64 header, little-endian f64)."""
    with open(path) as f:
        text = f.read()
    m = re.search(r'Name="%s"[^>]*>([^<]*)<' % name, text)
    raw = base64.b64decode(m.group(1).strip())
    n = struct.unpack("<Q", raw[:8])[0]
    return struct.unpack("<%dd" % (n // 8), raw[8 : 8 + n])


def frame(t):
    return f"{d}/out_{t}/frames/particles_{steps:07d}.vtp"


def summary(t):
    with open(f"{d}/out_{t}/summary.json") as f:
        return json.load(f)


def diff(a, b):
    rms = math.sqrt(sum(x * x for x in b) / len(b))
    dr = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(b))
    mx = max(abs(x - y) for x, y in zip(a, b))
    return dr / rms, mx / rms


ref = "1e-10"
q_ref, f_ref, id_ref = (array(frame(ref), k) for k in ("charge_C", "force_N", "id"))
print("| tolerance | charge stage (s) | CG iterations per step | charge: RMS diff / RMS, max diff / RMS | force: RMS diff / RMS |")
print("|---|---|---|---|---|")
for t in [ref] + tols:
    s = summary(t)
    it = s["charge"]["relaxation_iterations"] / max(s["charge"]["relaxation_solves"], 1)
    row = f"| {t} | {s['stage_time_s']['charge']:.3f} | {it:.1f} |"
    if t == ref:
        print(row + " (reference) | (reference) |")
        continue
    assert array(frame(t), "id") == id_ref, "particle order differs from the reference run"
    qr, qm = diff(array(frame(t), "charge_C"), q_ref)
    fr, _ = diff(array(frame(t), "force_N"), f_ref)
    print(row + f" {qr:.2e}, {qm:.2e} | {fr:.2e} |")
