"""The paper's parameters and the resolutions its figures are computed at."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from piezoflag.case.toml import PAPER_FLAG
from piezoflag.circuits.switching import Trigger
from piezoflag.errors import check_range
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

if TYPE_CHECKING:  # only for annotations: the readers are imported on use
    from piezoflag.case.device import Device
    from piezoflag.case.toml import Case
    from piezoflag.circuits.registry import Circuit

__all__ = [
    "ALPHA_EXP",
    "ALPHA_FIG5",
    "BETA_OPEN",
    "FULL",
    "GAMMA_LC",
    "PAPER_BASE",
    "PAPER_TRIGGER",
    "QUICK",
    "Q_I",
    "FigureBase",
    "Resolution",
    "resolution_flag",
    "resolution_options",
]

#: Paper values ([SSHI16] §2.2, §3): α of the experiment, Q_i, Γ.
ALPHA_EXP, Q_I, GAMMA_LC = 0.065, 1.9, 180.0
#: "Open circuit" load of Fig. 1(d).
BETA_OPEN = 1.0e4
#: Coupling of Fig. 5 ([SSHI16] §3.3).
ALPHA_FIG5 = 0.25
#: Switching trigger of every SSHI circuit of the figures. [SSHI16] §2.2
#: ("Standard and SSHI energy harvesting"): "the inductive branch is closed
#: when θ(L) reaches its maximal and minimal values", i.e. at the extrema of
#: the tip angle, whatever the electrode. For the full-length pair the pair's
#: own Δθ = θ(1) − θ(0) = θ(1), so ``"tip"`` and ``"pair"`` are one signal
#: there (Figs. 1d, 2, 3, 5); they differ on the partial electrodes of Fig. 4,
#: which also reports the own-pair trigger beside it.
PAPER_TRIGGER: Trigger = "tip"


@dataclass(frozen=True, kw_only=True)
class Resolution:
    """Grid and solver preset of the figures.

    Attributes
    ----------
    name
        ``"quick"`` (CI) or ``"full"`` (publication).
    n_modes
        Galerkin modes N. Both presets keep N = 10: at α = 0.5 the SSHI cycle
        does not saturate with N = 6 or 8 (measured: T_MAX at t = 1500, η 11 %
        off), so a smaller N would be slower *and* wrong.
    t_max
        Longest run of one point.
    n_beta_fig2, n_beta_fig5
        Points of the β grids.
    alphas_fig4, q_values_fig5
        α grid of Fig. 4 and Q_i values of Fig. 5.
    electrode_grid, electrode_step, electrode_maxfev, electrode_method
        :func:`~piezoflag.electrode.optimize_electrode` settings (the grid
        ranks the first α's start; with ``"quadratic"`` each next α of Fig. 4
        starts from the previous optimum, with ``"nelder-mead"`` every α
        from the grid).
    electrode_edge
        With ``electrode_method="quadratic"``: also search every α of the
        switched (SSHI) circuits from the bound s⁻ = 0
        (:func:`~piezoflag.paper.optima.electrode_chain` ``edge``) and keep
        the better optimum (the standard load's edge chain never won by more
        than 1.4e-5 and is not run, docs/speed.md "The whole paper").
    electrode_edge_from
        The edge chain's first α: it runs at every α ≥ this value (in [0,
        10]), its first search from the predictor's s⁺ and β. Below α = 0.3
        both chains of the paper's flag end on one optimum (to 2.8e-5), at
        0.3 and 0.4 the interior chain's is the higher (FULL starts at 0.4).
    start, extrapolate
        :class:`~piezoflag.params.options.SolverOptions` ``start`` and
        ``extrapolate`` of every cubic-model run of the figures (docs/speed.md
        §1–§2, "The whole paper"; Fig. 1(d) keeps the perturbation start).
    scheme
        :class:`~piezoflag.params.options.SolverOptions` ``scheme`` of the
        cubic model's *switched* runs (SSHI circuits; docs/speed.md §5, "The
        whole paper"): ``"lawson"`` takes them at Δt = 0.02 instead of
        0.008. The runs without a switching circuit and every full-model
        run keep ``"rk4"`` (:func:`resolution_options`).
    switched_dt
        Time step Δt of the cubic model's switched runs (``None``: the
        scheme's automatic step, docs/model.md (6.3)). Both presets take
        ``scheme="lawson"`` at Δt = 0.01: within 5e-5 of the converged SSHI
        cycle up to α = 0.5, where RK4 at its automatic 0.008 is 1.9e-3 off
        (docs/speed.md "The whole paper"). An explicit step is not capped by
        the ω_N rule of an own flag's modes; one beyond the RK4 stability
        limit is flagged ``NUMERICAL_INSTABILITY`` in the run's result.
    beta_xatol
        Tolerance on ln β of the optimal-load searches.
    model
        Structural model of every run: ``"cubic"`` (the paper's) or
        ``"full"`` (the exact flag, docs/full_model.md; ``reproduce --model
        full``), with ``n_nodes`` collocation points per subdomain.
    jobs
        Worker processes (``None``: all cores).
    """

    name: str
    n_modes: int = 10
    t_max: float = 1500.0
    n_beta_fig2: int = 31
    n_beta_fig5: int = 24
    alphas_fig4: tuple[float, ...] = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5)
    q_values_fig5: tuple[float, ...] = (0.5, 1.0, 1.9, 3.0, 5.0, 10.0)
    electrode_grid: str = "full"
    electrode_step: float = 0.1
    electrode_maxfev: int = 60
    # "quadratic" (α-continuation) alone loses the global optimum of the
    # tip-triggered SSHI electrode at α = 0.5 (η 4.7 % low, C7's verdict
    # changes); with the edge chain beside it, η is within 5.3e-4 of the old
    # optimum there, and higher at α = 0.2-0.4 (FULL uses both; issue #13,
    # docs/reproduce.md "Electrode optimisation", docs/speed.md "The whole paper")
    electrode_method: str = "nelder-mead"
    electrode_edge: bool = False
    electrode_edge_from: float = 0.0
    beta_xatol: float = 0.01
    model: str = "cubic"
    n_nodes: int = 24
    jobs: int | None = None
    start: Literal["perturbation", "mode"] = "perturbation"
    extrapolate: bool = True
    scheme: Literal["rk4", "lawson"] = "rk4"
    switched_dt: float | None = None

    def __post_init__(self) -> None:
        for name, allowed in (
            ("electrode_method", ("nelder-mead", "quadratic")),
            ("start", ("perturbation", "mode")),
            ("scheme", ("rk4", "lawson")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(
                    f"{name} must be one of {', '.join(map(repr, allowed))} "
                    f"(got {name}={getattr(self, name)!r})."
                )
        check_range("electrode_edge_from", self.electrode_edge_from, low=0.0, high=10.0)
        if self.switched_dt is not None:
            check_range(
                "switched_dt",
                self.switched_dt,
                low=0.0,
                high=0.2,
                low_open=True,
                hint="switched_dt=None takes the scheme's automatic step.",
            )
        for name in ("electrode_edge", "extrapolate"):
            value = getattr(self, name)
            if not isinstance(value, bool):
                raise ValueError(
                    f"{name} must be True or False (got {name}={value!r})."
                )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (the model only when it is not the paper's,
        so that the data of the cubic figures written before the full model
        existed are still reused)."""
        d = dataclasses.asdict(self)
        if self.model == "cubic":
            del d["model"], d["n_nodes"]
        if self.scheme == "rk4":  # as before the field existed: data reused
            del d["scheme"]
        if self.switched_dt is None:  # likewise
            del d["switched_dt"]
        if self.electrode_edge_from == 0.0:  # likewise
            del d["electrode_edge_from"]
        return d


# The SSHI step of both presets (docs/speed.md "The whole paper"): against a
# converged cycle (RK4 at Δt = 0.002) the Lawson step at Δt = 0.01 is within
# 4e-5 (perturbation start) and 5e-5 (mode start) at α = 0.5 and within 6e-6
# at α ≤ 0.3; RK4 at its automatic 0.008 was 1.9e-3 off at α = 0.5, the
# Lawson step at its automatic 0.02 9.3e-4, at 0.0125 1.2e-4.
# Both presets start every run (but Fig. 1(d)'s) on the unstable mode, which
# falls back to the perturbation start where it blows up (docs/speed.md §1).
FULL = Resolution(
    name="full",
    electrode_grid="predictor",
    electrode_method="quadratic",
    electrode_edge=True,
    # the edge chain finds the tip-triggered SSHI optimum at s⁻ = 0 of strong
    # coupling: below α = 0.3 it ended on the interior chain's optimum (to
    # 2.8e-5), at 0.3 and 0.4 below it (5.877e-4 against 6.084e-4, 9.887e-4
    # against 1.0013e-3), so it starts at α = 0.4 from the predictor's s⁺ and β
    # (48 runs instead of 80, 30 CPU s instead of 50; at α = 0.5 1.46110e-3,
    # 5.7e-4 above the start at 0.3: docs/speed.md "Third pass")
    electrode_edge_from=0.4,
    start="mode",
    scheme="lawson",
    switched_dt=0.01,
)
QUICK = Resolution(
    name="quick",
    t_max=800.0,
    n_beta_fig2=9,
    n_beta_fig5=7,
    alphas_fig4=(0.05, 0.25, 0.5),
    q_values_fig5=(1.0, 1.9, 5.0),
    electrode_grid="predictor",
    # FULL's search on a budget: with Nelder-Mead (12 evaluations per α from
    # the grid) the SSHI optimum at α = 0.5 came out 5.6 % below FULL's, and
    # C7 read "differs" where FULL (and this search) read "partly reproduced"
    # (docs/speed.md "The whole paper")
    electrode_method="quadratic",
    electrode_edge=True,
    electrode_maxfev=12,
    beta_xatol=0.04,
    start="mode",
    scheme="lawson",
    switched_dt=0.01,
)


def resolution_flag(res: Resolution) -> FlagParams:
    """The paper's flag at the resolution's model and size."""
    if res.model == "full":
        return dataclasses.replace(PAPER_FLAG, model="full", n_nodes=res.n_nodes)
    return dataclasses.replace(PAPER_FLAG, n_modes=res.n_modes)


def resolution_options(
    res: Resolution, circuit: Circuit | None = None
) -> SolverOptions:
    """The solver options of the figures' runs (``t_max``, and for the cubic
    model ``start`` and ``extrapolate`` of the preset: the full model's BDF2
    loop has neither, so its runs keep the defaults).

    ``circuit``: the circuit of the run's pair; a switching one gets the
    preset's ``scheme`` (docs/speed.md §5: the Lawson step only lengthens
    the switched runs' step) and ``switched_dt``, any other run (``None``:
    no pair, the uncoupled flag) keeps ``"rk4"`` and its automatic step.
    """
    if res.model != "cubic":
        return SolverOptions(t_max=res.t_max)
    # the automaton's switch law is what arms triggers (HybridCircuit.is_switched);
    # whether there is one does not depend on U* or the pair's length
    switched = circuit is not None and circuit.hybrid(u_star=1.0, ell=1.0).is_switched
    return SolverOptions(
        t_max=res.t_max,
        start=res.start,
        extrapolate=res.extrapolate,
        scheme=res.scheme if switched else "rk4",
        dt=res.switched_dt if switched else None,
    )


@dataclass(frozen=True, kw_only=True)
class FigureBase:
    """The base parameters of the paper's figures: the flag and the circuit
    values that each figure holds fixed. The default is the paper's; give
    your own to draw the paper's figures for your own flag
    (``piezoflag figure 2 --case my.toml`` or ``--device my_device.toml``).

    The figures' scanned axes stay the paper's (β of Figs. 2 and 5, α of
    Fig. 4, Q_i of Fig. 5: dimensionless ranges), as do the design loads of
    Figs. 1(d) and 3 and the two couplings of Fig. 3.

    Parameters
    ----------
    flag
        The flag (U*, M*, H*, C_d, N, model); ``None``: the paper's flag at
        the resolution's N and model (:func:`resolution_flag`).
    alpha
        Coupling α of Figs. 1(d) and 2 (paper: 0.065, in [0, 10]).
    alpha_fig5
        Coupling α of Fig. 5 (paper: 0.25, in [0, 10]).
    q_i
        Quality factor Q_i of the inversion of every SSHI circuit, except on
        Fig. 5's Q_i axis (paper: 1.9, in (0, 1e4]).
    gamma
        Γ of the resolved switch (sshi-rlc) (paper: 180, in [1, 1e5]).
    source
        Where the values come from: ``"paper"``, or the case/device file
        name (recorded in the data and naming the output files).

    Examples
    --------
    >>> PAPER_BASE.is_paper, PAPER_BASE.q_i
    (True, 1.9)
    >>> FigureBase(alpha=0.1, source="my.toml").stem
    '-my'
    >>> FigureBase(q_i=-1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: q_i must be ... (got q_i=-1.0)...
    """

    flag: FlagParams | None = None
    alpha: float = ALPHA_EXP
    alpha_fig5: float = ALPHA_FIG5
    q_i: float = Q_I
    gamma: float = GAMMA_LC
    source: str = "paper"

    def __post_init__(self) -> None:
        if self.flag is not None and not isinstance(self.flag, FlagParams):
            raise TypeError(
                f"flag must be a FlagParams or None (got {type(self.flag).__name__})."
            )
        for name in ("alpha", "alpha_fig5"):
            object.__setattr__(
                self, name, check_range(name, getattr(self, name), low=0.0, high=10.0)
            )
        q = check_range("q_i", self.q_i, low=0.0, low_open=True, high=1e4)
        g = check_range("gamma", self.gamma, low=1.0, high=1e5)
        object.__setattr__(self, "q_i", q)
        object.__setattr__(self, "gamma", g)
        if not isinstance(self.source, str) or not self.source:
            raise TypeError(
                f"source must be a non-empty str (got source={self.source!r})."
            )

    @property
    def is_paper(self) -> bool:
        """True for the paper's own values (:data:`PAPER_BASE`)."""
        return self == PAPER_BASE

    @property
    def stem(self) -> str:
        """File-name suffix of an own-case figure (``""`` for the paper's):
        ``fig2-<case stem>.png``, never confused with the paper's files."""
        if self.is_paper:
            return ""
        name = Path(self.source).stem if self.source != "paper" else "custom"
        safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
        return f"-{safe}"

    def flag_at(self, res: Resolution) -> FlagParams:
        """The flag of the figures' runs at resolution ``res``: the paper's
        (:func:`resolution_flag`) or this base's, switched to the full model
        when ``res.model`` asks for it."""
        if self.flag is None:
            return resolution_flag(res)
        if res.model == "full" and self.flag.model != "full":
            return dataclasses.replace(self.flag, model="full", n_nodes=res.n_nodes)
        return self.flag

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (the ``base`` attribute of the data files)."""
        flag = None
        if self.flag is not None:
            flag = {
                k: v
                for k, v in dataclasses.asdict(self.flag).items()
                if k != "dimensional"
            }
        return {
            "flag": flag,
            "alpha": self.alpha,
            "alpha_fig5": self.alpha_fig5,
            "q_i": self.q_i,
            "gamma": self.gamma,
            "source": self.source,
        }

    @classmethod
    def from_case(cls, case: Case) -> FigureBase:
        """The base of a case: its flag; α of its first pair (Figs. 1d, 2, 5);
        Q_i and Γ of its first switched pair (else the paper's).

        Examples
        --------
        >>> from piezoflag.case.toml import parse_case
        >>> c = parse_case({"flag": {"u_star": 12.0},
        ...     "pairs": [{"circuit": "sshi", "alpha": 0.1, "beta": 3.0, "q_i": 3.0}]})
        >>> b = FigureBase.from_case(c)
        >>> b.flag.u_star, b.alpha, b.alpha_fig5, b.q_i, b.gamma
        (12.0, 0.1, 0.1, 3.0, 180.0)
        """
        circuits = [p.circuit for p in case.pairs]
        alpha = float(circuits[0].alpha)
        q_i = next((c.q_i for c in circuits if hasattr(c, "q_i")), Q_I)
        gamma = next((c.gamma for c in circuits if hasattr(c, "gamma")), GAMMA_LC)
        return cls(
            flag=case.flag,
            alpha=alpha,
            alpha_fig5=alpha,
            q_i=float(q_i),
            gamma=float(gamma),
            source=case.source,
        )

    @classmethod
    def from_device(
        cls, device: Device, *, n_modes: int = 10, source: str = "device"
    ) -> FigureBase:
        """The base of an SI device (:class:`~piezoflag.case.device.Device`):
        its groups U*, M*, H*, C_d (:meth:`~piezoflag.case.device.Device.
        flag_params`, N = ``n_modes``), α (Figs. 1d, 2, 5), and its Q_i and Γ
        where it has an inversion quality factor and an inductance.

        Examples
        --------
        >>> from piezoflag.case.device import TABLE2
        >>> b = FigureBase.from_device(TABLE2, source="table2_device.toml")
        >>> round(b.flag.u_star, 2), round(b.alpha, 4), round(b.gamma, 1), b.stem
        (14.6, 0.0649, 146.2, '-table2_device')
        """
        gamma = device.gamma_lc
        return cls(
            flag=device.flag_params(n_modes=n_modes),
            alpha=device.alpha,
            alpha_fig5=device.alpha,
            q_i=Q_I if device.q_i is None else device.q_i,
            gamma=gamma if math.isfinite(gamma) else GAMMA_LC,
            source=source,
        )


#: The paper's base values: the figures as published.
PAPER_BASE = FigureBase()


# ---------------------------------------------------------------------------
# Point metrics
# ---------------------------------------------------------------------------
