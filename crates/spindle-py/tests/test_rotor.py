"""`Model.unbalance` and `Model.critical` against `spindle unbalance --json` and
`spindle critical --json` on the same inputs: equal to the last bit, and the same error
messages. The Jeffcott rotor (data/spindles/jeffcott.toml) keeps the runs short; one
unbalance run on the reference spindle covers the bearings' tangent at each speed."""

import math
import threading
import time

import numpy as np
import pytest

import spindle_dynamics as sd
from conftest import DATA, cli_error
from test_api import plain, same

JEFFCOTT = DATA / "spindles" / "jeffcott.toml"
REFERENCE = DATA / "spindles" / "reference.toml"

# the Jeffcott rotor's data (jeffcott.toml): shaft length (m), diameter (m), E (Pa),
# disk mass (kg), support stiffness (N/m)
L, D, E, M_DISK, K_B = 0.5, 0.02, 2.1e11, 10.0, 1e6


def jeffcott_k():
    """Lateral stiffness at the disk (N/m): the shaft's centre compliance L^3 / (48 E I)
    in series with the two supports in parallel."""
    ei = E * math.pi * D**4 / 64
    return 1.0 / (L**3 / (48 * ei) + 1.0 / (2 * K_B))


def without_response(r):
    """The report as `--json` prints it: without the complex `response` the package adds."""
    return dict(r, probes=[{k: v for k, v in p.items() if k != "response"} for p in r["probes"]])


# --- unbalance --------------------------------------------------------------------


def test_unbalance_equals_cli(cli_json):
    probes = ["shaft@0.25:y", "shaft@0.25:z", "shaft@0.5:rz"]
    r = sd.Model.load(JEFFCOTT).unbalance("shaft@0.25", 1e-4, (500, 1500, 5), probes, phase_deg=30.0)
    c = cli_json("unbalance", JEFFCOTT, "--at", "shaft@0.25", "--me", "1e-4", "--phase", "30", "--speeds",
                 "500:1500:5", *[a for p in probes for a in ("--probe", p)], "--json")
    assert isinstance(r["speeds_rpm"], np.ndarray) and same(r["speeds_rpm"], c["speeds_rpm"])
    assert [p["probe"] for p in r["probes"]] == probes
    for p, q in zip(r["probes"], c["probes"]):
        for k in ("amplitude", "phase_deg", "re", "im"):
            assert isinstance(p[k], np.ndarray) and p[k].shape == (5,), k
            assert same(p[k], q[k]), (p["probe"], k)
        assert p["response"].dtype == np.complex128
        assert same(p["response"].real, q["re"]) and same(p["response"].imag, q["im"])
    assert plain(without_response(r)) == c


def test_unbalance_matches_the_jeffcott_closed_form():
    """Below the critical speed the undamped Jeffcott disk moves by m e w^2 / (k - m w^2)
    in phase with the unbalance (y at its angle, z 90 degrees behind). The closed form
    leaves out the shaft's mass (1.6e-4 kg, 1.6e-5 of the disk's) whose effect on the
    amplitude is that share times r^2 / (1 - r^2) <= 1.3 at r <= 0.75: below 2.1e-5,
    hence the tolerance 3e-5; the phases are exact up to rounding (1e-9 deg)."""
    me, phase = 2e-5, 30.0
    r = sd.Model.load(JEFFCOTT).unbalance("shaft@0.25", me, "300:1500:5", ["shaft@0.25:y", "shaft@0.25:z"],
                                          phase_deg=phase)
    w = r["speeds_rpm"] * math.pi / 30
    x = me * w**2 / (jeffcott_k() - M_DISK * w**2)
    uy, uz = r["probes"][0], r["probes"][1]
    assert np.all(np.abs(uy["amplitude"] / x - 1) < 3e-5), uy["amplitude"] / x
    assert np.all(np.abs(uz["amplitude"] / x - 1) < 3e-5), uz["amplitude"] / x
    assert np.all(np.abs(uy["phase_deg"] - phase) < 1e-9)
    assert np.all(np.abs(uz["phase_deg"] - (phase - 90)) < 1e-9)
    # the complex response is the amplitude at the phase
    expected = uy["amplitude"] * np.exp(1j * np.radians(uy["phase_deg"]))
    assert np.all(np.abs(uy["response"] - expected) <= 1e-12 * uy["amplitude"])


def test_unbalance_on_the_reference_spindle_equals_cli(cli_json):
    r = sd.Model.load(REFERENCE).unbalance("shaft@0", 1e-5, (1000, 10000, 3), "shaft@0:y")
    c = cli_json("unbalance", REFERENCE, "--at", "shaft@0", "--me", "1e-5", "--speeds", "1000:10000:3", "--probe",
                 "shaft@0:y", "--json")
    for k in ("amplitude", "phase_deg", "re", "im"):
        assert same(r["probes"][0][k], c["probes"][0][k]), k
    assert plain(without_response(r)) == c


UNB = ["unbalance", JEFFCOTT, "--at", "shaft@0.25", "--me", "1e-4"]


@pytest.mark.parametrize(
    "kw, argv",
    [
        (dict(probes="nope@0:y"), ["--speeds", "500:1500:3", "--probe", "nope@0:y"]),
        (dict(probes="shaft@0:q"), ["--speeds", "500:1500:3", "--probe", "shaft@0:q"]),
        (dict(probes="shaft@0.7:y"), ["--speeds", "500:1500:3", "--probe", "shaft@0.7:y"]),
        (dict(speeds_rpm=""), ["--speeds", "", "--probe", "shaft@0:y"]),
        (dict(speeds_rpm=(0, 0, 3)), ["--speeds", "0:0:3", "--probe", "shaft@0:y"]),
        (dict(speeds_rpm=(0, 1000, 1)), ["--speeds", "0:1000:1", "--probe", "shaft@0:y"]),
        (dict(speeds_rpm=(-10, 1000, 3)), ["--speeds=-10:1000:3", "--probe", "shaft@0:y"]),
        (dict(speeds_rpm=(0, 1000, 10001)), ["--speeds", "0:1000:10001", "--probe", "shaft@0:y"]),
        (dict(speeds_rpm="0:1000"), ["--speeds", "0:1000", "--probe", "shaft@0:y"]),
    ],
)
def test_unbalance_errors_are_the_cli_messages(cli, kw, argv):
    args = dict(at="shaft@0.25", me=1e-4, speeds_rpm=(500, 1500, 3), probes="shaft@0:y")
    args.update(kw)
    with pytest.raises(sd.SpindleError) as e:
        sd.Model.load(JEFFCOTT).unbalance(**args)
    assert str(e.value) == cli_error(cli(*UNB, *argv, check=False))


@pytest.mark.parametrize(
    "kw, argv",
    [
        (dict(me=0.0), ["--me", "0"]),
        (dict(me=-1e-4), ["--me=-1e-4"]),
        (dict(me=math.nan), ["--me", "NaN"]),
        (dict(me=math.inf), ["--me", "inf"]),
        (dict(phase_deg=math.nan), ["--me", "1e-4", "--phase", "NaN"]),
        (dict(at="shaft@0.9"), ["--me", "1e-4", "--at", "shaft@0.9"]),
        (dict(at="disk"), ["--me", "1e-4", "--at", "disk"]),
    ],
)
def test_unbalance_field_errors_are_the_cli_messages(cli, kw, argv):
    args = dict(at="shaft@0.25", me=1e-4, speeds_rpm=(500, 1500, 3), probes="shaft@0:y")
    args.update(kw)
    with pytest.raises(sd.SpindleError) as e:
        sd.Model.load(JEFFCOTT).unbalance(**args)
    at = [] if "--at" in argv else ["--at", "shaft@0.25"]
    expected = cli_error(cli("unbalance", JEFFCOTT, *at, *argv, "--speeds", "500:1500:3", "--probe", "shaft@0:y",
                             check=False))
    assert str(e.value) == expected


def test_unbalance_bad_argument_types():
    m = sd.Model.load(JEFFCOTT)
    # the command line requires --probe; the library refuses an empty list by name
    with pytest.raises(sd.SpindleError, match="--probe: give at least one response point"):
        m.unbalance("shaft@0.25", 1e-4, (500, 1500, 3), [])
    with pytest.raises(TypeError, match="me"):
        m.unbalance("shaft@0.25", "1e-4", (500, 1500, 3), "shaft@0:y")
    with pytest.raises(TypeError, match="phase_deg"):
        m.unbalance("shaft@0.25", 1e-4, (500, 1500, 3), "shaft@0:y", phase_deg=None)
    with pytest.raises(TypeError):
        m.unbalance("shaft@0.25", 1e-4, (500, 1500, 3), [3])


# --- critical ---------------------------------------------------------------------


def test_critical_equals_cli(cli_json):
    r = sd.Model.load(JEFFCOTT).critical(max_rpm=12000, points=25, orders="1,2", n=6)
    c = cli_json("critical", JEFFCOTT, "--max-rpm", "12000", "--points", "25", "--orders", "1,2", "--modes", "6",
                 "--json")
    assert r["critical_speeds"] and plain(r["critical_speeds"]) == c["critical_speeds"]
    assert isinstance(r["campbell"]["speeds_rpm"], np.ndarray)
    assert same(r["campbell"]["speeds_rpm"], c["campbell"]["speeds_rpm"])
    for t, u in zip(r["campbell"]["tracks"], c["campbell"]["tracks"]):
        assert same(t["frequencies_hz"], u["frequencies_hz"]) and same(t["mac"], u["mac"])
    assert plain(r) == c


def test_critical_defaults_equal_cli(cli_json):
    r = sd.Model.load(JEFFCOTT).critical(12000.0)
    c = cli_json("critical", JEFFCOTT, "--max-rpm", "12000", "--json")
    assert plain(r) == c


def test_critical_matches_the_jeffcott_closed_form():
    """The cylindrical mode's critical speed sqrt(k / m), forward and backward (no
    gyroscopic effect on a translating disk). The closed form leaves out the shaft's
    mass, 1.6e-5 of the disk's, which lowers the speed by at most half that share
    (8e-6), and Brent's method stops at 1e-6 relative or better (crates/spindle/tests/
    rotor.rs): tolerance 1e-5."""
    r = sd.Model.load(JEFFCOTT).critical(max_rpm=3000, points=11, n=2)
    exact = math.sqrt(jeffcott_k() / M_DISK) * 30 / math.pi
    got = [(c["whirl"], c["rpm"]) for c in r["critical_speeds"]]
    assert sorted(w for w, _ in got) == ["backward", "forward"], got
    for _, rpm in got:
        assert abs(rpm / exact - 1) < 1e-5, (rpm, exact)


@pytest.mark.parametrize(
    "kw, argv",
    [
        (dict(), []),
        (dict(max_rpm=12000, orders="0"), ["--max-rpm", "12000", "--orders", "0"]),
        (dict(max_rpm=12000, orders="none"), ["--max-rpm", "12000", "--orders", "none"]),
        (dict(max_rpm=12000, orders="1,x"), ["--max-rpm", "12000", "--orders", "1,x"]),
        (dict(max_rpm=12000, orders="101"), ["--max-rpm", "12000", "--orders", "101"]),
        (dict(max_rpm=12000, points=2), ["--max-rpm", "12000", "--points", "2"]),
        (dict(max_rpm=12000, points=10001), ["--max-rpm", "12000", "--points", "10001"]),
        (dict(max_rpm=12000, n=0), ["--max-rpm", "12000", "--modes", "0"]),
        (dict(max_rpm=-1.0), ["--max-rpm=-1"]),
        (dict(max_rpm=0.0), ["--max-rpm", "0"]),
        (dict(max_rpm=math.nan), ["--max-rpm", "NaN"]),
    ],
)
def test_critical_errors_are_the_cli_messages(cli, kw, argv):
    with pytest.raises(sd.SpindleError) as e:
        sd.Model.load(JEFFCOTT).critical(**kw)
    assert str(e.value) == cli_error(cli("critical", JEFFCOTT, *argv, check=False))


def test_critical_bad_argument_types():
    m = sd.Model.load(JEFFCOTT)
    with pytest.raises(TypeError, match="max_rpm"):
        m.critical("12000")
    with pytest.raises(ValueError, match="points"):
        m.critical(12000, points=-3)
    with pytest.raises(ValueError, match="n = 2.5"):
        m.critical(12000, n=2.5)


@pytest.mark.parametrize(
    "call",
    [
        lambda: sd.Model.load(REFERENCE).unbalance("shaft@0", 1e-5, (1000, 10000, 3), "shaft@0:y"),
        lambda: sd.Model.load(JEFFCOTT).critical(max_rpm=12000, points=401),
    ],
    ids=["unbalance", "critical"],
)
def test_gil_is_released_during_computation(call):
    """While the call runs in another thread (0.4 s of computation or more), this thread
    keeps running Python: with the GIL held for the whole call it would run only at the
    call's ends (a handful of iterations), with the GIL released ~1e5+ per 0.1 s."""
    t = threading.Thread(target=call)
    count = 0
    t.start()
    time.sleep(0.05)  # let the call enter Rust
    while t.is_alive():
        count += 1
    t.join()
    assert count > 1000
