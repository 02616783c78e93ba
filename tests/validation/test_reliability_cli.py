"""Exit codes and failure messages of ``piezoflag run`` and ``stability``
(issue #15, items 2, 3 and 7; the table of docs/reliability.md).

=====  =========================================================================
code   meaning
=====  =========================================================================
0      a valid answer: a saturated cycle inside the model's validity, or DECAYED
2      bad input (out of range; t_max/dt above --max-steps)
3      no valid answer: BLEW_UP, NUMERICAL_INSTABILITY, SINGULAR, T_MAX, a
       cycle outside validity; ``stability``: no threshold in the scanned range
130    interrupted (Ctrl-C)
=====  =========================================================================

They were inverted: ``run --u-star 40`` (BLEW_UP) exited 0 and ``--u-star 5``
(DECAYED, "no flutter") exited 1.
"""

from __future__ import annotations

import time

import pytest

from piezoflag.errors import PiezoflagError
from piezoflag.model.stability import critical_velocity
from piezoflag.params.flag import FlagParams

FAST = ["--modes", "6"]


def test_blow_up_exits_3(cli) -> None:
    r = cli(["run", "--u-star", "40", *FAST, "--json"])
    assert r.code == 3
    d = r.json()
    assert d["status"] == "BLEW_UP" and d["blew_up"] is True
    assert "BLEW_UP" in r.err


def test_decayed_exits_0_as_no_flutter(cli) -> None:
    r = cli(["run", "--u-star", "5", *FAST, "--json"])
    assert r.code == 0, r.err
    d = r.json()
    assert d["status"] == "DECAYED" and d["fluttering"] is False
    assert d["amplitude"] == 0.0 and d["power"] == 0.0 and d["efficiency"] == 0.0
    assert d["valid"] is True
    assert r.err == ""


def test_saturated_valid_exits_0(cli) -> None:
    r = cli(["run", *FAST, "--json"])
    assert r.code == 0 and r.json()["status"] == "SATURATED"


def test_t_max_before_saturation_exits_3(cli) -> None:
    r = cli(["run", "--modes", "4", "--t-max", "200"])
    assert r.code == 3
    assert "T_MAX" in r.out and "t_max was reached" in r.err


def test_outside_validity_exits_3(cli) -> None:
    """U* = 25 saturates at A = 1.29 > 1, beyond the cubic model."""
    r = cli(["run", "--u-star", "25", *FAST, "--json"])
    assert r.code == 3
    d = r.json()
    assert d["saturated"] is True and d["valid"] is False
    assert "outside the cubic model's validity" in d["message"]


def test_small_beta_saturates_at_the_automatic_step(cli) -> None:
    """β = 0.01 blew up at the old automatic step (reported as physics)."""
    r = cli(["run", "--beta", "0.01", *FAST, "--json"])
    assert r.code == 0, r.err
    d = r.json()
    assert d["status"] == "SATURATED"
    assert d["amplitude"] == pytest.approx(0.7118, abs=1e-3)
    solver = d["solver"]
    assert solver["dt"] < solver["dt_limit"] == pytest.approx(0.02785, abs=1e-5)


def test_numerical_instability_is_printed_and_exits_3(cli) -> None:
    r = cli(["run", "--beta", "0.01", "--dt", "0.0294", *FAST])
    assert r.code == 3
    assert "NUMERICAL_INSTABILITY" in r.out
    assert "numerical instability, not physics" in r.out
    assert "dt <= 0.0278" in r.err and "dt=None" in r.err
    assert "O(y³)" not in r.out + r.err
    j = cli(["run", "--beta", "0.01", "--dt", "0.0294", *FAST, "--json"]).json()
    assert j["status"] == "NUMERICAL_INSTABILITY" and j["blew_up"] is False


@pytest.mark.parametrize(
    ("argv", "parts"),
    [
        (["--t-max", "1e7"], ("t_max/dt = 1e+07/0.03", "max_steps = 2e+07")),
        (["--dt", "1e-9"], ("t_max/dt = 1500/1e-09", "1.5e+12 steps")),
        (["--t-max", "100", "--max-steps", "1000"], ("max_steps = 1e+03",)),
    ],
)
def test_too_many_steps_exit_2_fast(cli, argv, parts) -> None:
    """Was a 66 GiB (t_max = 1e7) or 284 TiB (dt = 1e-9) allocation."""
    t0 = time.perf_counter()
    r = cli(["run", *FAST, *argv])
    assert time.perf_counter() - t0 < 10.0
    assert r.code == 2
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("piezoflag run: error: ")
    for part in parts:
        assert part in lines[0], (part, lines[0])


def test_max_steps_lifts_the_cap(cli) -> None:
    """With the cap lifted t_max = 1e7 runs (in bounded memory) to its answer."""
    r = cli(["run", "--u-star", "40", *FAST, "--t-max", "1e7", "--max-steps", "1e9"])
    assert r.code == 3 and "BLEW_UP" in r.err
    for bad in ("0", "1.5", "many"):
        assert cli(["run", *FAST, "--max-steps", bad]).code == 2, bad


def test_ctrl_c_exits_130(cli, monkeypatch) -> None:
    import piezoflag.cli.run_cmd as run_cmd

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_cmd, "limit_cycle", interrupted)
    assert cli(["run", *FAST]).code == 130


@pytest.mark.parametrize("command", ["run", "stability"])
def test_help_documents_the_exit_codes(cli, command: str) -> None:
    r = cli([command, "--help"])
    assert r.code == 0
    text = r.out[r.out.index("exit status:") :]
    for code in ("0 ", "2 ", "3 ", "130 "):
        assert f"\n  {code}" in text, code


# -- stability ----------------------------------------------------------------------
def test_stability_without_fluid_names_an_existing_option(cli) -> None:
    """``--m-star 0`` said "raise u_max", an option the CLI did not have (and
    raising it cannot help: without fluid there is no flutter)."""
    r = cli(["stability", "--m-star", "0", "--json"])
    assert r.code == 3
    d = r.json()
    assert d["u_star_c"] is None
    assert "--m-star" in d["message"] and "u_max" not in d["message"]
    assert "Traceback" not in r.err and "--m-star" in r.err


def test_stability_stable_range_names_u_max_option(cli) -> None:
    r = cli(["stability", "--modes", "4", "--u-max", "5", "--json"])
    assert r.code == 3
    msg = r.json()["message"]
    assert "[0.5, 5]" in msg and "raise --u-max" in msg


def test_stability_already_unstable_names_u_min_option(cli) -> None:
    r = cli(["stability", "--modes", "4", "--u-min", "20"])
    assert r.code == 3 and "lower --u-min" in r.err


def test_stability_scan_range_options(cli) -> None:
    r = cli(["stability", "--modes", "4", "--u-min", "10", "--u-max", "14", "--json"])
    assert r.code == 0
    assert 12.0 < r.json()["u_star_c"] < 14.0


def test_critical_velocity_errors_say_what_to_do() -> None:
    from piezoflag.model.stability import NoThresholdError

    flag = FlagParams(u_star=10.0, m_star=0.0, h_star=0.3, n_modes=4)
    with pytest.raises(NoThresholdError, match="m_star = 0") as err:
        critical_velocity(flag)
    assert err.value.reason == "no_fluid" and isinstance(err.value, PiezoflagError)
    assert "u_max" not in str(err.value)
    flag = FlagParams(u_star=10.0, m_star=0.67, h_star=0.3, n_modes=4)
    with pytest.raises(NoThresholdError, match="raise u_max") as err:
        critical_velocity(flag, u_max=5.0)
    assert (err.value.reason, err.value.u_max) == ("above_u_max", 5.0)
    with pytest.raises(NoThresholdError, match="lower u_min") as err:
        critical_velocity(flag, u_min=20.0)
    assert err.value.reason == "below_u_min"
