"""Bernaola-Galván significance of the best Jensen–Shannon split, and its Monte Carlo fit.

Bernaola-Galván, Román-Roldán & Oliver (1996) approximate the distribution of the maximum
over split points of the weighted JS divergence ``D_max`` (bits) of an i.i.d. sequence of
length ``N`` over ``k`` symbols by::

    P(D_max ≤ x) ≈ F_{k−1}(β · 2N ln2 · x) ** N_eff,      N_eff = a · ln N + b

where ``F_ν`` is the chi-square CDF with ``ν`` degrees of freedom (``2N ln2 · D`` is the
likelihood-ratio statistic of one fixed split, asymptotically ``χ²_{k−1}``; the power
``N_eff`` accounts for taking the maximum over correlated split points, and ``β`` for the
maximum not being a fixed split). The published constants ``a = 2.44, b = −6.15,
β = 0.8`` were fitted for ``k = 4`` (DNA); :data:`PUBLISHED_K4` holds them.
``bench/calibrate_bernaola_galvan.py`` refits them for ``k = 9`` with
:func:`simulate_dmax` and :func:`fit_constants` and writes ``bg_constants_k9.json`` next
to this module, which :func:`load_constants` reads.

Calibration result (``bench/calibrate_bernaola_galvan.py`` defaults: seed 20240601,
N = 50 … 2000 on 11 lengths, 20 000 uniform sequences per N): ``a ≈ 2.84, b ≈ −3.96,
β ≈ 0.862``; max KS distance 0.015 over the grid and an empirical false-split rate of
9.5–10.4 % at 90 % confidence (4.5–5.1 % at 95 %). On non-uniform i.i.d. sources (a
mostly-stationary person, a walker using two sectors) the uniform constants are
conservative — false-split rate 3–9 % at 90 % — because rare symbols contribute fewer
effective degrees of freedom than ``k − 1``; the file records those checks too. The
published ``k = 4`` constants used with 8 degrees of freedom give 8–13 %.

``N_eff`` is clipped below at 1 (for small ``N`` the affine law becomes negative; at
``N_eff = 1`` the approximation is the single-split chi-square law).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from .distributions import N_SYMBOLS
from .split_profile import cumulative_counts, split_profile, xlog2x_table

__all__ = [
    "DEFAULT_CONSTANTS_PATH",
    "PUBLISHED_K4",
    "BGConstants",
    "FitReport",
    "critical_divergence",
    "effective_n",
    "evaluate_constants",
    "fit_constants",
    "load_constants",
    "significance",
    "simulate_dmax",
]

DEFAULT_CONSTANTS_PATH = Path(__file__).with_name("bg_constants_k9.json")
"""Location of the calibrated ``k = 9`` constants written by the calibration script."""


@dataclass(frozen=True)
class BGConstants:
    """Constants of the Bernaola-Galván approximation.

    Attributes:
        a, b: ``N_eff = a · ln N + b``.
        beta: scale of the chi-square argument (dimensionless).
        n_symbols: alphabet size ``k`` the constants were fitted for.
        source: where they come from (publication or calibration file).
    """

    a: float
    b: float
    beta: float
    n_symbols: int
    source: str = ""


PUBLISHED_K4 = BGConstants(
    a=2.44, b=-6.15, beta=0.8, n_symbols=4, source="Bernaola-Galvan et al. 1996, k=4"
)


def load_constants(path: str | Path | None = None) -> BGConstants:
    """Load calibrated constants (default: :data:`DEFAULT_CONSTANTS_PATH`).

    The file is the JSON written by ``bench/calibrate_bernaola_galvan.py``; its
    ``"constants"`` object holds ``a``, ``b``, ``beta`` and ``n_symbols``.
    """
    p = Path(path) if path is not None else DEFAULT_CONSTANTS_PATH
    data = json.loads(p.read_text())
    c = data["constants"]
    return BGConstants(
        a=float(c["a"]),
        b=float(c["b"]),
        beta=float(c["beta"]),
        n_symbols=int(c["n_symbols"]),
        source=str(p),
    )


def effective_n(n: ArrayLike, constants: BGConstants) -> NDArray[np.float64]:
    """``N_eff = max(a · ln N + b, 1)`` for sequence length(s) ``n``."""
    n_arr = np.asarray(n, dtype=np.float64)
    if np.any(n_arr < 2):
        raise ValueError("sequence length must be >= 2")
    return np.maximum(constants.a * np.log(n_arr) + constants.b, 1.0)


def significance(
    d_max: ArrayLike,
    n: ArrayLike,
    constants: BGConstants,
    n_symbols: int | None = None,
) -> NDArray[np.float64] | float:
    """Approximate ``P(D_max ≤ d_max)`` under the i.i.d. null hypothesis.

    A split is accepted at confidence ``c`` (0.9 in the paper) when this is ``≥ c``.

    Args:
        d_max: maximal JS divergence(s) in bits.
        n: length(s) ``N`` of the sequence(s) that were split.
        constants: :class:`BGConstants` (``a``, ``b``, ``β``).
        n_symbols: alphabet size ``k`` giving ``k − 1`` degrees of freedom; defaults to
            ``constants.n_symbols``. Passing 9 with :data:`PUBLISHED_K4` applies the
            published ``k = 4`` constants to the 9-symbol alphabet.

    Returns:
        Probability in ``[0, 1]`` (float for scalar input).
    """
    k = constants.n_symbols if n_symbols is None else n_symbols
    n_arr = np.asarray(n, dtype=np.float64)
    x = np.asarray(d_max, dtype=np.float64)
    arg = constants.beta * 2.0 * n_arr * np.log(2.0) * np.maximum(x, 0.0)
    p = stats.chi2.cdf(arg, df=k - 1) ** effective_n(n_arr, constants)
    return float(p) if np.ndim(p) == 0 else p


def critical_divergence(
    n: ArrayLike,
    confidence: float,
    constants: BGConstants,
    n_symbols: int | None = None,
) -> NDArray[np.float64] | float:
    """Smallest ``D_max`` (bits) that is significant at ``confidence`` for length ``n``.

    Inverts :func:`significance`: ``x* = F⁻¹_{k−1}(c^{1/N_eff}) / (β · 2N ln2)``.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError("confidence must lie in (0, 1)")
    k = constants.n_symbols if n_symbols is None else n_symbols
    n_arr = np.asarray(n, dtype=np.float64)
    q = confidence ** (1.0 / effective_n(n_arr, constants))
    x = stats.chi2.ppf(q, df=k - 1) / (constants.beta * 2.0 * n_arr * np.log(2.0))
    return float(x) if np.ndim(x) == 0 else x


def simulate_dmax(
    n: int,
    trials: int,
    rng: np.random.Generator,
    probs: ArrayLike | None = None,
    n_symbols: int = N_SYMBOLS,
    min_len: int = 1,
    max_batch_elements: int = 2_000_000,
) -> NDArray[np.float64]:
    """Monte Carlo sample of ``D_max`` for i.i.d. sequences.

    Args:
        n: sequence length ``N``.
        trials: number of sequences.
        rng: random generator (the only source of randomness).
        probs: ``(k,)`` symbol probabilities; ``None`` for uniform.
        n_symbols: alphabet size ``k``.
        min_len: minimum side length (1 = every split, as in Bernaola-Galván).
        max_batch_elements: cap on ``batch · N · k`` per vectorised batch (memory).

    Returns:
        ``(trials,)`` maxima in bits.
    """
    if n < 2 * min_len:
        raise ValueError("n too small for min_len")
    p = None if probs is None else np.asarray(probs, dtype=np.float64)
    table = xlog2x_table(n)
    batch = max(1, max_batch_elements // (n * n_symbols))
    out = np.empty(trials, dtype=np.float64)
    done = 0
    while done < trials:
        m = min(batch, trials - done)
        seqs = rng.choice(n_symbols, size=(m, n), p=p)
        prof = split_profile(cumulative_counts(seqs, n_symbols), table)
        out[done : done + m] = prof[:, min_len - 1 : n - min_len].max(axis=-1)
        done += m
    return out


@dataclass(frozen=True)
class FitReport:
    """Diagnostics of :func:`fit_constants` (all probabilities as fractions)."""

    constants: BGConstants
    max_abs_cdf_error: float
    rms_cdf_error: float
    per_n: list[dict[str, float]]

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "constants": asdict(self.constants),
            "max_abs_cdf_error": self.max_abs_cdf_error,
            "rms_cdf_error": self.rms_cdf_error,
            "per_n": self.per_n,
        }


def _model_cdf(x: NDArray[np.float64], n: float, a: float, b: float, beta: float, k: int):
    neff = max(a * np.log(n) + b, 1.0)
    return stats.chi2.cdf(beta * 2.0 * n * np.log(2.0) * x, df=k - 1) ** neff


def evaluate_constants(
    dmax_by_n: Mapping[int, NDArray[np.float64]],
    constants: BGConstants,
    n_symbols: int | None = None,
    confidences: Sequence[float] = (0.9, 0.95),
) -> list[dict[str, float]]:
    """Per-``N`` agreement between Monte Carlo ``D_max`` samples and the approximation.

    For each ``N``: the Kolmogorov–Smirnov distance between the empirical and model CDFs,
    and for each confidence ``c`` the empirical rate of ``D_max`` exceeding the model's
    critical value (the false-split rate; should be ``≈ 1 − c``).
    """
    k = constants.n_symbols if n_symbols is None else n_symbols
    rows: list[dict[str, float]] = []
    for n, sample in sorted(dmax_by_n.items()):
        x = np.sort(np.asarray(sample, dtype=np.float64))
        m = x.size
        model = _model_cdf(x, n, constants.a, constants.b, constants.beta, k)
        emp_hi = np.arange(1, m + 1) / m
        emp_lo = np.arange(0, m) / m
        ks = float(max(np.max(np.abs(model - emp_hi)), np.max(np.abs(model - emp_lo))))
        row: dict[str, float] = {"n": int(n), "trials": int(m), "ks": ks}
        for c in confidences:
            crit = critical_divergence(n, c, constants, k)
            row[f"false_split_rate_at_{c:g}"] = float(np.mean(x > crit))
            row[f"empirical_quantile_{c:g}_bits"] = float(np.quantile(x, c))
            row[f"model_critical_{c:g}_bits"] = float(crit)
        rows.append(row)
    return rows


def fit_constants(
    dmax_by_n: Mapping[int, NDArray[np.float64]],
    n_symbols: int = N_SYMBOLS,
    levels: ArrayLike | None = None,
    initial: tuple[float, float, float] = (2.44, -6.15, 0.8),
    source: str = "Monte Carlo fit",
) -> FitReport:
    """Least-squares fit of ``(a, b, β)`` to empirical ``D_max`` distributions.

    Residuals are ``model_CDF(x_q; N) − q`` at the empirical quantiles ``x_q`` of each
    ``N``'s sample for the probability ``levels`` (default: 0.05 … 0.99, denser in the
    upper tail, where the 90 % significance stop lives). ``β`` is fitted on a log scale
    so it stays positive.

    Args:
        dmax_by_n: ``{N: (trials,) D_max sample in bits}`` for at least two ``N``.
        n_symbols: alphabet size ``k`` (``k − 1`` degrees of freedom).
        levels: CDF levels at which to match.
        initial: starting ``(a, b, β)``.
        source: recorded in the returned constants.

    Returns:
        :class:`FitReport` with the constants and per-``N`` diagnostics
        (:func:`evaluate_constants`).
    """
    if len(dmax_by_n) < 2:
        raise ValueError("need samples for at least two sequence lengths")
    lv = (
        np.concatenate([np.linspace(0.05, 0.8, 16), np.linspace(0.82, 0.99, 18)])
        if levels is None
        else np.asarray(levels, dtype=np.float64)
    )
    ns = sorted(dmax_by_n)
    quantiles = {n: np.quantile(np.asarray(dmax_by_n[n]), lv) for n in ns}

    def residuals(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        a, b, log_beta = theta
        beta = float(np.exp(log_beta))
        return np.concatenate([_model_cdf(quantiles[n], n, a, b, beta, n_symbols) - lv for n in ns])

    x0 = np.array([initial[0], initial[1], np.log(initial[2])])
    sol = optimize.least_squares(residuals, x0, method="lm", xtol=1e-12, ftol=1e-12)
    a, b, log_beta = (float(v) for v in sol.x)
    constants = BGConstants(
        a=a, b=b, beta=float(np.exp(log_beta)), n_symbols=n_symbols, source=source
    )
    r = residuals(sol.x)
    return FitReport(
        constants=constants,
        max_abs_cdf_error=float(np.max(np.abs(r))),
        rms_cdf_error=float(np.sqrt(np.mean(r**2))),
        per_n=evaluate_constants(dmax_by_n, constants, n_symbols),
    )
