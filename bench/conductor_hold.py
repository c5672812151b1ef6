"""Tables of bench/dem_conductor_hold.sh: charges and forces at the last step of each case's
VTK frame against a reference case's.

usage: conductor_hold.py hold|range OUT STEPS REF CASE...
  hold:  the cases d<m> (update_every = 50, dipole_every = m), tol (network tolerance 1e-4),
         rng (dipole range 1 D_max), lean (both) and rng19 (dipole range 1.9 D_max) against
         REF (update_every = 1)
  range: the cases r<R> (dipole_range_diameters = R) against REF (the largest range); with r0
         among them (no induced dipoles) the force error is also given over the RMS of the
         whole dipole force, F_REF − F_r0
"""
import base64, json, math, re, struct, sys

mode, d, steps, ref, cases = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5:]


def array(c, name):
    with open(f"{d}/out_{c}/frames/particles_{steps:07d}.vtp") as f:
        text = f.read()
    raw = base64.b64decode(re.search(r'Name="%s"[^>]*>([^<]*)<' % name, text).group(1).strip())
    n = struct.unpack("<Q", raw[:8])[0]
    return struct.unpack("<%dd" % (n // 8), raw[8 : 8 + n])


def rms(a):
    return math.sqrt(sum(x * x for x in a) / len(a))


def diff(a, b, scale=None):
    s = rms(b) if scale is None else scale
    return (rms([x - y for x, y in zip(a, b)]) / s, max(abs(x - y) for x, y in zip(a, b)) / s)


def summary(c):
    return json.load(open(f"{d}/{c}.json"))


q0, f0, id0 = (array(ref, k) for k in ("charge_C", "force_N", "id"))


def same_order(c):
    if array(c, "id") != id0:
        sys.exit(f"conductor_hold.py: {c}: particle order differs from the reference run {ref}")


def compared(c, row):
    """False (the row printed as the reference's) for the reference; else checks the order."""
    if c == ref:
        print(row + " (reference) | (reference) |")
        return False
    same_order(c)
    return True


if mode == "hold":
    print("| case | field stage (s) | field evaluations | charge: RMS diff / RMS, max diff / RMS | force: RMS diff / RMS, max diff / RMS |")
    print("|---|---|---|---|---|")
    for c in [ref] + cases:
        s = summary(c)
        name = {
            ref: "update_every = 1 (reference)",
            "tol": "update_every = 50, network tolerance 1e-4",
            "rng": "update_every = 50, dipole range 1 D_max",
            "lean": "lean: update_every = 50, tolerance 1e-4, dipole range 1 D_max",
            "rng19": "update_every = 50, dipole range 1.9 D_max (5 % shorter)",
        }.get(c, f"update_every = 50, dipole_every = {c[1:]}")
        row = f"| {name} | {s['stage_time_s']['field']:.3f} | {s['field']['evaluations']} |"
        if not compared(c, row):
            continue
        qr, qm = diff(array(c, "charge_C"), q0)
        fr, fm = diff(array(c, "force_N"), f0)
        print(row + f" {qr:.2e}, {qm:.2e} | {fr:.2e}, {fm:.2e} |")
elif mode == "range":
    dip = None
    if "r0" in cases:
        same_order("r0")
        dip = rms([x - y for x, y in zip(f0, array("r0", "force_N"))])
    print("| dipole range (× D_max) | field stage (s) | dipole–charge pairs (last evaluation) | force: RMS diff / RMS, max diff / RMS | force: RMS diff / RMS of the dipole force |")
    print("|---|---|---|---|---|")
    for c in [ref] + cases:
        s = summary(c)
        f = s["field"]
        pairs = f.get("dipole_charge_pairs_last_evaluation")
        pairs = "–" if pairs is None else f"{pairs:.3g}"
        row = f"| {c[1:] if c != ref else 'reference'} | {s['stage_time_s']['field']:.3f} | {pairs} |"
        if not compared(c, row):
            continue
        fr, fm = diff(array(c, "force_N"), f0)
        rel = "–" if dip is None else f"{rms([x - y for x, y in zip(array(c, 'force_N'), f0)]) / dip:.2e}"
        print(row + f" {fr:.2e}, {fm:.2e} | {rel} |")
    if dip is not None:
        print()
        line = f"RMS of the whole dipole force (F at the reference range − F without dipoles) over the RMS force: {dip / rms(f0):.2e}"
        try:
            same_order("nofield")
            es = rms([x - y for x, y in zip(f0, array("nofield", "force_N"))])
            line += f"; over the RMS of every electrostatic force (F at the reference range − F without the field stage): {dip / es:.2e}"
        except FileNotFoundError:
            pass
        print(line + ".")
else:
    sys.exit(f"conductor_hold.py: unknown mode {mode!r} (hold or range)")
