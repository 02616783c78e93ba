"""Electrode pairs: a span, or signed segments, of patches wired to one circuit."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from piezoflag.circuits.base import CircuitParams
from piezoflag.circuits.registry import CIRCUIT_KINDS, Circuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.errors import check_finite, check_range

__all__ = [
    "MIN_ELECTRODE_LENGTH",
    "ElectrodePair",
    "alpha_lineic",
    "alpha_per_patch",
    "check_pairs_disjoint",
    "pair_overlap",
]

#: Shortest electrode (part) accepted, in units of L: far below any patch, and
#: what keeps the coupling α/(U* ℓ) finite (a subnormal ℓ overflows it).
MIN_ELECTRODE_LENGTH = 1e-9

#: Rounding allowed where two electrodes touch: a common stretch counts as an
#: overlap when it is longer than this or than half the shorter of the two
#: parts (pairs that only touch, e.g. [0, 0.5] and [0.5, 1], tile the flag and
#: are fine; two identical tiny pairs still overlap).
OVERLAP_TOL = 1e-12


@dataclass(frozen=True, kw_only=True, slots=True)
class ElectrodePair:
    """A pair of piezoelectric patches on opposite faces, with its circuit.

    Parameters
    ----------
    s_minus, s_plus
        Span [s⁻, s⁺] of the pair along the flag, 0 ≤ s⁻ < s⁺ ≤ 1 (docs/model.md
        §1.3), at least :data:`MIN_ELECTRODE_LENGTH` long. Ignored when
        ``segments`` is given.
    circuit
        The output circuit of this pair.
    segments
        Optional general polarization function: a tuple of ``(s0, s1, sign)``
        with sign ±1, non-overlapping sub-electrodes wired in one circuit
        (docs/model.md §3.1). Then Δθ_p = Σ sign·[θ]_seg and ℓ_p = Σ (s1 − s0).

    Examples
    --------
    >>> p = ElectrodePair(s_minus=0.2, s_plus=0.7,
    ...     circuit=StandardCircuit(alpha=0.1, beta=1.0))
    >>> round(p.length, 12), p.parts
    (0.5, ((0.2, 0.7, 1.0),))
    """

    s_minus: float = 0.0
    s_plus: float = 1.0
    circuit: Circuit = field(
        default_factory=lambda: StandardCircuit(alpha=0.0, beta=1.0)
    )
    segments: tuple[tuple[float, float, float], ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.circuit, CircuitParams):
            raise TypeError(
                "circuit must be a circuit's parameters (one of "
                f"{', '.join(c.__name__ for c in CIRCUIT_KINDS.values())}, or any "
                "object with kind, alpha, beta and hybrid(u_star=, ell=)) "
                f"(got {type(self.circuit).__name__})."
            )
        if self.segments is None:
            a = check_range("s_minus", self.s_minus, low=0.0, high=1.0)
            b = check_range("s_plus", self.s_plus, low=0.0, high=1.0)
            if not b - a >= MIN_ELECTRODE_LENGTH:
                raise ValueError(
                    f"electrode must satisfy 0 <= s_minus < s_plus <= 1 with "
                    f"s_plus - s_minus >= {MIN_ELECTRODE_LENGTH:g} (got "
                    f"s_minus={a}, s_plus={b})."
                )
            object.__setattr__(self, "s_minus", a)
            object.__setattr__(self, "s_plus", b)
        else:
            segs = _check_segments(self.segments)
            object.__setattr__(self, "segments", segs)
            object.__setattr__(self, "s_minus", segs[0][0])
            object.__setattr__(self, "s_plus", segs[-1][1])

    @property
    def parts(self) -> tuple[tuple[float, float, float], ...]:
        """Signed segments ``(s0, s1, sign)`` of the polarization function."""
        if self.segments is not None:
            return self.segments
        return ((self.s_minus, self.s_plus, 1.0),)

    @property
    def length(self) -> float:
        """ℓ_p = ∫|P_p| ds, the pair's non-dimensional electrode length."""
        return float(sum(s1 - s0 for s0, s1, _ in self.parts))


def _check_segments(segments: Any) -> tuple[tuple[float, float, float], ...]:
    """Validate ``segments`` (a sequence of ``(s0, s1, sign)``), sorted by s0."""
    shape = "a list of (s0, s1, sign) triples, e.g. [[0.0, 0.5, 1], [0.5, 1.0, -1]]"
    if not _is_sequence(segments):
        raise TypeError(
            f"segments must be {shape} (got segments={segments!r} of type "
            f"{type(segments).__name__})."
        )
    segs = []
    for k, seg in enumerate(segments):
        if not _is_sequence(seg) or len(seg) != 3:
            raise ValueError(
                f"segments[{k}] must be (s0, s1, sign) with 0 <= s0 < s1 <= 1 and "
                f"sign +1 or -1 (got segments[{k}]={seg!r})."
            )
        s0 = check_range(f"segments[{k}].s0", seg[0], low=0.0, high=1.0)
        s1 = check_range(f"segments[{k}].s1", seg[1], low=0.0, high=1.0)
        sg = check_finite(f"segments[{k}].sign", seg[2])
        if not s1 - s0 >= MIN_ELECTRODE_LENGTH or sg not in (1.0, -1.0):
            raise ValueError(
                f"segments[{k}] must have s0 < s1 (s1 - s0 >= "
                f"{MIN_ELECTRODE_LENGTH:g}) and sign +1 or -1 (got "
                f"segments[{k}]={seg!r})."
            )
        segs.append((s0, s1, sg))
    if not segs:
        raise ValueError(
            f"segments must hold at least one (s0, s1, sign) (got {shape})."
        )
    segs.sort()
    for (a0, a1, _), (b0, b1, _) in itertools.pairwise(segs):
        if b0 < a1:
            raise ValueError(
                f"segments overlap: [{a0:g}, {a1:g}] and [{b0:g}, {b1:g}] (got "
                f"segments={segments!r}); sub-electrodes of one pair must be disjoint."
            )
    return tuple(segs)


def _is_sequence(x: Any) -> bool:
    """A list, tuple or array (not a string or a mapping)."""
    if isinstance(x, np.ndarray):
        return x.ndim >= 1
    return isinstance(x, Sequence) and not isinstance(x, str | bytes)


def pair_overlap(a: ElectrodePair, b: ElectrodePair) -> tuple[float, float] | None:
    """The first stretch ``(s0, s1)`` of the flag covered by both pairs, or ``None``.

    Stretches shorter than :data:`OVERLAP_TOL` and than half the shorter part
    (pairs that touch, up to rounding) do not count.

    Examples
    --------
    >>> c = StandardCircuit(alpha=0.1, beta=1.0)
    >>> pair_overlap(ElectrodePair(s_plus=0.6, circuit=c),
    ...              ElectrodePair(s_minus=0.4, circuit=c))
    (0.4, 0.6)
    >>> pair_overlap(ElectrodePair(s_plus=0.5, circuit=c),
    ...              ElectrodePair(s_minus=0.5, circuit=c)) is None
    True
    """
    for a0, a1, _ in a.parts:
        for b0, b1, _ in b.parts:
            lo, hi = max(a0, b0), min(a1, b1)
            if hi - lo > min(OVERLAP_TOL, 0.5 * min(a1 - a0, b1 - b0)):
                return lo, hi
    return None


def check_pairs_disjoint(pairs: Sequence[ElectrodePair]) -> None:
    """Refuse two pairs whose electrodes cover a common stretch of the flag.

    Each pair is a set of patches bonded to the flag; two pairs over the same
    stretch would be the same material wired to two circuits, which the model
    (one patch layer, docs/model.md §3.1) does not describe. Pairs numbered
    from 1, as in a case file's ``[[pairs]]`` tables.

    Raises
    ------
    ValueError
        Naming both pairs, their spans and the common stretch.

    Examples
    --------
    >>> c = StandardCircuit(alpha=0.1, beta=1.0)
    >>> check_pairs_disjoint([ElectrodePair(circuit=c), ElectrodePair(circuit=c)])
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: pairs #1 (s in [0, 1]) and #2 (s in [0, 1]) overlap on s in [0, 1]: ...
    """
    pairs = tuple(pairs)
    for (i, a), (j, b) in itertools.combinations(enumerate(pairs, start=1), 2):
        common = pair_overlap(a, b)
        if common is not None:
            raise ValueError(
                f"pairs #{i} ({_span(a)}) and #{j} ({_span(b)}) overlap on s in "
                f"[{common[0]:g}, {common[1]:g}]: two pairs cannot cover the same "
                "stretch of the flag (their patches would be the same material); "
                "move s_minus/s_plus apart, or set allow_overlapping_pairs = true "
                "at the top of the case file for stacked patch layers."
            )


def _span(p: ElectrodePair) -> str:
    return " and ".join(f"s in [{s0:g}, {s1:g}]" for s0, s1, _ in p.parts)


def alpha_per_patch(alpha: float, ell: float) -> float:
    """Per-patch coupling α_p = χ√(L/(B C_p)) = α/√ℓ_p from the lineic α.

    docs/model.md §1.3: with the per-patch convention the voltage is also rescaled,
    v_per_patch = √ℓ_p v_lineic; trajectories are then identical (T18).

    Examples
    --------
    >>> round(alpha_per_patch(0.5, 0.25), 12)
    1.0
    """
    a = check_range("alpha", alpha, low=0.0)
    ell_ = check_range("ell", ell, low=0.0, high=1.0, low_open=True)
    return a / math.sqrt(ell_)


def alpha_lineic(alpha_p: float, ell: float) -> float:
    """Inverse of :func:`alpha_per_patch`: α = α_p √ℓ_p.

    Examples
    --------
    >>> round(alpha_lineic(alpha_per_patch(0.3, 0.4), 0.4), 12)
    0.3
    """
    a = check_range("alpha_p", alpha_p, low=0.0)
    ell_ = check_range("ell", ell, low=0.0, high=1.0, low_open=True)
    return a * math.sqrt(ell_)
