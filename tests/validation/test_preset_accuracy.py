"""The paper presets' SSHI step against a converged cycle (issue #13 item 3,
docs/speed.md "The whole paper", "The presets' SSHI step").

The strongest coupling of the figures, Fig. 3's SSHI-RLC run (α = 0.5, β = 4,
Q_i = 1.9, Γ = 180, full electrode, N = 10): the presets' switched runs
(``scheme="lawson"`` at Δt = 0.01, mode start, extrapolation) against RK4 at
Δt = 0.002 (RK4 at 0.004 is 1.2e-4 off it, so its own error is ≈ 1e-5 at
fourth order). Tolerance: 1e-4 relative in η, the per-cycle accuracy target
of issue #13 (measured: 5.0e-5). RK4 at its automatic 0.008, the presets'
step before, is pinned to be outside it (measured: 1.9e-3), which is why the
presets changed.
"""

from __future__ import annotations

import dataclasses

import pytest

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.paper.constants import FULL, QUICK, resolution_flag, resolution_options
from piezoflag.paper.figures import _circuit
from piezoflag.paper.optima import full_pair

pytestmark = pytest.mark.filterwarnings(
    "ignore::piezoflag.analysis.feedback.ResultWarning"
)


def test_presets_sshi_step_within_1e4_of_converged_cycle() -> None:
    flag = resolution_flag(FULL)
    pairs = full_pair(_circuit("sshi_rlc", 0.5, 4.0))
    opts = resolution_options(FULL, pairs[0].circuit)
    # QUICK's switched runs are FULL's but for t_max
    quick = resolution_options(QUICK, pairs[0].circuit)
    assert quick == dataclasses.replace(opts, t_max=QUICK.t_max)
    assert (opts.scheme, opts.dt, opts.start) == ("lawson", 0.01, "mode")
    fine = dataclasses.replace(opts, scheme="rk4", dt=0.002, start="perturbation")
    ref = limit_cycle(flag, pairs, fine)
    assert ref.saturated
    eta = limit_cycle(flag, pairs, opts)
    assert eta.saturated and eta.solution.options.start == "mode"
    assert abs(eta.efficiency / ref.efficiency - 1) < 1e-4
    old = limit_cycle(flag, pairs, dataclasses.replace(opts, scheme="rk4", dt=None))
    assert abs(old.efficiency / ref.efficiency - 1) > 1e-3
