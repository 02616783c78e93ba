"""Record the fixed set of reference runs used to check that a refactor
preserves behaviour (issue #9): ``python tests/tools/record_golden.py``.

The runs cover the standard, SSHI and resolved-SSHI (RLC) circuits, full and
partial electrodes, two mode counts, several pairs, signed segments, the
voltage trigger, a detection delay, a decaying case and the SciPy backend.
The output, ``tests/data/golden_runs.json``, is compared by
``tests/validation/test_golden_runs.py`` to 1e-12 relative.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

import piezoflag as pf

OUT = Path(__file__).resolve().parents[1] / "data" / "golden_runs.json"


def _flag(n: int, **kw: Any) -> Any:
    base = dict(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=n)
    base.update(kw)
    return pf.FlagParams(**base)


def _pair(lo: float, hi: float, circuit: Any, **kw: Any) -> Any:
    return pf.ElectrodePair(s_minus=lo, s_plus=hi, circuit=circuit, **kw)


STD = pf.StandardCircuit
SSHI = pf.SSHICircuit
RLC = pf.SSHIRLCCircuit


def cases() -> dict[str, tuple[Any, tuple[Any, ...], dict[str, Any]]]:
    """name -> (flag, pairs, options keywords)."""
    c: dict[str, tuple[Any, tuple[Any, ...], dict[str, Any]]] = {}
    for n in (6, 10):
        c[f"std_full_N{n}"] = (_flag(n), (_pair(0, 1, STD(alpha=0.065, beta=0.9)),), {})
        c[f"std_part_N{n}"] = (
            _flag(n),
            (_pair(0.325, 0.825, STD(alpha=0.5, beta=1.0)),),
            {},
        )
        c[f"sshi_full_N{n}"] = (
            _flag(n),
            (_pair(0, 1, SSHI(alpha=0.065, beta=3.0, q_i=1.9)),),
            {},
        )
        c[f"sshi_part_N{n}"] = (
            _flag(n),
            (_pair(0.325, 0.825, SSHI(alpha=0.3, beta=2.0, q_i=1.9)),),
            {},
        )
        c[f"rlc_full_N{n}"] = (
            _flag(n),
            (_pair(0, 1, RLC(alpha=0.065, beta=3.0, q_i=1.9, gamma=180.0)),),
            {},
        )
        c[f"rlc_part_N{n}"] = (
            _flag(n),
            (_pair(0.2, 0.9, RLC(alpha=0.2, beta=2.0, q_i=1.9, gamma=120.0)),),
            {},
        )
    c["sshi_voltage_N6"] = (
        _flag(6),
        (_pair(0, 1, SSHI(alpha=0.1, beta=3.0, q_i=1.9, trigger="voltage")),),
        {},
    )
    c["sshi_delay_N6"] = (
        _flag(6),
        (_pair(0, 1, SSHI(alpha=0.1, beta=3.0, q_i=1.9, switch_delay=0.1)),),
        {},
    )
    c["two_pairs_N6"] = (
        _flag(6),
        (
            _pair(0.0, 0.5, STD(alpha=0.2, beta=1.0)),
            _pair(0.5, 1.0, SSHI(alpha=0.2, beta=2.0, q_i=1.9)),
        ),
        {},
    )
    c["sshi_strong_N10"] = (
        _flag(10),
        (_pair(0, 1, SSHI(alpha=0.5, beta=4.0, q_i=1.9)),),
        {},
    )
    c["segments_N6"] = (
        _flag(6),
        (
            pf.ElectrodePair(
                segments=((0.0, 0.4, 1.0), (0.6, 1.0, -1.0)),
                circuit=STD(alpha=0.2, beta=1.0),
            ),
        ),
        {},
    )
    c["linear_coupling_N6"] = (
        _flag(6, coupling="linear"),
        (_pair(0, 1, STD(alpha=0.2, beta=1.0)),),
        {},
    )
    c["decayed_N6"] = (
        _flag(6, u_star=10.0),
        (_pair(0, 1, STD(alpha=0.1, beta=1.0)),),
        {},
    )
    c["scipy_sshi_N4"] = (
        _flag(4),
        (_pair(0, 1, SSHI(alpha=0.2, beta=2.0, q_i=1.9)),),
        {"backend": "scipy", "t_max": 30.0, "t_min": 1.0, "dt": 0.01},
    )
    return c


def _num(x: Any) -> Any:
    if isinstance(x, float | np.floating):
        return float(x) if np.isfinite(x) else repr(float(x))
    if isinstance(x, list | tuple):
        return [_num(v) for v in x]
    return x


def record_one(flag: Any, pairs: Any, okw: dict[str, Any]) -> dict[str, Any]:
    """Scalar metrics, final state and the shapes/sums of the run's tables."""
    lc = pf.limit_cycle(flag, pairs, pf.SolverOptions(**okw))
    d = lc.to_dict()
    keep = {
        k: _num(v)
        for k, v in d.items()
        if k not in ("message", "version", "parameters", "conventions", "solver")
    }
    sol = lc.solution
    keep["x_end"] = _num(list(np.asarray(sol.x_end, float)))
    keep["n_samples"] = int(sol.t.size)
    keep["x_last_sample"] = _num(list(sol.x[-1]))
    keep["cycles_shape"] = list(sol.cycles.shape)
    keep["events_shape"] = list(sol.events.shape)
    keep["events_sum"] = _num(float(np.sum(sol.events))) if sol.events.size else 0.0
    keep["dt"] = float(sol.options.dt)
    return keep


def main() -> int:
    out = {name: record_one(*spec) for name, spec in cases().items()}
    OUT.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(out)} runs to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
