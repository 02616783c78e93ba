"""The two lanes of ``reproduce`` (issue #13 item 3, docs/speed.md "Where
issue #13 stands"): with 2 or more workers Fig. 4 runs beside the other
figures, which a forked process computes on one worker each. Checked here
with a stand-in for :func:`~piezoflag.paper.figures.make_figure` (the
figures themselves: tests/integration/test_figures.py)."""

from __future__ import annotations

import multiprocessing as mp
import os
from typing import Any

import pytest

import piezoflag.paper.report as report

pytestmark = pytest.mark.skipif(
    "fork" not in mp.get_all_start_methods(), reason="the lane needs fork"
)

ALL = ("1d", "2", "3", "4", "5")


def _fake(fail: str | None = None) -> Any:
    """A make_figure that records the process and worker count of each call."""
    xr = pytest.importorskip("xarray")

    def make_figure(name: str, out: Any, **kw: Any) -> dict[str, Any]:
        if name == fail:
            raise ValueError(f"figure {name} failed (jobs={kw['jobs']})")
        ds = xr.Dataset(attrs={"pid": os.getpid(), "jobs": kw["jobs"], "name": name})
        return {"dataset": ds, "reused": False}

    return make_figure


def test_which_figures_go_to_the_lane() -> None:
    assert report._lane_names(ALL, 2) == ("1d", "2", "3", "5")
    assert report._lane_names(ALL, None) == (
        ("1d", "2", "3", "5") if (os.cpu_count() or 1) >= 2 else ()
    )
    # one worker, no Fig. 4 or Fig. 4 alone: every figure in turn, as before
    for names, jobs in ((ALL, 1), (("2", "5"), 4), (("4",), 4)):
        assert report._lane_names(names, jobs) == ()


def test_lane_results_come_back_in_order(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(report, "make_figure", _fake())
    child = report._start_lane(("2", "5"), "unused", True, False)
    got = report._join_lane(child, 2)
    assert [name for name, _, _ in got] == ["2", "5"]
    for _, r, sec in got:
        ds = r["dataset"]
        # computed in the lane's own process, on one worker
        assert ds.attrs["pid"] != os.getpid() and ds.attrs["jobs"] == 1
        assert sec >= 0.0 and r["reused"] is False
    assert not child[0].is_alive() and child[0].exitcode == 0


def test_an_error_in_the_lane_is_raised_here(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(report, "make_figure", _fake(fail="3"))
    child = report._start_lane(("2", "3", "5"), "unused", True, False)
    with pytest.raises(ValueError, match=r"figure 3 failed \(jobs=1\)"):
        report._join_lane(child, 3)
    assert not child[0].is_alive()


def test_reproduce_keeps_the_order_and_stops_the_lane_on_error(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Any
) -> None:
    """The datasets come back in the order of the figures; an error in Fig. 4
    (this process) ends the lane's process before it is raised."""
    seen: dict[str, Any] = {}
    monkeypatch.setattr(report, "make_figure", _fake())
    monkeypatch.setattr(report, "evaluate_claims", lambda ds: seen.update(ds) or [])
    monkeypatch.setattr(report, "write_report", lambda *a: [])
    r = report.reproduce(tmp_path, quick=True, jobs=2, beyond=False)
    assert tuple(seen) == ALL and tuple(r["seconds"]) == (*ALL, "total")
    assert seen["4"].attrs["pid"] == os.getpid() and seen["4"].attrs["jobs"] == 2
    assert {seen[n].attrs["jobs"] for n in ("1d", "2", "3", "5")} == {1}

    started: list[Any] = []
    start = report._start_lane

    def recording(*a: Any) -> Any:
        started.append(start(*a))
        return started[-1]

    monkeypatch.setattr(report, "_start_lane", recording)
    monkeypatch.setattr(report, "make_figure", _fake(fail="4"))
    with pytest.raises(ValueError, match="figure 4 failed"):
        report.reproduce(tmp_path, quick=True, jobs=2, beyond=False)
    assert started and not started[0][0].is_alive()


def test_the_kernels_are_compiled_before_the_fork() -> None:
    """Both loops the figures run (RK4 without a switch, Lawson with one) are
    compiled in this process, so the lane and Fig. 4's workers inherit them."""
    from piezoflag.integrate._compiled.loop import integrate

    report._warm_kernels(quick=True)
    kinds = {str(sig[-1]) for sig in integrate.signatures}
    assert len(integrate.signatures) >= 2
    assert any(k == "none" for k in kinds) and any(k != "none" for k in kinds)
