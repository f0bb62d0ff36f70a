"""The benchmark's statistics: a success rate's interval, paired tests, means with intervals."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["METRICS", "wilson_interval", "paired_success", "mean_ci", "aggregate",
           "stratified_bootstrap_ci", "paired_bootstrap_ci", "detectable_difference", "holm",
           "unit_scores", "paired_bootstrap_test", "holm_intervals", "one_sided_power"]

# per-episode measurements averaged per results row, each with its 95% half-width "<key>_ci95"
METRICS = ("distance_m", "slope_error_deg", "cog_rms_m", "torso_rms_deg", "energy_j", "return")


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate k/n."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, c - h), min(1.0, c + h))


def unit_scores(records: list[dict]) -> tuple[np.ndarray, list[str] | None, list]:
    """The scores the statistics resample: one per episode (its success, 1/0), or, where the
    records are nuisance variants of one episode (a ``group``), one per group (the fraction of
    its variants walked: variants of one episode are not independent draws). With each unit's
    cell (None unless every record has one) and its key (seed, or group), in the order the
    units first appear."""
    if not any(r.get("group") for r in records):
        cells = [r.get("cell", "") for r in records]
        return (np.array([float(r["success"]) for r in records]),
                cells if all(cells) else None, [r["seed"] for r in records])
    sums: dict = {}
    for r in records:
        key = r.get("group") or f"#{r['seed']}"
        s = sums.setdefault(key, [0.0, 0, r.get("cell", "")])
        s[0] += float(r["success"])
        s[1] += 1
    cells = [s[2] for s in sums.values()]
    return (np.array([s[0] / s[1] for s in sums.values()]), cells if all(cells) else None,
            list(sums))


def paired_success(records: list[dict], reference: list[dict]) -> dict:
    """Exact sign test of two policies' successes on the same episodes (McNemar's test where
    each episode is walked once).

    ``wins``: scoring units (``unit_scores``: episodes, or groups of nuisance variants) where
    this policy scored more than the reference; ``losses`` the reverse. Under "neither is
    better" each discordant unit is a fair coin, so the two-sided p-value is a binomial test of
    ``wins`` out of ``wins + losses``. Paired, this sees a difference that two overlapping
    Wilson intervals cannot.
    """
    if [r["seed"] for r in records] != [r["seed"] for r in reference]:
        raise ValueError("paired_success needs the same episodes for both policies")
    a, _, _ = unit_scores(records)
    b, _, _ = unit_scores(reference)
    wins, losses = int(np.sum(a > b)), int(np.sum(a < b))
    p = stats.binomtest(wins, wins + losses).pvalue if wins + losses else 1.0
    return {"wins": int(wins), "losses": int(losses), "p_value": float(p)}


def mean_ci(values) -> tuple[float, float]:
    """Mean of the finite values and the half-width of its 95% t interval (nan for one value)."""
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan")
    if len(v) == 1:
        return float(v[0]), float("nan")
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    return float(v.mean()), float(half)


def aggregate(policy: str, slope_set_name: str, records: list[dict]) -> dict:
    """One results row: success rate with its 95% interval, and means with 95% half-widths."""
    k = sum(r["success"] for r in records)
    row = {"policy": policy, "slope_set": slope_set_name, "episodes": len(records),
           "success_rate": k / len(records), "success_ci95": list(wilson_interval(k, len(records)))}
    for key in METRICS:
        mean, half = mean_ci([r[key] for r in records])
        row[key] = mean
        row[f"{key}_ci95"] = half
    names = records[0]["gains_mean"].keys()
    row["gains_mean"] = {g: float(np.mean([r["gains_mean"][g] for r in records])) for g in names}
    return row


def _strata_index(strata) -> list[np.ndarray]:
    strata = np.asarray(strata)
    return [np.flatnonzero(strata == k) for k in dict.fromkeys(strata.tolist())]


def stratified_bootstrap_ci(values, strata=None, n_boot: int = 10_000, level: float = 0.95,
                            seed: int = 0) -> tuple[float, float, float]:
    """(mean, low, high): the mean of ``values`` with a percentile bootstrap interval that
    resamples within each stratum (each cell keeps its size, as the suite that drew it did).

    ``values`` are per-episode scores (1/0 for success); ``strata`` a label per episode (None:
    one stratum). With every stratum constant the interval is the mean itself: the spread comes
    from within the cells, not from how many episodes each cell happened to get.
    """
    v = np.asarray(values, dtype=float)
    boots = _bootstrap_means(v, strata, n_boot, seed)
    a = (1.0 - level) / 2
    return float(v.mean()), float(np.quantile(boots, a)), float(np.quantile(boots, 1 - a))


def _bootstrap_means(v: np.ndarray, strata, n_boot: int, seed: int) -> np.ndarray:
    groups = _strata_index(np.zeros(len(v)) if strata is None else strata)
    rng = np.random.default_rng(seed)
    total = np.zeros(n_boot)
    for idx in groups:
        picks = rng.integers(0, len(idx), (n_boot, len(idx)))
        total += v[idx][picks].sum(axis=1)
    return total / len(v)


def paired_bootstrap_ci(a, b, strata=None, n_boot: int = 10_000, level: float = 0.95,
                        seed: int = 0) -> tuple[float, float, float]:
    """(mean difference, low, high) of ``a - b`` on the same episodes, resampling episodes
    (within strata), so that both policies are always compared on the same draws."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return stratified_bootstrap_ci(d, strata, n_boot, level, seed)


def paired_bootstrap_test(a, b, strata=None, n_boot: int = 10_000, seed: int = 0) -> dict:
    """The paired difference ``a - b`` (resampled within strata) with its bootstrap p-values:
    ``p`` two-sided, ``p_less`` one-sided for "a scores less than b" (both as (k + 1) /
    (n_boot + 1), never zero), and the bootstrap means ``boots`` for intervals at any level."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    boots = _bootstrap_means(d, strata, n_boot, seed)
    le, ge = (np.sum(boots <= 0) + 1) / (n_boot + 1), (np.sum(boots >= 0) + 1) / (n_boot + 1)
    return dict(diff=float(d.mean()), p=float(min(1.0, 2 * min(le, ge))), p_less=float(ge),
                boots=boots)


def holm_intervals(tests: dict[str, dict], alpha: float = 0.05) -> dict[str, dict]:
    """Holm-corrected comparisons of a family (``paired_bootstrap_test`` results by name): each
    with its Holm-adjusted p and its interval at its step's level. The comparison with the
    i-th smallest p (from 0) of m gets level 1 - alpha / (m - i); it is ``significant`` when its
    adjusted p is below ``alpha``, exactly when that interval excludes zero (up to the
    bootstrap's resolution)."""
    names = list(tests)
    adjusted = holm([tests[n]["p"] for n in names])
    order = sorted(range(len(names)), key=lambda i: tests[names[i]]["p"])
    out = {}
    for rank, i in enumerate(order):
        t, level = tests[names[i]], 1 - alpha / (len(names) - rank)
        lo, hi = np.quantile(t["boots"], [(1 - level) / 2, (1 + level) / 2])
        out[names[i]] = dict(diff=t["diff"], low=float(lo), high=float(hi), level=float(level),
                             p=t["p"], p_holm=float(adjusted[i]),
                             significant=bool(adjusted[i] < alpha))
    return {n: out[n] for n in names}


def one_sided_power(n: int, sd: float, drop: float, alpha: float = 0.05) -> float:
    """The normal-approximation power of a one-sided paired test at ``alpha`` on ``n`` units
    to find a true drop of ``drop`` in the mean when the per-unit difference has standard
    deviation ``sd``: Phi(drop sqrt(n) / sd - z_(1-alpha))."""
    if n < 1 or sd <= 0:
        raise ValueError(f"n = {n}, sd = {sd}: need n >= 1 and sd > 0")
    return float(stats.norm.cdf(drop * math.sqrt(n) / sd - stats.norm.ppf(1 - alpha)))


def detectable_difference(discordance: float, n: int, z: float = 1.96) -> float:
    """The smallest paired success difference d whose normal interval excludes zero on ``n``
    episodes when a fraction ``discordance`` of them are discordant (one policy walks, the
    other does not): the per-episode difference has variance ``discordance - d**2``, so
    ``d = z sqrt((discordance - d**2) / n)``, that is ``d = z sqrt(discordance / (n + z**2))``.
    A power check for a comparison the suite's size may not be able to make (a few dozen
    changing courses, say)."""
    if not (0.0 <= discordance <= 1.0) or n < 1:
        raise ValueError(f"discordance = {discordance}, n = {n}: need 0 <= discordance <= 1, "
                         "n >= 1")
    return float(z * math.sqrt(discordance / (n + z * z)))


def holm(p_values) -> list[float]:
    """Holm-Bonferroni adjusted p-values (in the order given): controls the family-wise error
    over all the comparisons made."""
    p = np.asarray(p_values, dtype=float)
    m = len(p)
    order = np.argsort(p)
    adjusted = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out = np.empty(m)
    out[order] = np.minimum(adjusted, 1.0)
    return out.tolist()
