"""The small statistics the reader needs, without SciPy (not a Debian
dependency of the package): Student t p values, a slope test, mean and sem,
and their text; each mirrors its C++ counterpart named in its docstring."""

from __future__ import annotations

import math

import numpy as np


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularised incomplete beta function (modified Lentz)."""
    tiny, eps = 1e-300, 1e-15
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + aa / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def student_two_sided_p(t: float, dof: float) -> float:
    """Two-sided p value of a Student t statistic: I_{dof/(dof+t^2)}(dof/2, 1/2)
    (StudentTwoSidedP in src/core/measure/stationarity.cpp, there through Boost.Math)."""
    if not math.isfinite(t):
        return 0.0 if math.isinf(t) else math.nan
    if dof <= 0:
        return math.nan
    return _betainc(dof / 2.0, 0.5, dof / (dof + t * t))

def mean_is_zero_p(values) -> float:
    """Two-sided Student t p value of mean = 0 (MeanIsZeroP in src/archive/aggregates.cpp)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 3:
        return math.nan
    sem = v.std(ddof=1) / math.sqrt(v.size)
    if sem == 0:
        return 1.0 if v.mean() == 0 else 0.0
    return student_two_sided_p(v.mean() / sem, v.size - 1)


def slope_test(x, y) -> tuple[float, float, float]:
    """Least-squares slope of y on x, its standard error and the two-sided p of slope = 0."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = x.size
    sxx = float(np.sum((x - x.mean()) ** 2)) if n else 0.0
    if n < 3 or sxx <= 0:
        return math.nan, math.nan, math.nan
    slope = float(np.sum((x - x.mean()) * (y - y.mean())) / sxx)
    resid = y - y.mean() - slope * (x - x.mean())
    se = math.sqrt(float(np.sum(resid ** 2)) / (n - 2) / sxx)
    if se == 0:
        return slope, se, (1.0 if slope == 0 else 0.0)
    return slope, se, student_two_sided_p(slope / se, n - 2)


def mean_sem(values) -> tuple[float, float, int]:
    """Mean, standard error (sample sd / sqrt(n)) and n over the finite values,
    like Describe() in src/core/measure/statistics.cpp."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = int(v.size)
    if n == 0:
        return math.nan, math.nan, 0
    if n < 2:
        return float(v.mean()), math.nan, n
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(n)), n


def format_mean_sem(mean: float, sem: float, n: int | None = None, digits: int = 4) -> str:
    """'450 ± 17', '-6.627 ± 0.072' (sem to 2 significant digits, the mean to
    the same decimals); the mean alone (`digits` significant) without a sem."""
    if mean is None or not np.isfinite(mean):
        s = "—"
    elif sem is not None and np.isfinite(sem) and sem > 0:
        decimals = max(0, 1 - int(math.floor(math.log10(sem))))
        s = f"{mean:.{decimals}f} ± {sem:.{decimals}f}"
    elif sem == 0:
        s = f"{mean:.{digits}g} ± 0"
    elif abs(mean) >= 10 ** digits:
        s = f"{mean:.0f}"
    else:
        s = f"{mean:.{digits}g}"
    return s if n is None else f"{s} (n={n})"
