"""Monte Carlo calibration of the Bernaola-Galván constants (a, b, β) for k = 9 symbols.

For every sequence length N of a grid, draw ``--trials`` i.i.d. uniform sequences over the
nine canonical displacements, compute the maximal weighted Jensen–Shannon divergence
``D_max`` over all split points (bits), and fit

    P(D_max ≤ x) ≈ F_8(β · 2N ln2 · x) ** (a ln N + b)

by least squares on the empirical CDFs (``pipeline.activity.bernaola_galvan``). As a
robustness check the uniform fit is also evaluated on two non-uniform i.i.d. sources that
resemble the laser data (a mostly-stationary person and a person walking mostly in two
neighbouring directions), and constants are fitted to those for reference.

The result (constants, fit diagnostics, settings: seed, N grid, trials, software
versions) is written to ``pipeline/activity/bg_constants_k9.json``, which the
segmentation loads by default. Rerun with e.g.::

    python bench/calibrate_bernaola_galvan.py --trials 20000 --seed 20240601

Every (source, N) pair draws from its own child of ``np.random.SeedSequence(seed)``, so
the result depends only on the arguments.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy

from pipeline.activity.bernaola_galvan import (
    DEFAULT_CONSTANTS_PATH,
    PUBLISHED_K4,
    BGConstants,
    FitReport,
    evaluate_constants,
    fit_constants,
    simulate_dmax,
)
from pipeline.activity.distributions import N_SYMBOLS

DEFAULT_N_GRID = (50, 75, 100, 150, 200, 300, 500, 750, 1000, 1500, 2000)

NONUNIFORM_SOURCES: dict[str, list[float]] = {
    # A mostly stationary person: symbol 0 dominates, moves spread evenly.
    "stationary_heavy": [0.6] + [0.05] * 8,
    # A walker: two neighbouring direction sectors dominate.
    "walking_two_sectors": [0.1, 0.4, 0.3, 0.05, 0.05, 0.025, 0.025, 0.025, 0.025],
}


def _samples(
    probs: list[float] | None,
    n_grid: list[int],
    trials: int,
    seeds: list[np.random.SeedSequence],
) -> dict[int, np.ndarray]:
    out: dict[int, np.ndarray] = {}
    for n, ss in zip(n_grid, seeds, strict=True):
        out[n] = simulate_dmax(n, trials, np.random.default_rng(ss), probs=probs)
    return out


def _summary(rows: list[dict[str, float]]) -> dict[str, float]:
    r90 = np.array([r["false_split_rate_at_0.9"] for r in rows])
    r95 = np.array([r["false_split_rate_at_0.95"] for r in rows])
    ks = np.array([r["ks"] for r in rows])
    return {
        "max_ks": float(ks.max()),
        "false_split_rate_at_0.9_min": float(r90.min()),
        "false_split_rate_at_0.9_max": float(r90.max()),
        "false_split_rate_at_0.95_min": float(r95.min()),
        "false_split_rate_at_0.95_max": float(r95.max()),
    }


def _parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line (see :func:`main`)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20000, help="sequences per N (uniform)")
    ap.add_argument(
        "--nonuniform-trials", type=int, default=4000, help="sequences per N (each non-uniform)"
    )
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument(
        "--n-grid", type=int, nargs="+", default=list(DEFAULT_N_GRID), help="sequence lengths"
    )
    ap.add_argument("--out", type=Path, default=DEFAULT_CONSTANTS_PATH)
    return ap.parse_args(argv)


def _print_fit(report: FitReport, t0: float) -> None:
    """Print the uniform fit's constants and its per-N checks (``t0``: start, s)."""
    c = report.constants
    print(
        f"uniform fit: a={c.a:.4f} b={c.b:.4f} beta={c.beta:.4f} "
        f"max|dCDF|={report.max_abs_cdf_error:.4f} ({time.perf_counter() - t0:.1f}s)"
    )
    for row in report.per_n:
        print(
            f"  N={row['n']:5d} KS={row['ks']:.4f} "
            f"false@0.9={row['false_split_rate_at_0.9']:.4f} "
            f"false@0.95={row['false_split_rate_at_0.95']:.4f}"
        )


def _nonuniform_checks(
    n_grid: list[int], trials: int, seeds: list[np.random.SeedSequence], c: BGConstants
) -> dict[str, object]:
    """Per non-uniform source (one seed sequence each): how the uniform constants ``c``
    do on it, and its own fit; prints a line per source."""
    nonuniform: dict[str, object] = {}
    for (name, probs), ss in zip(NONUNIFORM_SOURCES.items(), seeds, strict=True):
        sample = _samples(probs, n_grid, trials, ss.spawn(len(n_grid)))
        rows = evaluate_constants(sample, c, n_symbols=N_SYMBOLS)
        own = fit_constants(sample, n_symbols=N_SYMBOLS, source=f"Monte Carlo, {name}")
        nonuniform[name] = {
            "probs": probs,
            "trials": trials,
            "uniform_constants_on_this_source": {"summary": _summary(rows), "per_n": rows},
            "own_fit": {
                "a": own.constants.a,
                "b": own.constants.b,
                "beta": own.constants.beta,
                "max_abs_cdf_error": own.max_abs_cdf_error,
            },
        }
        s = _summary(rows)
        print(
            f"{name}: uniform constants give false@0.9 in "
            f"[{s['false_split_rate_at_0.9_min']:.3f}, {s['false_split_rate_at_0.9_max']:.3f}]; "
            f"own fit a={own.constants.a:.3f} b={own.constants.b:.3f} "
            f"beta={own.constants.beta:.3f}"
        )
    return nonuniform


def main(argv: list[str] | None = None) -> int:
    args = _parse_args(argv)
    n_grid = sorted(set(args.n_grid))
    root = np.random.SeedSequence(args.seed)
    src_seeds = root.spawn(1 + len(NONUNIFORM_SOURCES))
    t0 = time.perf_counter()

    uniform = _samples(None, n_grid, args.trials, src_seeds[0].spawn(len(n_grid)))
    report = fit_constants(
        uniform,
        n_symbols=N_SYMBOLS,
        source=f"Monte Carlo, i.i.d. uniform, k=9, seed={args.seed}, trials={args.trials}",
    )
    c = report.constants
    _print_fit(report, t0)
    published_rows = evaluate_constants(uniform, PUBLISHED_K4, n_symbols=N_SYMBOLS)
    nonuniform = _nonuniform_checks(n_grid, args.nonuniform_trials, src_seeds[1:], c)

    result = {
        "description": (
            "Bernaola-Galvan approximation P(D_max<=x) ~ F_{k-1}(beta*2N*ln2*x)^(a*ln N+b), "
            "D_max in bits = max over all split points (min_len=1) of the weighted JS "
            "divergence (weights n_left/N, n_right/N) of ML distributions; constants fitted "
            "by least squares on the empirical CDF of i.i.d. uniform sequences."
        ),
        "constants": {"a": c.a, "b": c.b, "beta": c.beta, "n_symbols": c.n_symbols},
        "fit": {
            "max_abs_cdf_error_at_fit_levels": report.max_abs_cdf_error,
            "rms_cdf_error_at_fit_levels": report.rms_cdf_error,
            "summary": _summary(report.per_n),
            "per_n": report.per_n,
        },
        "published_k4_constants_on_k9_uniform": {
            "constants": {"a": PUBLISHED_K4.a, "b": PUBLISHED_K4.b, "beta": PUBLISHED_K4.beta},
            "summary": _summary(published_rows),
        },
        "nonuniform_checks": nonuniform,
        "settings": {
            "seed": args.seed,
            "n_grid": n_grid,
            "trials": args.trials,
            "nonuniform_trials": args.nonuniform_trials,
            "min_len": 1,
            "n_symbols": N_SYMBOLS,
            "seeding": "SeedSequence(seed).spawn(1+#nonuniform)[source].spawn(len(n_grid))[i]",
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "runtime_s": round(time.perf_counter() - t0, 1),
        },
    }
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out} in {time.perf_counter() - t0:.1f}s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
