"""Small statistics helpers shared by the experiments."""

from __future__ import annotations

import math

import numpy as np

# the Student-t quantile from scipy.special (which scipy.ndimage loads anyway), not scipy.stats:
# the same function (stats.t.ppf calls it) without the 1.5 s it takes to import the distributions
from scipy.special import stdtrit


def mean_ci(values, confidence: float = 0.95) -> dict[str, float]:
    """Mean with a Student-t confidence interval (half-width ``ci``); ``ci`` is 0 for one value."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"mean": math.nan, "ci": math.nan, "n": 0}
    if x.size == 1:
        return {"mean": float(x[0]), "ci": 0.0, "n": 1}
    half = stdtrit(x.size - 1, 0.5 + confidence / 2) * x.std(ddof=1) / math.sqrt(x.size)
    return {"mean": float(x.mean()), "ci": float(half), "n": int(x.size)}


def mean_pm(
    d: dict | None, spec: str, ci_spec: str | None = None, sign: str = "+-", scale: float = 1.0
) -> str:
    """A :func:`mean_ci` as text: ``mean +- half-width`` in the format ``spec`` (the half-width in
    ``ci_spec``, else the same); ``mean (n=1)`` for one value, whose interval is not
    known (its ``ci`` of 0 is not a zero interval); ``-`` for none."""
    if not d or not d.get("n"):
        return "-"
    mean = format(d["mean"] * scale, spec)
    if d["n"] == 1:
        return f"{mean} (n=1)"
    return f"{mean} {sign} {format(d['ci'] * scale, ci_spec or spec)}"
