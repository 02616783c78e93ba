"""Weak-coupling electrode predictor (docs/model.md §7.4–§7.5).

On the *uncoupled* limit cycle (α → 0) the first harmonic Θ(s) of the local
angle gives the harvested power of any electrode at any load (docs/model.md
(7.8)); the best single electrode maximises J = |Θ(s⁺) − Θ(s⁻)|²/(s⁺ − s⁻)
for every circuit, and β_opt = x_opt/ω. The full coupled optimiser built on
it is :mod:`piezoflag.analysis.electrode`, which re-exports these names.

References
----------
docs/model.md §7.4–§7.5; [P15] Piñeirua, Doaré & Michelin, J. Sound Vib. 346
(2015) (electrode placement); seed paper §3.2.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import Circuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "MIN_LENGTH",
    "ElectrodePrediction",
    "angle_harmonic",
    "contiguous_pairs",
    "normalised_power",
    "optimal_x",
    "predict_electrode",
]

FloatArray = NDArray[np.float64]

#: Shortest electrode allowed in the optimisation (unit L).
MIN_LENGTH = 0.02


def _frequency_kw(method: Any, omega: float | None) -> dict[str, float]:
    """``omega=`` for a circuit whose weak-coupling power depends on the drive
    frequency as well as on x (the resonant loads, docs/resonant.md §3)."""
    import inspect

    if omega is not None and "omega" in inspect.signature(method).parameters:
        return {"omega": float(omega)}
    return {}


def normalised_power(
    circuit: Circuit, x: FloatArray | float, omega: float | None = None
) -> Any:
    """p(x) of docs/model.md §5.5 for the circuit (ideal inversion for SSHI;
    at the drive frequency ``omega`` for a resonant load).

    Examples
    --------
    >>> from piezoflag import StandardCircuit
    >>> float(normalised_power(StandardCircuit(alpha=0.1, beta=1.0), 1.0))
    0.25
    """
    f = circuit.normalised_power
    return f(x, **_frequency_kw(f, omega))


def optimal_x(circuit: Circuit, omega: float | None = None) -> float:
    """Weak-coupling optimal x = βω: 1 (resistive) or x_opt(γ) (SSHI); for a
    resonant load at the flapping angular frequency ``omega``.

    Examples
    --------
    >>> from piezoflag import ElectrodePair, SSHICircuit, StandardCircuit
    >>> optimal_x(StandardCircuit(alpha=0.1, beta=1.0))
    1.0
    >>> round(optimal_x(SSHICircuit(alpha=0.1, beta=1.0, q_i=1.9)), 4)
    3.5583
    """
    f = circuit.optimal_x
    return float(f(**_frequency_kw(f, omega)))


def angle_harmonic(
    lc: LimitCycle, s: FloatArray | None = None, n_cycles: int | None = None
) -> tuple[FloatArray, NDArray[np.complex128], float]:
    """First harmonic Θ(s) of the local angle θ(s, t) over whole final cycles.

    Θ(s) = (2/T_w) ∫ θ(s,t) e^{−iωt} dt over the last ``n_cycles`` cycles
    (between up-crossings of y(1,t)), θ = y' + y'³/6 (docs/model.md §2.4).

    Parameters
    ----------
    lc
        A saturated limit cycle (normally the uncoupled one).
    s
        Arc-length points, shape (n_s,); default 201 points on [0, 1].
    n_cycles
        Cycles averaged; default ``lc.solution.options.average_cycles``.

    Returns
    -------
    s : ndarray, shape (n_s,)
    theta : ndarray of complex, shape (n_s,)
        Θ(s) (θ(s,t) ≈ Re(Θ e^{iωt})).
    omega : float
        ω = 2π/T.

    Raises
    ------
    ValueError
        If the run holds fewer than two whole cycles.
    """
    sol = lc.solution
    s = np.linspace(0.0, 1.0, 201) if s is None else np.asarray(s, dtype=float)
    cyc = sol.cycles
    k = n_cycles if n_cycles is not None else sol.options.averaged_cycles
    k = min(k, len(cyc) - 2)
    if k < 1:
        raise ValueError(
            f"angle_harmonic needs a run with at least 3 up-crossings (got "
            f"{len(cyc)}); the limit cycle status is {lc.status.name}."
        )
    t0, t1 = float(cyc[-1 - k, 0]), float(cyc[-1, 0])
    win = (sol.t >= t0) & (sol.t <= t1)
    t = sol.t[win]
    omega = 2.0 * math.pi * k / (t1 - t0)
    theta = sol.angle_field(s, win)  # (n_t, n_s); any model and basis
    e = np.exp(-1j * omega * t)
    th = 2.0 * np.trapezoid(theta * e[:, None], t, axis=0) / (t[-1] - t[0])
    return s, th, omega


def contiguous_pairs(
    circuit: Circuit, splits: tuple[float, ...], betas: tuple[float, ...]
) -> tuple[ElectrodePair, ...]:
    """Pairs tiling [0, 1] at ``splits``, each with ``circuit`` at its own β.

    Examples
    --------
    >>> from piezoflag import ElectrodePair, SSHICircuit, StandardCircuit
    >>> ps = contiguous_pairs(StandardCircuit(alpha=0.1, beta=1.0), (0.4,), (1.0, 2.0))
    >>> [(p.s_minus, p.s_plus, p.circuit.beta) for p in ps]
    [(0.0, 0.4, 1.0), (0.4, 1.0, 2.0)]
    """
    edges = (0.0, *splits, 1.0)
    if len(betas) != len(edges) - 1:
        raise ValueError(
            f"need one beta per pair: {len(edges) - 1} pairs (got {len(betas)} betas)."
        )
    return tuple(
        ElectrodePair(
            s_minus=a, s_plus=b, circuit=dataclasses.replace(circuit, beta=bt)
        )
        for a, b, bt in zip(edges[:-1], edges[1:], betas, strict=True)
    )


@dataclass(frozen=True, kw_only=True)
class ElectrodePrediction:
    """Weak-coupling prediction (docs/model.md §7.4–§7.5).

    Attributes
    ----------
    s_minus, s_plus : float
        Best single electrode, maximising ``J = |ΔΘ|²/ℓ`` (``n_pairs == 1``).
    splits : tuple of float
        Best split points for contiguous pairs (``n_pairs > 1``), else ().
    objective, objective_full : float
        ``Σ_p |ΔΘ_p|²/ℓ_p`` at the optimum and for one full-length pair.
    omega, amplitude : float
        ω and A of the uncoupled cycle.
    beta : float
        β_opt = x_opt/ω for the circuit.
    efficiency, efficiency_full : float
        Predicted η = 2P/(M* A) at the optimum and for the full electrode.
    s, theta : ndarray
        The arc-length grid and Θ(s) used.
    """

    s_minus: float
    s_plus: float
    splits: tuple[float, ...]
    objective: float
    objective_full: float
    omega: float
    amplitude: float
    beta: float
    efficiency: float
    efficiency_full: float
    s: FloatArray = field(repr=False)
    theta: NDArray[np.complex128] = field(repr=False)
    base: LimitCycle = field(repr=False)

    @property
    def gain(self) -> float:
        """Predicted η gain over the full-length electrode."""
        return self.objective / self.objective_full

    def pairs(self, circuit: Circuit) -> tuple[ElectrodePair, ...]:
        """The predicted electrode(s), with ``circuit`` at the predicted β."""
        if self.splits:
            return contiguous_pairs(
                circuit, self.splits, (self.beta,) * (len(self.splits) + 1)
            )
        return (
            ElectrodePair(
                s_minus=self.s_minus,
                s_plus=self.s_plus,
                circuit=dataclasses.replace(circuit, beta=self.beta),
            ),
        )

    def efficiency_of(
        self,
        flag: FlagParams,
        circuit: Circuit,
        s_minus: float,
        s_plus: float,
        beta: float,
    ) -> float:
        """Predicted η of one electrode [s⁻, s⁺] at load β (docs/model.md (7.8))."""
        spl = CubicSpline(self.s, self.theta)
        d = float(abs(spl(s_plus) - spl(s_minus))) ** 2  # a scalar: s± are floats
        p = float(normalised_power(circuit, beta * self.omega, self.omega))
        power = (
            circuit.alpha**2
            * self.omega
            * d
            * p
            / (flag.u_star**2 * (s_plus - s_minus))
        )
        return 2.0 * power / (flag.m_star * self.amplitude)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "s_minus": self.s_minus,
            "s_plus": self.s_plus,
            "splits": list(self.splits),
            "objective": self.objective,
            "objective_full": self.objective_full,
            "gain": self.gain,
            "omega": self.omega,
            "amplitude": self.amplitude,
            "beta": self.beta,
            "efficiency": self.efficiency,
            "efficiency_full": self.efficiency_full,
        }


def predict_electrode(
    flag: FlagParams,
    circuit: Circuit,
    *,
    n_pairs: int = 1,
    n_grid: int = 201,
    options: SolverOptions | None = None,
    base: LimitCycle | None = None,
) -> ElectrodePrediction:
    """Weak-coupling optimal electrode(s) and load (docs/model.md §7.4–§7.5).

    Parameters
    ----------
    flag
        Flag parameters.
    circuit
        Circuit (its α and γ are used; its β is ignored).
    n_pairs
        1: one pair [s⁻, s⁺] anywhere. 2 or more: contiguous pairs tiling
        [0, 1]; the split points are optimised (on the grid for 2 pairs).
    n_grid
        Points of the s grid on which J is maximised exhaustively.
    options
        Solver options of the uncoupled run.
    base
        A precomputed uncoupled :class:`LimitCycle` (saves one run).

    Returns
    -------
    ElectrodePrediction

    Examples
    --------
    >>> import dataclasses
    >>> from piezoflag.case import PAPER_FLAG
    >>> from piezoflag import ElectrodePair, SSHICircuit, StandardCircuit
    >>> pr = predict_electrode(dataclasses.replace(PAPER_FLAG, n_modes=6),
    ...     StandardCircuit(alpha=0.1, beta=1.0))
    >>> pr.gain > 1.0, 0.0 <= pr.s_minus < pr.s_plus <= 1.0
    (True, True)
    """
    if isinstance(n_pairs, bool) or not isinstance(n_pairs, int) or n_pairs < 1:
        raise ValueError(f"n_pairs must be an integer >= 1 (got n_pairs={n_pairs!r}).")
    lc = base if base is not None else limit_cycle(flag, (), options)
    if not lc.fluttering:
        raise ValueError(
            "the uncoupled flag does not flutter at these parameters "
            f"(status {lc.status.name}); no electrode can harvest."
        )
    s, th, omega = angle_harmonic(lc, np.linspace(0.0, 1.0, n_grid))
    full = float(abs(th[-1] - th[0]) ** 2)
    i, j = np.triu_indices(n_grid, k=1)
    ell = s[j] - s[i]
    ok = ell >= MIN_LENGTH - 1e-12
    splits: tuple[float, ...]
    if n_pairs == 1:
        jv = np.where(ok, np.abs(th[j] - th[i]) ** 2 / ell, -np.inf)
        k = int(np.argmax(jv))
        sm, sp, best, splits = float(s[i[k]]), float(s[j[k]]), float(jv[k]), ()
    else:
        # contiguous tiling: exhaustive for 2 pairs, equal split refined by NM beyond
        def obj(spl: tuple[float, ...]) -> float:
            edges = np.array([0.0, *spl, 1.0])
            if np.any(np.diff(edges) < MIN_LENGTH):
                return -np.inf
            d = CubicSpline(s, th)(edges)
            return float(np.sum(np.abs(np.diff(d)) ** 2 / np.diff(edges)))

        if n_pairs == 2:
            vals = [obj((float(x),)) for x in s[1:-1]]
            splits = (float(s[1 + int(np.argmax(vals))]),)
        else:
            x0 = np.linspace(0, 1, n_pairs + 1)[1:-1]

            def neg_obj(x: NDArray[np.float64]) -> float:
                return -obj(tuple(np.sort(x)))

            r = minimize(
                neg_obj,
                x0,
                method="Nelder-Mead",
                options={"xatol": 1e-4, "fatol": 1e-10},
            )
            splits = tuple(float(v) for v in np.sort(r.x))
        best = obj(splits)
        sm, sp = 0.0, 1.0
    x_opt = optimal_x(circuit, omega)
    beta = x_opt / omega
    p = float(normalised_power(circuit, x_opt, omega))
    scale = (
        2.0
        * circuit.alpha**2
        * omega
        * p
        / (flag.u_star**2 * flag.m_star * lc.amplitude)
    )
    return ElectrodePrediction(
        s_minus=sm,
        s_plus=sp,
        splits=splits,
        objective=best,
        objective_full=full,
        omega=omega,
        amplitude=lc.amplitude,
        beta=beta,
        efficiency=scale * best,
        efficiency_full=scale * full,
        s=s,
        theta=th,
        base=lc,
    )
