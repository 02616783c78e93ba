"""Electrode placement: weak-coupling predictor and full optimisation.

Two tools to choose the span [s⁻, s⁺] of a harvesting pair (or the split
points of several contiguous pairs), jointly with the load β:

* :func:`predict_electrode`, the weak-coupling predictor of docs/model.md §7.4–§7.5
  (in :mod:`piezoflag.analysis.electrode_predictor`, re-exported here).
  On the *uncoupled* limit cycle (α → 0) the first harmonic
  Θ(s) = (2/T)∫θ(s,t)e^{−iωt}dt of the local angle is computed, and the
  harvested power of a pair under a prescribed Δθ_p = Re(Θ_p e^{iωt}) is
  (docs/model.md (7.8), docs/model.md §5.5)

      ⟨P_p⟩ = α² ω |Θ(s⁺) − Θ(s⁻)|² p(βω) / (U*² ℓ_p),

  with p = p_standard (x/(2(1+x²))) or p_sshi(x, γ). The circuit factor
  separates, so the best single electrode maximises
  J = |Θ(s⁺) − Θ(s⁻)|²/(s⁺ − s⁻) for *every* circuit, and β_opt = x_opt/ω
  (x_opt = 1 for the resistive load, :func:`~piezoflag.circuits.sshi_optimum`
  for SSHI). It costs one uncoupled simulation.
* :func:`optimize_electrode`, the optimum of the full coupled model: a global
  coarse grid over the electrode geometry (evaluated with the full model at
  the predicted β, or with the predictor in ``grid="predictor"`` mode), then a
  bounded Nelder–Mead refinement on (s⁻, s⁺, log β) — or on (split points,
  log β_p) for several pairs. Runs outside the cubic model's validity
  (``LimitCycle.valid`` False), blow-ups and non-fluttering runs are
  inadmissible (objective 0).

References
----------
docs/model.md §7.4–§7.5 (weak-coupling energy formula); [P15] Piñeirua, Doaré &
Michelin, J. Sound Vib. 346 (2015) (electrode placement); seed paper §3.2.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from piezoflag.analysis.electrode_predictor import (
    MIN_LENGTH,
    ElectrodePrediction,
    angle_harmonic,
    contiguous_pairs,
    optimal_x,
    predict_electrode,
)
from piezoflag.analysis.feedback import (
    ProgressCallback,
    ProgressUpdate,
    ResultWarning,
    check_progress,
    doubt,
    results_quiet,
)
from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.circuits.base import CircuitParams
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import Circuit
from piezoflag.model.layout import StateLayout
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "ElectrodeOptimum",
    "ElectrodePrediction",
    "angle_harmonic",
    "contiguous_pairs",
    "coupled_start",
    "optimal_x",
    "optimize_electrode",
    "predict_electrode",
]

FloatArray = NDArray[np.float64]

#: β range searched (flow units).
BETA_BOUNDS = (0.02, 200.0)


@dataclass(frozen=True, kw_only=True)
class ElectrodeOptimum:
    """Optimum of the full coupled model (:func:`optimize_electrode`).

    Attributes
    ----------
    pairs : tuple of ElectrodePair
        Optimal pair(s), with the optimal β in their circuits.
    efficiency : float
        η at the optimum (full model).
    result : LimitCycle
        The limit cycle at the optimum.
    prediction : ElectrodePrediction
        The weak-coupling first guess.
    full_length : dict
        η, β and A of the best full-length single pair found on the way
        (``None`` entries if not evaluated).
    n_evaluations : int
        Number of full-model limit cycles computed.
    history : list of dict
        Every evaluation: geometry, β, η, validity.
    valid : bool
        The optimum is inside the model's validity range (always, with
        ``valid_only=True``; else False is flagged by a
        :class:`~piezoflag.analysis.feedback.ResultWarning`).
    n_invalid : int
        Evaluations outside the validity range (excluded with
        ``valid_only=True``).
    valid_only : bool
        The search ranked only valid runs.
    """

    pairs: tuple[ElectrodePair, ...]
    efficiency: float
    result: LimitCycle = field(repr=False)
    prediction: ElectrodePrediction = field(repr=False)
    n_evaluations: int
    history: list[dict[str, Any]] = field(repr=False)
    valid: bool = True
    n_invalid: int = 0
    valid_only: bool = False

    @property
    def s_minus(self) -> float:
        """Start of the (first) pair."""
        return self.pairs[0].s_minus

    @property
    def s_plus(self) -> float:
        """End of the (last) pair."""
        return self.pairs[-1].s_plus

    @property
    def beta(self) -> tuple[float, ...]:
        """Optimal β per pair."""
        return tuple(p.circuit.beta for p in self.pairs)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (parameters, optimum, predictor, evaluations)."""
        return {
            "pairs": [
                {
                    "s_minus": p.s_minus,
                    "s_plus": p.s_plus,
                    "beta": p.circuit.beta,
                    "circuit": p.circuit.kind,
                }
                for p in self.pairs
            ],
            "efficiency": self.efficiency,
            "limit_cycle": self.result.to_dict(),
            "prediction": self.prediction.to_dict(),
            "n_evaluations": self.n_evaluations,
            "valid": self.valid,
            "n_invalid": self.n_invalid,
            "valid_only": self.valid_only,
        }


class _Objective:
    """Full-model η of a geometry/load vector, with continuation and a log."""

    def __init__(
        self,
        flag: FlagParams,
        circuit: Circuit,
        n_pairs: int,
        options: SolverOptions | None,
        x0: FloatArray | None,
        valid_only: bool = False,
        progress: ProgressCallback | None = None,
    ) -> None:
        self.flag, self.circuit, self.n_pairs, self.options = (
            flag,
            circuit,
            n_pairs,
            options,
        )
        self.x0 = x0
        self.valid_only, self.progress = valid_only, progress
        self.n_invalid = 0
        self.budget = 0  # expected evaluations, for the progress updates
        self.history: list[dict[str, Any]] = []
        self.best: tuple[float, tuple[ElectrodePair, ...], LimitCycle] | None = None
        self.cache: dict[tuple[float, ...], float] = {}

    def pairs_of(self, z: FloatArray) -> tuple[ElectrodePair, ...] | None:
        lo, hi = math.log(BETA_BOUNDS[0]), math.log(BETA_BOUNDS[1])
        if self.n_pairs == 1:
            sm, sp, lb = float(z[0]), float(z[1]), float(z[2])
            if not (
                0.0 <= sm and sp <= 1.0 and sp - sm >= MIN_LENGTH and lo <= lb <= hi
            ):
                return None
            return (
                ElectrodePair(
                    s_minus=sm,
                    s_plus=sp,
                    circuit=dataclasses.replace(self.circuit, beta=math.exp(lb)),
                ),
            )
        k = self.n_pairs - 1
        splits = tuple(float(v) for v in z[:k])
        lbs = [float(v) for v in z[k:]]
        edges = np.array([0.0, *splits, 1.0])
        if np.any(np.diff(edges) < MIN_LENGTH) or any(not lo <= v <= hi for v in lbs):
            return None
        return contiguous_pairs(self.circuit, splits, tuple(math.exp(v) for v in lbs))

    def __call__(self, z: FloatArray) -> float:
        key = tuple(round(float(v), 10) for v in z)
        if key in self.cache:
            return self.cache[key]
        pairs = self.pairs_of(np.asarray(z))
        if pairs is None:
            return 1.0  # outside the admissible set (η ≥ 0, so −η ≤ 0 < 1)
        with results_quiet():  # counted here, summarised by the caller
            lc = limit_cycle(self.flag, pairs, self.options, x0=self.x0)
        invalid = lc.fluttering and not lc.blew_up and not lc.valid
        self.n_invalid += int(invalid)
        ok = (
            lc.fluttering
            and (lc.valid or not self.valid_only)
            and not lc.blew_up
            and math.isfinite(lc.efficiency)
        )
        if ok:
            self.x0 = lc.solution.x_end
        eta = lc.efficiency if ok else 0.0
        self.history.append(
            {
                "pairs": [(p.s_minus, p.s_plus, p.circuit.beta) for p in pairs],
                "efficiency": lc.efficiency,
                "amplitude": lc.amplitude,
                "valid": lc.valid,
                "saturated": lc.saturated,
                "blew_up": lc.blew_up,
            }
        )
        if ok and (self.best is None or eta > self.best[0]):
            self.best = (eta, pairs, lc)
        self.cache[key] = -eta
        self.report()
        return -eta

    def report(self, final: bool = False) -> None:
        """Send the evaluation count to the progress callback."""
        if self.progress is None:
            return
        n = len(self.history)
        self.progress(
            ProgressUpdate(
                label="electrode search",
                done=n,
                total=n if final else max(self.budget, n + 1),
                failed=sum(not h["saturated"] for h in self.history),
                invalid=self.n_invalid,
                unit="runs",
            )
        )


def coupled_start(lc: LimitCycle, flag: FlagParams, n_pairs: int) -> FloatArray:
    """State for ``n_pairs`` pairs starting from another run's (q, q̇), v = 0
    (e.g. a coupled run started on the uncoupled cycle).

    Examples
    --------
    >>> import dataclasses
    >>> from piezoflag.analysis.limit_cycle import limit_cycle
    >>> from piezoflag.case import PAPER_FLAG
    >>> from piezoflag.params.options import SolverOptions
    >>> flag = dataclasses.replace(PAPER_FLAG, n_modes=4)
    >>> lc = limit_cycle(flag, (), SolverOptions(t_max=5.0, t_min=1.0))
    >>> x = coupled_start(lc, flag, 2)  # (q, q̇) kept, the circuit states zero
    >>> bool((x[:8] == lc.solution.x_end[:8]).all()), bool((x[8:] == 0.0).all())
    (True, True)
    """
    n = flag.n_modes
    x = np.zeros(StateLayout(n, n_pairs).n_state)
    x[: 2 * n] = lc.solution.x_end[: 2 * n]
    return x


def _start_point(
    obj: Any,
    pred: Any,
    flag: FlagParams,
    circuit: Any,
    n_pairs: int,
    grid: str,
    nodes: np.ndarray,
    n_refine: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The search's start (the predictor's electrode, or the best of the grid)
    and the Nelder–Mead step scales; sets ``obj.budget``."""
    lb0 = math.log(pred.beta)
    if n_pairs == 1:
        start = np.array([pred.s_minus, pred.s_plus, lb0])
        cand = [
            (a, b) for a, b in itertools.combinations(nodes, 2) if b - a >= MIN_LENGTH
        ]
        obj.budget = (len(cand) if grid == "full" else 0) + 1 + n_refine
        if grid == "full":
            vals = [obj(np.array([a, b, lb0])) for a, b in cand]
            k = int(np.argmin(vals))
            if vals[k] < obj(start):
                start = np.array([cand[k][0], cand[k][1], lb0])
        elif grid == "predictor":
            pv = [pred.efficiency_of(flag, circuit, a, b, pred.beta) for a, b in cand]
            k = int(np.argmax(pv))
            if pv[k] > pred.efficiency_of(
                flag, circuit, pred.s_minus, pred.s_plus, pred.beta
            ):
                start = np.array([cand[k][0], cand[k][1], lb0])
        obj(start)
        scale = np.array([0.1, 0.1, 0.4])
    else:
        start = np.array([*pred.splits, *([lb0] * n_pairs)])
        n_grid = len(nodes) - 2 if grid == "full" and n_pairs == 2 else 0
        obj.budget = n_grid + 1 + n_refine
        if grid == "full" and n_pairs == 2:
            vals = [obj(np.array([x, lb0, lb0])) for x in nodes[1:-1]]
            k = int(np.argmin(vals))
            if vals[k] < obj(start):
                start = np.array([nodes[1 + k], lb0, lb0])
        obj(start)
        scale = np.array([0.1] * (n_pairs - 1) + [0.4] * n_pairs)
    return start, scale


def _nelder_mead(
    obj: Any, start: np.ndarray, scale: np.ndarray, n_geo: int, maxfev: int
) -> None:
    """Refine from ``start`` by Nelder–Mead (the objective keeps the best run),
    with an initial simplex of ``scale`` steps kept inside [0, 1] for the
    first ``n_geo`` (geometry) coordinates."""
    simplex = [start]
    for i in range(len(start)):
        step = scale[i]
        if i < n_geo and start[i] + step > 1.0:
            step = -step  # keep the geometry vertices inside [0, 1]
        simplex.append(start + np.eye(len(start))[i] * step)
    minimize(
        obj,
        start,
        method="Nelder-Mead",
        options={
            "initial_simplex": np.array(simplex),
            "maxfev": maxfev,
            "xatol": 5e-3,
            "fatol": 1e-4 * max(abs(obj(start)), 1e-300),
        },
    )


#: Scale of the quadratic search's variables: (4 s, ln β). On the paper's
#: uncoupled cycle the Hessian of ln η_pred in (s⁻, s⁺, ln β) is about
#: diag(−18, −16, −1) (−0.5 in ln β for SSHI), so in these units ln η ≈
#: −½|δ|² near the optimum and one trust radius fits every coordinate.
QUADRATIC_SCALE = (4.0, 1.0)
#: Trust radii of the quadratic search in those units: the first steps (0.05
#: in s, 20 % in β) and the final radius, where η is within ≈ ½(0.01)² = 5e-5
#: of the model's maximum (relative), as the ln β tolerance 0.01 of the loads.
QUADRATIC_RADII = (0.2, 0.01)


def _quadratic(
    obj: Any,
    start: np.ndarray,
    n_geo: int,
    maxfev: int,
    lb_bounds: tuple[float, float],
) -> None:
    """Refine from ``start`` by COBYQA (a trust-region method on quadratic
    interpolation models, SciPy ≥ 1.14) in the units of
    :data:`QUADRATIC_SCALE`, at most ``maxfev`` evaluations; the objective
    keeps the best run. 2n + 1 evaluations build the first model, then each
    step costs one."""
    w = np.array(
        [QUADRATIC_SCALE[0]] * n_geo + [QUADRATIC_SCALE[1]] * (len(start) - n_geo)
    )
    lo, hi = math.log(lb_bounds[0]), math.log(lb_bounds[1])
    bounds: list[tuple[float, float]] = [(0.0, float(w[0]))] * n_geo + [(lo, hi)] * (
        len(start) - n_geo
    )
    y0 = np.clip(start * w, [b[0] for b in bounds], [b[1] for b in bounds])
    with warnings.catch_warnings():
        # a budget-limited stop is the caller's choice, not a failure
        warnings.simplefilter("ignore", RuntimeWarning)
        minimize(  # type: ignore[call-overload]  # scipy-stubs lack COBYQA's options
            lambda y: obj(np.asarray(y) / w),
            y0,
            method="COBYQA",
            bounds=bounds,
            options={
                "maxfev": maxfev,
                "initial_tr_radius": QUADRATIC_RADII[0],
                "final_tr_radius": QUADRATIC_RADII[1],
            },
        )


def _check_search(
    grid: str,
    grid_step: float,
    circuit: Any,
    valid_only: Any,
    method: str,
    start: Any,
    n_pairs: int,
) -> None:
    """The one-line errors of :func:`optimize_electrode`'s arguments."""
    if grid not in ("full", "predictor", "none"):
        raise ValueError(
            f"grid must be 'full', 'predictor' or 'none' (got grid={grid!r})."
        )
    if not 0.01 <= grid_step <= 0.5:
        raise ValueError(
            f"grid_step must be in [0.01, 0.5] (got grid_step={grid_step})."
        )
    if not isinstance(circuit, CircuitParams):
        raise TypeError(
            f"circuit must be a circuit object (got {type(circuit).__name__})."
        )
    if not isinstance(valid_only, bool):
        raise TypeError(f"valid_only must be True or False (got {valid_only!r}).")
    if method not in ("nelder-mead", "quadratic"):
        raise ValueError(
            f"method must be 'nelder-mead' or 'quadratic' (got method={method!r})."
        )
    if start is not None and (n_pairs != 1 or len(start) != 3):
        raise ValueError(
            f"start must be (s_minus, s_plus, beta) of one pair (got start={start!r}"
            f", n_pairs={n_pairs})."
        )


def optimize_electrode(
    flag: FlagParams,
    circuit: Circuit,
    *,
    n_pairs: int = 1,
    grid_step: float = 0.1,
    grid: str = "full",
    refine: bool = True,
    maxfev: int = 60,
    options: SolverOptions | None = None,
    prediction: ElectrodePrediction | None = None,
    valid_only: bool = False,
    progress: ProgressCallback | None = None,
    method: str = "nelder-mead",
    start: tuple[float, float, float] | None = None,
    x0: FloatArray | None = None,
) -> ElectrodeOptimum:
    """Electrode geometry and load β maximising η in the full coupled model.

    Parameters
    ----------
    flag
        Flag parameters.
    circuit
        Circuit of every pair (α, Q_i, Γ, ... fixed; β optimised).
    n_pairs
        1: one pair [s⁻, s⁺]; k ≥ 2: k contiguous pairs tiling [0, 1] (the
        k − 1 split points and k loads are optimised).
    grid_step
        Step of the coarse global grid over s⁻, s⁺ (or the split point).
    grid
        ``"full"``: the grid is evaluated with the full model at the
        predicted β; ``"predictor"``: ranked with the weak-coupling formula
        (one evaluation only, much cheaper); ``"none"``: start from the
        predictor's optimum.
    refine
        Run the Nelder–Mead refinement on (s⁻, s⁺, log β).
    maxfev
        Budget of full-model evaluations of the refinement.
    options
        Solver options.
    prediction
        A precomputed :func:`predict_electrode` result.
    valid_only
        ``False`` (default, as :func:`piezoflag.sweeps.optimize.optimize`): rank
        every fluttering run, and flag an invalid optimum
        (``ElectrodeOptimum.valid``) with a
        :class:`~piezoflag.analysis.feedback.ResultWarning`; ``True``: rank
        only runs inside the model's validity range.
    progress
        Receives a :class:`~piezoflag.analysis.feedback.ProgressUpdate` after
        each full-model run (``total``: the grid plus the refinement budget).
    method
        Refinement: ``"nelder-mead"`` (bounded simplex, xatol 5e-3, fatol
        1e-4 η) or ``"quadratic"`` (COBYQA trust region on quadratic models
        in the units (4 s, ln β) of :data:`QUADRATIC_SCALE`, final radius
        0.01: η within ≈ 5e-5 of the model's maximum; about 15–25
        evaluations from a start near the optimum).
    start
        ``(s_minus, s_plus, beta)`` to start from instead of the predictor
        and the grid (continuation from a neighbouring optimum, one pair).
    x0
        Start state of the first run (e.g. the final state of that
        neighbouring optimum); default: the uncoupled cycle's, v = 0.

    Returns
    -------
    ElectrodeOptimum

    Raises
    ------
    ValueError
        On bad arguments, or if no admissible (fluttering and, with
        ``valid_only``, valid) point was found.

    Examples
    --------
    >>> import dataclasses
    >>> from piezoflag.case import PAPER_FLAG
    >>> from piezoflag import ElectrodePair, SSHICircuit, StandardCircuit
    >>> opt = optimize_electrode(dataclasses.replace(PAPER_FLAG, n_modes=6),
    ...     StandardCircuit(alpha=0.1, beta=1.0), grid="none", maxfev=8)
    >>> opt.efficiency > 0
    True
    """
    _check_search(grid, grid_step, circuit, valid_only, method, start, n_pairs)
    pred = (
        prediction
        if prediction is not None
        else predict_electrode(flag, circuit, n_pairs=n_pairs, options=options)
    )
    obj = _Objective(
        flag,
        circuit,
        n_pairs,
        options,
        coupled_start(pred.base, flag, n_pairs) if x0 is None else np.array(x0),
        valid_only,
        check_progress(progress),
    )
    nodes = np.round(np.arange(0.0, 1.0 + 1e-9, grid_step), 10)
    refining = refine and maxfev > 0
    if start is not None:  # continuation: no grid, the neighbour's optimum
        z0 = np.array([start[0], start[1], math.log(start[2])])
        obj.budget = 1 + maxfev * refining
        obj(z0)
        scale = np.array([0.1, 0.1, 0.4])
    else:
        z0, scale = _start_point(
            obj, pred, flag, circuit, n_pairs, grid, nodes, maxfev * refining
        )
    n_geo = 2 if n_pairs == 1 else n_pairs - 1
    if refining and method == "quadratic":
        _quadratic(obj, z0, n_geo, maxfev, BETA_BOUNDS)
    elif refining:
        _nelder_mead(obj, z0, scale, n_geo, maxfev)
    obj.report(final=True)
    if obj.best is None:
        raise ValueError(
            f"no admissible electrode found: of {len(obj.history)} runs, "
            f"{obj.n_invalid} were outside the model's validity and the "
            "others blew up or did not flutter; try a lower alpha or U*"
            + (", or drop valid_only (--valid-only)." if valid_only else ".")
        )
    eta, pairs, lc = obj.best
    out = ElectrodeOptimum(
        pairs=pairs,
        efficiency=eta,
        result=lc,
        prediction=pred,
        n_evaluations=len(obj.history),
        history=obj.history,
        valid=lc.valid,
        n_invalid=obj.n_invalid,
        valid_only=valid_only,
    )
    if not lc.valid:
        where = ", ".join(f"[{p.s_minus:.3f}, {p.s_plus:.3f}]" for p in pairs)
        why = doubt(lc) or "limit cycle outside the model's validity"
        warnings.warn(
            f"optimize_electrode: the optimum {where} (eta = {eta:.4g}) is a "
            f"{why}; pass valid_only=True (--valid-only) to rank only valid runs.",
            ResultWarning,
            stacklevel=2,
        )
    return out
