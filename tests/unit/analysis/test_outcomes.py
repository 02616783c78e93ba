"""What a LimitCycle says for a decayed run and for a numerical failure
(issue #15, items 2 and 4).

* DECAYED is a valid answer, "no flutter": A = P_e = η = 0,
  fluttering=False, valid=True, whatever transient the cycle table holds
  (it reported the transient's A ≈ 1e-7 and fluttering=True, so sweeps
  continued from the decayed state);
* NUMERICAL_INSTABILITY is neither physics nor a blow-up: NaN metrics,
  ``numerical_failure`` True, ``blew_up`` False, the message gives the limit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag.analysis.limit_cycle import analyse, limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

STD = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),)


def _solution(system: FlagSystem, status: Status, rows: int = 12, **kw) -> Solution:
    """A decaying oscillation: period 2, amplitude halving each cycle."""
    n_acc = system.layout.n_acc
    cyc = np.zeros((rows, 3 + n_acc + system.n_pairs))
    cyc[:, 0] = 0.5 + 2.0 * np.arange(rows)
    amp = 1e-3 * 0.5 ** np.arange(rows)
    cyc[:, 1], cyc[:, 2] = amp, -amp
    cyc[:, 3 : 3 + n_acc] = np.outer(cyc[:, 0], np.full(n_acc, 1e-9))
    t = 0.1 * np.arange(round(cyc[-1, 0] / 0.1) + 1)
    x = np.zeros((t.size, system.n_state))
    x[:, 0] = 1e-4 * np.sin(math.pi * t)
    return Solution(
        system=system,
        options=SolverOptions(dt=0.1),
        t=t,
        x=x,
        cycles=cyc,
        events=np.zeros((0, 6)),
        status=status,
        t_end=float(t[-1]),
        x_end=x[-1],
        **kw,
    )


@pytest.fixture(scope="module")
def system(paper_flag_tiny) -> FlagSystem:
    return FlagSystem(paper_flag_tiny, STD)


def test_decayed_with_many_cycles_is_the_rest_state(system: FlagSystem) -> None:
    lc = analyse(_solution(system, Status.DECAYED))
    assert (lc.amplitude, lc.power, lc.efficiency) == (0.0, 0.0, 0.0)
    assert not lc.fluttering and lc.valid and not lc.saturated
    assert not lc.blew_up and not lc.numerical_failure
    assert lc.status is Status.DECAYED and lc.n_cycles == 12
    assert lc.message == Status.DECAYED.value
    d = lc.to_dict()
    assert d["fluttering"] is False and d["amplitude"] == 0.0 and d["valid"] is True


@pytest.mark.parametrize("u_star", [5.0, 12.0])
def test_decayed_runs_do_not_flutter(make_paper_flag, u_star: float) -> None:
    """Issue #15: U* = 5 and 12 (N = 10) gave A ≈ 1e-7, fluttering=True."""
    lc = limit_cycle(make_paper_flag(n_modes=10, u_star=u_star), STD)
    assert lc.status is Status.DECAYED
    assert lc.solution.cycles.shape[0] > 3  # the transient was recorded
    assert not lc.fluttering and lc.valid and lc.amplitude == 0.0
    assert lc.power == 0.0 and lc.efficiency == 0.0


def test_numerical_instability_branch(system: FlagSystem) -> None:
    from piezoflag.integrate.solution import StepLimit

    lim = StepLimit(dt=0.0294, limit=0.02785, scale="pair 0, λ = -100", auto_dt=0.025)
    sol = _solution(
        system, Status.NUMERICAL_INSTABILITY, step_limit=lim, loop_status=Status.BLEW_UP
    )
    lc = analyse(sol)
    assert lc.numerical_failure and not lc.blew_up
    assert not lc.valid and not lc.fluttering and not lc.saturated
    for name in ("amplitude", "power", "efficiency", "frequency", "tip_slope_max"):
        assert math.isnan(getattr(lc, name)), name
    msg = lc.message
    assert msg.startswith("numerical instability, not physics")
    for part in ("dt = 0.0294", "0.02785", "pair 0, λ = -100", "dt=None", "0.025"):
        assert part in msg, part
    assert "dt <= 0.0278" in msg and "ended BLEW_UP" in msg
    d = lc.to_dict()
    assert d["status"] == "NUMERICAL_INSTABILITY" and d["message"] == msg
    assert d["blew_up"] is False and d["amplitude"] is None
    assert d["solver"]["dt_limit"] == 0.02785


def test_blow_up_is_not_a_numerical_failure(system: FlagSystem) -> None:
    lc = analyse(_solution(system, Status.BLEW_UP))
    assert lc.blew_up and not lc.numerical_failure


def test_n_cycles_counts_dropped_rows(system: FlagSystem) -> None:
    sol = _solution(system, Status.T_MAX, cycles_dropped=1000)
    assert analyse(sol).n_cycles == 1012


def test_step_limit_advice_rounds_down() -> None:
    from piezoflag.integrate.solution import StepLimit

    lim = StepLimit(dt=0.03, limit=0.027852935, scale="", auto_dt=0.025)
    assert lim.exceeded and lim.advice() == "0.0278"
    assert StepLimit(dt=0.01, limit=0.0501, scale="", auto_dt=0.03).advice() == "0.0501"
    assert not StepLimit(dt=0.01, limit=0.0501, scale="", auto_dt=0.03).exceeded


def test_vacuum_flag_is_not_valid() -> None:
    """M* = 0 (a flag in vacuum): η = P_e/(½ M* A) is undefined, so the result
    is flagged invalid with the reason, never a silent NaN marked valid."""
    import piezoflag as pf

    flag = pf.FlagParams(u_star=14.5, m_star=0.0, h_star=0.3, n_modes=4)
    pair = pf.ElectrodePair(circuit=pf.StandardCircuit(alpha=0.1, beta=1.0))
    lc = pf.limit_cycle(flag, [pair], pf.SolverOptions(dt=0.02, t_max=60.0, t_min=1.0))
    assert not lc.valid
    if lc.fluttering:
        assert "M* = 0" in lc.message
