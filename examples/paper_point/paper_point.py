"""Standard versus SSHI harvesting at the seed paper's operating point.

U* = 14.5, M* = 0.67, H* = 0.3, C_d = 1.8, full-length electrode, α = 0.065
([SSHI16] §3.1). Each circuit at a load near its optimum (β = 0.9 standard,
β = 3.5 SSHI, Q_i = 1.9): prints A, f, P_e, η and the SSHI gain.

Run: ``python examples/paper_point/paper_point.py`` (N = 10 by default; the
test suite runs it with N = 6 through :func:`main`).
"""

from __future__ import annotations

import piezoflag as pf


def main(n_modes: int = 10) -> dict[str, float]:
    """Run both circuits; return the efficiencies and their ratio."""
    flag = pf.FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=n_modes)
    circuits = {
        "standard": pf.StandardCircuit(alpha=0.065, beta=0.9),
        "sshi": pf.SSHICircuit(alpha=0.065, beta=3.5, q_i=1.9),
    }
    out: dict[str, float] = {}
    for name, circuit in circuits.items():
        lc = pf.limit_cycle(flag, [pf.ElectrodePair(circuit=circuit)])
        print(
            f"{name:9s} A={lc.amplitude:.4f} f={lc.frequency:.4f} "
            f"P_e={lc.power:.4e} eta={lc.efficiency:.4e} ({lc.message})"
        )
        out[name] = lc.efficiency
    out["ratio"] = out["sshi"] / out["standard"]
    print(f"SSHI/standard efficiency ratio: {out['ratio']:.3f}")
    return out


if __name__ == "__main__":
    main()
