"""Period doubling and branch switching on the SSHI flag at strong coupling
(issue #12, docs/orbits.md §3.6 and §5.1).

The cubic flag with the ideal SSHI circuit at α = 0.5, β = 4 (q_i = 1.9,
N = 6, M* = 0.67, H* = 0.3, C_d = 1.8) has a real Floquet multiplier that
crosses −1 as U* decreases through ≈ 15.306 (measured −0.348, −0.524 at
U* = 15.360, 15.3285; −1.519 at 15.297): a period doubling of the period-1
orbit (Kuznetsov, *Elements of Applied Bifurcation Theory*, §7.3), detected
between the stored points and labelled ``period_doubling``.

The doubling is a smooth crossing for the period-1 orbit (two switches per
period, μ continuous) but no period-2 branch leaves it: the accepted switch
sits where the trigger signal g = dΔθ_p/dt only touches zero (the inversion
turns it back up), and a displacement of ≈ 6e-4 in A moves the switch
discontinuously, so the flip mode grows until the switch jumps instead of
saturating on a period-2 cycle. ``test_flip_mode_runs_into_the_switch_jump``
shows that by time marching (docs/orbits.md §5.1); the Newton scan of
``switch_period_doubling`` there (ε = ±1e-4, ±3e-4 at U* = 15.305 and
15.30 falls back to the period-1 orbit, split < 2e-9; ε = ±1e-3 stalls at a
residual 3e-3) costs minutes and is not run here.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import ElectrodePair, FlagParams, SSHICircuit
from piezoflag.analysis.continuation import ContinuationOptions, set_parameter
from piezoflag.analysis.orbits import PeriodicOrbit, periodic_orbit
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.variational import Discrete
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions
from piezoflag.sweeps.branch import read_branch, run_branch

FLAG = FlagParams(u_star=15.36, m_star=0.67, h_star=0.3, n_modes=6)
PAIRS = (ElectrodePair(circuit=SSHICircuit(alpha=0.5, beta=4.0, q_i=1.9)),)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("pd") / "branch.zarr"
    run_branch(
        path,
        FLAG,
        PAIRS,
        "u_star",
        15.36,
        15.29,
        continuation=ContinuationOptions(
            method="natural", step=0.45, max_step=0.5, max_points=6
        ),
    )
    return path


@pytest.mark.slow
def test_period_doubling_is_detected(store) -> None:
    ds = read_branch(store)
    kinds = list(ds["bifurcation_kind"].values)
    assert kinds.count("period_doubling") == 1
    k = kinds.index("period_doubling")
    value = float(ds["bifurcation_value"].values[k])
    assert 15.29 < value < 15.33  # measured 15.3134
    idx = int(ds["bifurcation_point"].values[k])
    stable = ds["stable"].values.astype(bool)
    assert stable[:idx].all() and not stable[idx]
    re, im = ds["floquet_re"].values[idx], ds["floquet_im"].values[idx]
    j = int(np.nanargmin(re))
    assert re[j] < -1.0 and abs(im[j]) < 1e-9  # a real multiplier beyond -1


@pytest.mark.slow
def test_switch_without_doubling_records_none(tmp_path) -> None:
    # the --switch path on a branch with no doubling: an empty list, stored
    import json

    from piezoflag import StandardCircuit

    path = tmp_path / "b.zarr"
    flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    pairs = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),)
    run_branch(
        path,
        flag,
        pairs,
        "u_star",
        14.5,
        14.3,
        continuation=ContinuationOptions(method="natural", step=1.0, max_step=1.0),
        switch=True,
    )
    ds = read_branch(path)
    assert json.loads(ds.attrs["switched"]) == []
    assert ds.attrs["label"] == "primary" and ds.attrs["parent"] == ""
    with pytest.raises(ValueError, match="no switched branch"):
        read_branch(path, "period_doubling_1")


def _stored_orbit(ds, k: int) -> PeriodicOrbit:
    """The orbit of stored point ``k``, re-solved from its state."""
    f, p = set_parameter(FLAG, PAIRS, "u_star", float(ds["u_star"].values[k]))
    disc = Discrete(
        mode=ds["mode"].values[k].astype(np.int64),
        pr=ds["pair_state"].values[k].copy(),
        sw=ds["law_state"].values[k].copy(),
    )
    guess = PeriodicOrbit.from_state(
        FlagSystem(f, p),
        ds["x0"].values[k],
        float(ds["period"].values[k]),
        int(ds["multiplicity"].values[k]),
        disc,
    )
    return periodic_orbit(f, p, guess)


@pytest.mark.slow
def test_flip_mode_runs_into_the_switch_jump(store) -> None:
    # docs/orbits.md §5.1: past the doubling, march from the unstable period-1
    # orbit displaced by 1e-4 along the eigenvector of its multiplier < -1
    ds = read_branch(store)
    k = int(np.nonzero(~ds["stable"].values.astype(bool))[0][0])
    orb = _stored_orbit(ds, k)
    assert orb.converged and not orb.stable
    w, vecs = np.linalg.eig(orb.monodromy)
    j = int(np.argmin(w.real))
    assert w[j].real < -1.0
    v = np.real(vecs[:, j]) / np.linalg.norm(np.real(vecs[:, j]))
    x = orb.x0.copy()
    x[orb.active] += 1e-4 * v
    t_end = 40.0 * orb.period  # the jump comes within ~10 periods (|mu| = 1.52)
    sol = simulate(
        orb.system,
        SolverOptions(dt=orb.dt, t_max=t_end, t_min=t_end, record_stride=100),
        x,
    )
    tc = sol.cycles[:, 0]
    ev = sol.events[:, 0]
    # two switches in every cycle: the switch count never changes ...
    counts = np.histogram(ev, bins=tc)[0]
    assert np.all(counts == 2)
    # ... but the phase of the first switch of a cycle jumps: on the orbit it
    # is fixed (measured 0.3073 at U* = 15.30), past the jump it comes
    # earlier by about 0.02 of a period (0.284-0.289 measured at 15.305)
    c = np.searchsorted(tc, ev) - 1
    ok = (c >= 2) & (c < tc.size - 1)  # past the first cycles of the fresh law
    phase = (ev[ok] - tc[c[ok]]) / (tc[c[ok] + 1] - tc[c[ok]])
    first = phase[phase < 0.5]
    assert np.max(first) - np.min(first) > 0.01
    # and the motion stays within 1e-2 of the orbit's amplitude (bounded by
    # the jump, not diverging, not a period-2 cycle of split 1e-2 or more)
    amp = sol.cycles[:, 1] - sol.cycles[:, 2]
    assert np.max(np.abs(amp[10:] - orb.cycle.amplitude)) < 1e-2
