"""Electrode pairs: a span, or signed segments, of patches wired to one circuit."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from piezoflag.circuits.base import CircuitParams
from piezoflag.circuits.registry import CIRCUIT_KINDS, Circuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.errors import check_finite, check_range

__all__ = ["ElectrodePair", "alpha_lineic", "alpha_per_patch"]


@dataclass(frozen=True, kw_only=True, slots=True)
class ElectrodePair:
    """A pair of piezoelectric patches on opposite faces, with its circuit.

    Parameters
    ----------
    s_minus, s_plus
        Span [s⁻, s⁺] of the pair along the flag, 0 ≤ s⁻ < s⁺ ≤ 1 (docs/model.md
        §1.3). Ignored when ``segments`` is given.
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
            if not b > a:
                raise ValueError(
                    f"electrode must satisfy 0 <= s_minus < s_plus <= 1 (got "
                    f"s_minus={a}, s_plus={b})."
                )
            object.__setattr__(self, "s_minus", a)
            object.__setattr__(self, "s_plus", b)
        else:
            segs = []
            for k, seg in enumerate(self.segments):
                if len(seg) != 3:
                    raise ValueError(
                        f"segments[{k}] must be (s0, s1, sign) (got {seg!r})."
                    )
                s0 = check_range(f"segments[{k}].s0", seg[0], low=0.0, high=1.0)
                s1 = check_range(f"segments[{k}].s1", seg[1], low=0.0, high=1.0)
                sg = check_finite(f"segments[{k}].sign", seg[2])
                if not s1 > s0 or sg not in (1.0, -1.0):
                    raise ValueError(
                        f"segments[{k}] must have s0 < s1 and sign ±1 (got {seg!r})."
                    )
                segs.append((s0, s1, sg))
            if not segs:
                raise ValueError("segments must hold at least one (s0, s1, sign).")
            segs.sort()
            for (a0, a1, _), (b0, _, _) in itertools.pairwise(segs):
                if b0 < a1:
                    raise ValueError(
                        f"segments overlap: [{a0}, {a1}] and [{b0}, ...] (got "
                        f"segments={self.segments!r})."
                    )
            object.__setattr__(self, "segments", tuple(segs))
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
