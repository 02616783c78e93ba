"""Work and precision of the switched step at the Fig. 2 SSHI point (#13).

``python benchmarks/scheme_13.py [--repeats 3] [--scipy] [--out results/scheme_13.json]``

The Fig. 2 SSHI point (β = 3.5334649214140300, α = 0.065, Q_i = 1.9,
U* = 14.5, N = 10, one full-length pair), each run a whole ``limit_cycle``
call from scratch in this one process: CPU seconds (``time.process_time``,
best of ``--repeats``), the right-hand-side evaluations (≈ 4 per step, the
steps ≈ t_end/Δt: the event splits add ~2 steps per switch, < 1 %), the η
error against the converged reference (``benchmarks/reference_fig2.json``),
the energy balance residual, and the switch times of the last cycle against
a fine-Δt RK4 run (Δt = 0.004, the same start and stop rule). ``--scipy``
adds the plain path, ``solve_ivp`` DOP853 at rtol 1e-6, as a cross-check.
docs/speed.md §5.
"""

# ruff: noqa: E501

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C

from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.params.options import SolverOptions

BETA = C.BETAS[15]
FAST = {"start": "mode", "extrapolate": True}
#: (name, SolverOptions keywords); "fine" rows are the switch-time references.
SETTINGS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("rk4 dt=0.004 (fine)", {"dt": 0.004}),
    ("defaults (rk4, dt=0.008)", {}),
    ("rk4 dt=0.02", {"dt": 0.02}),
    ("rk4 dt=0.0294", {"dt": 0.0294}),
    ("lawson (dt=0.02)", {"scheme": "lawson"}),
    ("lawson dt=0.024", {"scheme": "lawson", "dt": 0.024}),
    ("lawson dt=0.0294", {"scheme": "lawson", "dt": 0.0294}),
    ("rk4 dt=0.004 + mode, extrapolate (fine)", {"dt": 0.004, **FAST}),
    ("defaults + mode, extrapolate", FAST),
    ("lawson + mode, extrapolate", {"scheme": "lawson", **FAST}),
    ("lawson dt=0.024 + mode, extrapolate", {"scheme": "lawson", "dt": 0.024, **FAST}),
)


def _switch_times(lc: LimitCycle) -> np.ndarray:
    """The switches of the last whole cycle, as phases of its period."""
    cyc, ev = lc.solution.cycles, lc.solution.events
    t0, t1 = cyc[-2, 0], cyc[-1, 0]
    sw = ev[(ev[:, 0] > t0) & (ev[:, 0] <= t1), 0]
    return np.asarray((sw - t0) / (t1 - t0))


def run(name: str, kw: dict[str, Any], ref: dict, repeats: int) -> dict[str, Any]:
    """One setting: best CPU of ``repeats`` whole calls, and its accuracy."""
    opts = SolverOptions(**kw)
    prs = C.pairs("sshi", BETA)
    best, lc = np.inf, None
    for _ in range(repeats):
        c0 = time.process_time()
        lc = limit_cycle(C.FLAG, prs, opts)
        best = min(best, time.process_time() - c0)
    assert lc is not None
    dt = float(lc.solution.options.dt)
    period = float(lc.solution.cycles[-1, 0] - lc.solution.cycles[-2, 0])
    return {
        "settings": name,
        "options": kw,
        "cpu": best,
        "dt": dt,
        "t_end": lc.t_end,
        "n_rhs_approx": 4 * round(lc.t_end / dt),
        "status": lc.status.name,
        "eta": lc.efficiency,
        "eta_err": C.eta_errors("sshi", [{"beta": BETA, "eta": lc.efficiency}], ref)[0],
        "balance_residual": lc.balance_residual,
        "switch_phases": _switch_times(lc).tolist(),
        "period": period,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scipy", action="store_true")
    ap.add_argument("--out", default=str(C.HERE / "results" / "scheme_13.json"))
    a = ap.parse_args()
    warnings.simplefilter("ignore")  # the validity warnings of the cubic model
    ref = json.loads(C.REFERENCE_FILE.read_text())
    for scheme in ("rk4", "lawson"):  # compile/load both loops
        limit_cycle(C.FLAG, C.pairs("sshi", BETA), SolverOptions(t_max=1.0, t_min=0.5, scheme=scheme))
    rows, fine = [], None
    for name, kw in SETTINGS:
        r = run(name, kw, ref, 1 if "fine" in name else a.repeats)
        if "fine" in name:
            fine = np.array(r["switch_phases"])
        ph = np.array(r["switch_phases"])
        r["switch_time_err"] = (
            float(np.max(np.abs(ph - fine)) * r["period"]) if fine is not None and ph.shape == fine.shape else float("nan")
        )
        rows.append(r)
        print(
            f"{name:42s} dt {r['dt']:.4f} {r['cpu']:6.3f} CPU s  ~{r['n_rhs_approx']:6d} RHS  t_end {r['t_end']:6.1f}  "
            f"eta err {r['eta_err']:.1e}  bal {r['balance_residual']:+.1e}  switch err {r['switch_time_err']:.1e}  load {C.load_average()}",
            flush=True,
        )
    out: dict[str, Any] = {"beta": BETA, "rows": rows, "load": C.load_average()}
    if a.scipy:
        from baseline_scipy import scipy_point

        sp = scipy_point("sshi", BETA, 1e-6, ref)
        out["scipy"] = sp
        print(f"SciPy DOP853 rtol 1e-6: {sp['cpu']:.1f} CPU s  {sp['n_rhs']} RHS  eta err {sp['eta_err']:.1e}  {sp['status']}", flush=True)
    Path(a.out).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
