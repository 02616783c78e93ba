"""The paper's Table 2 device in SI units: groups, limit cycle, milliwatts.

Maps the measured parameters (μ = 7 g/m, U∞ = 12.7 m/s, L = 10 cm, H = 3 cm,
B = 5.3e-5 N m², C = 58 nF, χ = 3.6e-7 C, G = 1e-6 S, L_e = 50 mH, Q_i = 1.9,
air at 1.2 kg/m³) to U*, M*, α, β, Γ and runs the resolved SSHI switch.

Run: ``python examples/table2_device/table2_device.py``.
"""

from __future__ import annotations

import piezoflag as pf


def main(n_modes: int = 10) -> dict[str, float]:
    """Return the SI results of the Table 2 device on the resolved SSHI switch."""
    dev = pf.TABLE2
    groups = dev.to_dict()["nondimensional"]
    print("groups:", {k: round(v, 4) for k, v in groups.items()})
    lc = pf.limit_cycle(dev.flag_params(n_modes=n_modes), [dev.pair("sshi-rlc")])
    si = pf.to_si(lc, dev)
    print(f"{lc.message}")
    print(
        f"P = {si['power_mw']:.4f} mW at f = {si['frequency_hz']:.2f} Hz, "
        f"tip excursion {si['amplitude_m'] * 100:.2f} cm (peak to peak), "
        f"R = {si['resistance_ohm']:.3g} ohm, L_e = {si['inductance_h']:.3g} H, "
        f"peak voltage {si['voltage_peak_v']:.2f} V"
    )
    return si


if __name__ == "__main__":
    main()
