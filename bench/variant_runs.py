"""The summaries of a spreading study's variants over seeds (bench/spread_ablation.sh,
bench/spread_supply.sh, bench/spread_presets_supply.sh): OUT/NAME-sSEED.json, as the studies'
run-or-reuse (bench/_variants.bash) leaves them."""
import json
import math
import os


def runs(out, name, seeds):
    """The valid summaries (with a packing density) of variant `name` over `seeds`."""
    r = []
    for s in seeds:
        try:
            j = json.load(open(os.path.join(out, f"{name}-s{s}.json")))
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


def change(a, b):
    """Mean of `a` less mean of `b` with its standard error (a one-value side adds none), as
    "+d ± se"."""
    m, sd, n = ms(a)
    mb, sb, nb = ms(b)
    se = math.sqrt((sd if n > 1 else 0) ** 2 / n + (sb if nb > 1 else 0) ** 2 / nb)
    return f"{m - mb:+.1f} ± {se:.1f}"
