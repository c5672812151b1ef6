"""The summaries of a spreading study's variants over seeds (bench/spread_ablation.sh,
bench/spread_supply.sh, bench/spread_presets_supply.sh: OUT/NAME-sSEED.json, as the studies'
run-or-reuse (bench/_variants.bash) leaves them; bench/spread_electrostatics_standard.sh:
OUT/POWDER-MODE-SEED.json), their means and their changes."""
import json
import math
import os


def runs(out, name, seeds, pattern="{name}-s{seed}.json"):
    """The valid summaries (with a packing density) of variant `name` over `seeds`, each in the
    file `pattern` of OUT."""
    r = []
    for s in seeds:
        try:
            j = json.load(open(os.path.join(out, pattern.format(name=name, seed=s))))
            if j.get("packing_density_pct") is not None:
                r.append(j)
        except (OSError, ValueError):
            pass
    return r


def ms(v):
    """Mean, sample sd (nan for one value) and count; (None, None, 0) for none."""
    n = len(v)
    if n == 0:
        return None, None, 0
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return m, sd, n


def mean_sd(runs, key, d=1):
    """The mean ± sd of `key` over the summaries `runs` that hold it, to `d` decimals, as text
    (the mean alone for one run, "–" for none)."""
    m, sd, n = ms([j[key] for j in runs if j.get(key) is not None])
    return "–" if n == 0 else f"{m:.{d}f}" + (f" ± {sd:.{d}f}" if n > 1 else "")


def change(a, b):
    """Mean of `a` less mean of `b` with its standard error (a one-value side adds none), as
    "+d ± se"."""
    m, sd, n = ms(a)
    mb, sb, nb = ms(b)
    se = math.sqrt((sd if n > 1 else 0) ** 2 / n + (sb if nb > 1 else 0) ** 2 / nb)
    return f"{m - mb:+.1f} ± {se:.1f}"


def pooled_change(a, b):
    """Mean of `b` less mean of `a` against the seed sd pooled over both (two seeds of one side
    alone can agree by chance): (difference, its standard error, difference / pooled sd); the
    last two nan without a degree of freedom."""
    (m, sd, n), (mb, sdb, nb) = ms(a), ms(b)
    dof = (n - 1) + (nb - 1)
    if dof <= 0:
        return mb - m, float("nan"), float("nan")
    pooled = math.sqrt(((n - 1) * (sd if n > 1 else 0) ** 2 + (nb - 1) * (sdb if nb > 1 else 0) ** 2) / dof)
    se = pooled * math.sqrt(1 / n + 1 / nb)
    return mb - m, se, (mb - m) / pooled if pooled > 0 else float("nan")


def order_line(rows):
    """The order by packing here and in the paper's simulation of `rows` (name, packing here,
    the paper's simulated packing), as one sentence."""
    here = " > ".join(n for n, _, _ in sorted(rows, key=lambda t: -t[1]))
    paper = " > ".join(n for n, _, _ in sorted(rows, key=lambda t: -t[2]))
    return f"Order by packing here: {here}; in the paper's simulation: {paper}."
