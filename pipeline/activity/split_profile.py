"""Vectorised Jensen–Shannon divergence of every split point of a symbol sequence.

For a sequence ``s`` of length ``N`` and a split at position ``i`` (left ``s[:i]``, right
``s[i:]``, so ``1 ≤ i ≤ N − 1``) with ML distributions ``p_l, p_r`` and weights ``i/N``,
``(N−i)/N`` the JS divergence is (bits)::

    D(i) = H(p) − (i/N) H(p_l) − ((N−i)/N) H(p_r)

With cumulative counts ``C[i, x] = #{j < i : s[j] = x}`` and ``n·H(c/n) = n log2 n −
Σ_x c_x log2 c_x`` this is::

    N · D(i) = [N log2 N − Σ xlx(C[N])] − [i log2 i − Σ xlx(C[i])]
               − [(N−i) log2(N−i) − Σ xlx(C[N] − C[i])]

where ``xlx(c) = c log2 c`` is read from a table of integers, so the whole profile costs
``O(N · k)`` and is batched over leading axes (used by the Monte Carlo calibration).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .distributions import N_SYMBOLS

__all__ = ["best_split", "cumulative_counts", "split_profile", "xlog2x_table"]


def xlog2x_table(n_max: int) -> NDArray[np.float64]:
    """``table[c] = c · log2 c`` for integers ``c = 0 .. n_max`` (``table[0] = 0``)."""
    c = np.arange(n_max + 1, dtype=np.float64)
    out = np.zeros_like(c)
    out[1:] = c[1:] * np.log2(c[1:])
    return out


def cumulative_counts(symbols: ArrayLike, n_symbols: int = N_SYMBOLS) -> NDArray[np.int32]:
    """Cumulative one-hot counts.

    Args:
        symbols: ``(..., N)`` integer symbols in ``0 .. n_symbols − 1``.

    Returns:
        ``(..., N + 1, k)`` int32 array ``C`` with ``C[..., i, x]`` the number of ``x`` in
        the first ``i`` symbols (``C[..., 0, :] = 0``).
    """
    s = np.asarray(symbols)
    if s.ndim < 1:
        raise ValueError("symbols must have a sequence axis")
    if s.size and (s.min() < 0 or s.max() >= n_symbols):
        raise ValueError(f"symbols must lie in 0..{n_symbols - 1}")
    onehot = (s[..., None] == np.arange(n_symbols)).astype(np.int32)
    out = np.zeros((*s.shape[:-1], s.shape[-1] + 1, n_symbols), dtype=np.int32)
    np.cumsum(onehot, axis=-2, out=out[..., 1:, :])
    return out


def split_profile(
    cum: NDArray[np.integer], table: NDArray[np.float64] | None = None
) -> NDArray[np.float64]:
    """JS divergence (bits) of every split of the sequence(s) behind ``cum``.

    Args:
        cum: ``(..., N + 1, k)`` cumulative counts from :func:`cumulative_counts`
            (``N ≥ 2``).
        table: optional precomputed :func:`xlog2x_table` with at least ``N + 1`` entries.

    Returns:
        ``(..., N − 1)`` array; entry ``i − 1`` is ``D(i)``, the divergence of the split
        into ``s[:i]`` and ``s[i:]``, for ``i = 1 .. N − 1``.
    """
    n = cum.shape[-2] - 1
    if n < 2:
        raise ValueError("need at least two symbols to split")
    if table is None or table.shape[0] < n + 1:
        table = xlog2x_table(n)
    left = cum[..., 1:n, :]
    total = cum[..., n : n + 1, :]
    right = total - left
    i = np.arange(1, n, dtype=np.int64)
    whole = table[n] - table[total[..., 0, :]].sum(axis=-1, keepdims=True)
    lterm = table[i] - table[left].sum(axis=-1)
    rterm = table[n - i] - table[right].sum(axis=-1)
    d = (whole - lterm - rterm) / n
    return np.maximum(d, 0.0)


def best_split(
    symbols: ArrayLike, n_symbols: int = N_SYMBOLS, min_len: int = 1
) -> tuple[int, float]:
    """Split position maximising the weighted JS divergence.

    Args:
        symbols: ``(N,)`` symbols.
        n_symbols: alphabet size ``k``.
        min_len: minimum length of each side; candidate positions are
            ``min_len ≤ i ≤ N − min_len``.

    Returns:
        ``(i, D_max)``: the left part is ``symbols[:i]``; ``D_max`` in bits. Ties go to the
        smallest ``i``.

    Raises:
        ValueError: if ``N < 2 · min_len``.
    """
    if min_len < 1:
        raise ValueError("min_len must be >= 1")
    s = np.asarray(symbols)
    n = s.shape[-1]
    if n < 2 * min_len:
        raise ValueError(f"sequence of length {n} cannot be split with min_len={min_len}")
    prof = split_profile(cumulative_counts(s, n_symbols))
    window = prof[min_len - 1 : n - min_len]
    j = int(np.argmax(window))
    return j + min_len, float(window[j])
