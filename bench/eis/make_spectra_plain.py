"""Writes N spectra of R0-p(R1,C1) at the paper's GA values (R_m 483.2 Ohm, R_o 90152.7 Ohm,
tau 3.28 us), 61 points log-spaced over 1 Hz - 1 MHz, with Gaussian noise REL * |Z| on each
part (Python's random.Random(SEED), no third-party packages).
usage: make_spectra_plain.py OUTDIR N REL SEED"""
import cmath, math, os, random, sys

out, n, rel, seed = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
R0, R1, TAU = 483.2, 90152.7, 3.28e-6
C1 = TAU / R1
f = [10 ** (6 - 6 * i / 60) for i in range(61)]
z = [R0 + R1 / (1 + 1j * 2 * math.pi * fi * R1 * C1) for fi in f]
rng = random.Random(seed)
os.makedirs(out, exist_ok=True)
for k in range(n):
    with open(os.path.join(out, f"ga_{k:04d}.csv"), "w") as fh:
        fh.write("f_Hz,Zre_ohm,Zim_ohm\n")
        for fi, zi in zip(f, z):
            m = abs(zi)
            fh.write(f"{fi:.10e},{zi.real + rel * m * rng.gauss(0, 1):.10e},{zi.imag + rel * m * rng.gauss(0, 1):.10e}\n")
