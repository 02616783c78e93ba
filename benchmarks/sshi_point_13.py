"""Where one SSHI point's CPU time goes, and the levers against it (#13 item 2).

``python benchmarks/sshi_point_13.py [--out F]`` with ``OMP_NUM_THREADS=1
NUMBA_NUM_THREADS=1``: the Fig. 2 SSHI point (α = 0.065, Q_i = 1.9, N = 10,
n_q = 60) from scratch at ``start="mode", scheme="lawson", extrapolate=True``
(the fastest settings of ``per_point.py`` before docs/speed.md §6):

* the phases of one ``limit_cycle`` call (system build, the rest of
  ``simulate`` outside the compiled loop, the loop, ``analyse``);
* inside the loop, the cost of each piece measured alone in a compiled loop
  (one right-hand side, one RK4 and one Lawson step, one pair of
  exponentials e^{Ah/2}, e^{Ah} for a new step length) times its count;
* the cycle-to-cycle changes of A and P_e after the last jump;
* the levers side by side (CPU s best of 3, simulated time, cycles, η error
  against ``reference_fig2.json``) at five β of each circuit.

Results in ``benchmarks/results/sshi_point_13.json``; docs/speed.md §6.
"""

# ruff: noqa: E501

from __future__ import annotations

import argparse
import json
import time
import warnings
from typing import Any

import _common as C
import numpy as np

from piezoflag._jit import jit
from piezoflag.analysis.feedback import ResultWarning
from piezoflag.analysis.limit_cycle import analyse, limit_cycle
from piezoflag.integrate import rk4 as R
from piezoflag.integrate._compiled.lawson import lawson_step, propagators
from piezoflag.integrate._compiled.stepper import Scratch, rk4_step
from piezoflag.integrate.simulate import simulate
from piezoflag.model.registry import build_system
from piezoflag.model.rhs import deriv, make_work
from piezoflag.params.options import SolverOptions as S

BASE = {"start": "mode", "extrapolate": True}
SSHI_LEVERS = {
    "lawson (before)": S(scheme="lawson", **BASE),
    "lawson, geometric": S(scheme="lawson", saturation_rule="geometric", **BASE),
    **{
        f"lawson dt={dt}, geometric": S(
            scheme="lawson", dt=dt, saturation_rule="geometric", **BASE
        )
        for dt in (0.0225, 0.025, 0.0275, 0.0294)
    },
}
STANDARD_LEVERS = {
    "rk4 (before)": S(**BASE),
    "rk4, geometric": S(saturation_rule="geometric", **BASE),
}
BETA_INDICES = (0, 9, 15, 20, 24)  # β = 0.1, 0.849, 3.53, 11.6, 30


@jit
def _many_deriv(x, mode, dx, aux, model, work, n):  # type: ignore[no-untyped-def]  # pragma: no cover
    for _ in range(n):
        deriv(x, mode, dx, aux, model, work)


@jit
def _many_rk4(x, k1, h, mode, out, model, scratch, n):  # type: ignore[no-untyped-def]  # pragma: no cover
    for _ in range(n):
        rk4_step(x, k1, h, mode, out, model, scratch)


@jit
def _many_lawson(x, k1, h, mode, out, model, scratch, lw, n):  # type: ignore[no-untyped-def]  # pragma: no cover
    for _ in range(n):
        lawson_step(x, k1, h, mode, out, model, scratch, lw)


@jit
def _many_exp(lw, h, n):  # type: ignore[no-untyped-def]  # pragma: no cover
    for i in range(n):  # a new length each time: no cache hit
        lw.h_last[0] = -1.0
        lw.h_last[1] = -1.0
        propagators(lw, h * (1.0 + 1e-6 * i))


def _best(f: Any, *a: Any, repeats: int = 5) -> float:
    f(*a)
    best = np.inf
    for _ in range(repeats):
        c = time.process_time()
        f(*a)
        best = min(best, time.process_time() - c)
    return float(best)


def profile(beta: float) -> dict[str, Any]:
    """Phases and per-piece costs of one SSHI point (the settings before §6)."""
    opts = SSHI_LEVERS["lawson (before)"]
    pairs = C.pairs("sshi", beta)
    out: dict[str, Any] = {"beta": beta}
    tb, ts, ta, tl = (np.inf,) * 4
    for _ in range(3):
        c = time.process_time()
        sysm = build_system(C.FLAG, pairs)
        c1 = time.process_time()
        sol = simulate(sysm, opts)
        c2 = time.process_time()
        analyse(sol)
        c3 = time.process_time()
        tb, ts, ta = min(tb, c1 - c), min(ts, c2 - c1), min(ta, c3 - c2)
        args = R.loop_arguments(sysm, sol.options.step, sol.options.cycle, sol.x[0])
        c4 = time.process_time()
        R.integrate(*args)
        tl = min(tl, time.process_time() - c4)
    out |= {"build": tb, "simulate": ts, "loop": tl, "analyse": ta}
    n, dt = sysm.n_state, float(sol.options.dt)
    model = sysm.kernel_model()
    work = make_work(C.FLAG.n_modes, C.FLAG.quad_nodes, 1, model.end_slopes.shape[0])
    scratch = Scratch(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.zeros(6), work)
    x = sol.x_end.copy()
    mode, dx, aux = np.zeros(1, dtype=np.int64), np.empty(n), np.zeros(6)
    m = 20000
    out["rhs_us"] = 1e6 * _best(_many_deriv, x, mode, dx, aux, model, work, m) / m
    deriv(x, mode, dx, aux, model, work)
    k1, xo = dx.copy(), np.empty(n)
    out["rk4_step_us"] = 1e6 * _best(_many_rk4, x, k1, dt, mode, xo, model, scratch, m) / m
    lw = R.new_lawson(R.linear_block(sysm, "lawson"), n)
    propagators(lw, dt)
    out["lawson_step_us"] = 1e6 * _best(_many_lawson, x, k1, dt, mode, xo, model, scratch, lw, m) / m
    lw2 = R.new_lawson(R.linear_block(sysm, "lawson"), n)
    out["exp_pair_us"] = 1e6 * _best(_many_exp, lw2, 0.5 * dt, 200) / 200
    cyc = sol.cycles
    lay = sysm.layout
    amp = cyc[1:, 1] - cyc[1:, 2]
    pe = np.diff(cyc[:, 3 + lay.harv0 - lay.base]) / np.diff(cyc[:, 0])
    out |= {
        "dt": dt,
        "t_end": sol.t_end,
        "grid_steps": round(sol.t_end / dt),
        "events": len(sol.events),
        "up_crossings": len(cyc),
        "cycle_times": cyc[:, 0].tolist(),
        "dA_rel": (np.abs(np.diff(amp)) / amp[1:]).tolist(),
        "dPe_rel": (np.abs(np.diff(pe)) / pe[1:]).tolist(),
    }
    return out


def levers(ref: dict[str, Any]) -> list[dict[str, Any]]:
    """Each lever at the five β of each circuit, side by side."""
    rows = []
    for kind, cfgs in (("sshi", SSHI_LEVERS), ("standard", STANDARD_LEVERS)):
        for i in BETA_INDICES:
            beta = C.BETAS[i]
            for name, o in cfgs.items():
                best, lc = np.inf, None
                for _ in range(3):
                    c = time.process_time()
                    lc = limit_cycle(C.FLAG, C.pairs(kind, beta), o)
                    best = min(best, time.process_time() - c)
                assert lc is not None
                err = C.eta_errors(kind, [{"beta": beta, "eta": lc.efficiency}], ref)[0]
                row = {
                    "kind": kind, "beta": beta, "settings": name, "cpu": best,
                    "dt": lc.solution.options.dt, "t_end": lc.t_end,
                    "up_crossings": lc.n_cycles, "eta_err": err, "status": lc.status.name,
                }  # fmt: skip
                rows.append(row)
                print(
                    f"{kind:8s} beta={beta:7.3f} {name:28s} {best:.4f} CPU s  t_end {lc.t_end:5.1f}  "
                    f"{lc.n_cycles} crossings  eta err {err:.1e}  {lc.status.name}",
                    flush=True,
                )
    return rows


def main() -> None:
    """Profile, then levers; print and write the JSON."""
    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--out", default=str(C.HERE / "results" / "sshi_point_13.json"))
    a = ap.parse_args()
    warnings.simplefilter("ignore", ResultWarning)  # outside the validity rule
    ref = json.loads(C.REFERENCE_FILE.read_text())
    for scheme in ("rk4", "lawson"):  # compile before the clock
        limit_cycle(C.FLAG, C.pairs("sshi", 1.0), S(t_max=1.0, t_min=0.5, scheme=scheme))
    prof = [profile(C.BETAS[i]) for i in C.POINT_INDICES["sshi"]]
    for p in prof:
        print(json.dumps({k: v for k, v in p.items() if not isinstance(v, list)}))
        print("  dA_rel ", " ".join(f"{v:.1e}" for v in p["dA_rel"]))
        print("  dPe_rel", " ".join(f"{v:.1e}" for v in p["dPe_rel"]))
    res = {"profile": prof, "levers": levers(ref)}
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
