"""The seed sweep's continuation chains of :func:`piezoflag.optimize`
(``chain_length``, issue #13: one chain on one worker, as the figures'
curves run; docs/speed.md "Where issue #13 stands")."""

from __future__ import annotations

from typing import Any

import pytest

import piezoflag.sweeps.executors as executors
from piezoflag import SolverOptions, optimize

OPTS = SolverOptions(dt=0.02, t_max=300.0, saturation_tol=1e-5)

# the paper's point is outside the cubic model's calibrated validity: the runs
# here test the seed chains, not the physics
pytestmark = pytest.mark.filterwarnings(
    "ignore::piezoflag.analysis.feedback.ResultWarning"
)


def _counted(monkeypatch: pytest.MonkeyPatch) -> list[bool]:
    """Record, per run of the sweep's points, whether it started from scratch."""
    fresh: list[bool] = []
    run = executors.limit_cycle

    def counting(flag: Any, pairs: Any, options: Any, x0: Any = None) -> Any:
        fresh.append(x0 is None)
        return run(flag, pairs, options, x0)

    monkeypatch.setattr(executors, "limit_cycle", counting)
    return fresh


@pytest.mark.parametrize(("chain_length", "n_fresh"), [(3, 2), (6, 1)])
def test_seed_chains_set_the_fresh_starts(
    monkeypatch: pytest.MonkeyPatch,
    paper_flag_tiny: Any,
    std_pair: Any,
    chain_length: int,
    n_fresh: int,
) -> None:
    """Six seed points: chains of 3 start twice from scratch, one chain of 6
    once; the refinement points always continue from a computed point."""
    fresh = _counted(monkeypatch)
    r = optimize(
        (paper_flag_tiny, (std_pair,), OPTS),
        "beta",
        (0.3, 3.0),
        n_seed=6,
        xtol=0.05,
        workers=1,
        progress=False,
        chain_length=chain_length,
    )
    assert sum(fresh[:6]) == n_fresh and not any(fresh[6:])
    assert r.n_evaluations == len(fresh) - 6 > 0


def test_one_chain_finds_the_same_optimum(paper_flag_tiny: Any, std_pair: Any) -> None:
    """A continued seed point is the same saturated cycle as a fresh one (to
    the saturation tolerance), so the optimum agrees with the chains of 3."""
    kw: dict[str, Any] = {"n_seed": 6, "xtol": 0.02, "workers": 1, "progress": False}
    case = (paper_flag_tiny, (std_pair,), OPTS)
    short = optimize(case, "beta", (0.3, 3.0), chain_length=3, **kw)
    one = optimize(case, "beta", (0.3, 3.0), chain_length=6, **kw)
    assert one.eta_max == pytest.approx(short.eta_max, rel=1e-4)
    assert one.x_opt == pytest.approx(short.x_opt, rel=0.03)
    eta_one = one.seed["efficiency"].values.ravel()
    eta_short = short.seed["efficiency"].values.ravel()
    assert eta_one == pytest.approx(eta_short, rel=1e-4)


@pytest.mark.parametrize("bad", [0, 2.5, True])
def test_bad_chain_length_is_one_line(
    paper_flag_tiny: Any, std_pair: Any, bad: Any
) -> None:
    with pytest.raises(ValueError, match=r"chain_length must be an integer >= 1"):
        optimize(
            (paper_flag_tiny, (std_pair,), OPTS),
            "beta",
            (0.3, 3.0),
            n_seed=4,
            workers=1,
            progress=False,
            chain_length=bad,
        )
