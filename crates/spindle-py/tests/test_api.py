"""The bindings against the command line on the same inputs: equal to the last bit
(JSON floats are printed shortest-round-trip and parsed correctly rounded, .npy files
hold the raw doubles, so any difference is a real one), and the same error messages."""

import json
import math
import threading
import time
import tomllib

import numpy as np
import pytest

import spindle_dynamics as sd
from conftest import DATA, REPO, cli_error

MODEL = DATA / "spindles" / "reference.toml"
CASE = DATA / "cases" / "outer-1mm.toml"
ACC = "shaft@0.0:y:acc"


def plain(x):
    """A report value as JSON would hold it: tuples and numpy arrays as lists."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    return x


def same(a, b):
    """Bitwise equality of two float arrays (NaN-free by the library's contract)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


# --- Model ------------------------------------------------------------------------


def test_modal_equals_cli(cli_json):
    m = sd.Model.load(MODEL)
    r = m.modal(speed_rpm=10000, n=6, shapes=True)
    c = cli_json("modal", MODEL, "--speed", "10000", "--modes", "6", "--shapes", "--json")
    assert isinstance(r["frequencies_hz"], np.ndarray)
    for k in ("frequencies_hz", "damping_ratios", "undamped_frequencies_hz"):
        assert same(r[k], c[k]), k
    assert plain(r["whirl"]) == c["whirl"] and plain(r["kinds"]) == c["kinds"]
    assert plain(r["shapes"]) == c["shapes"] and plain(r["bearings"]) == c["bearings"]


def test_from_toml_equals_load():
    a = sd.Model.load(MODEL).modal(5000, 4)
    b = sd.Model.from_toml(MODEL.read_text()).modal(5000, 4)
    assert same(a["frequencies_hz"], b["frequencies_hz"])
    assert sd.Model.from_toml(MODEL.read_text()).origin == "<toml>"


def test_campbell_equals_cli(cli_json):
    r = sd.Model.load(MODEL).campbell((0, 20000, 3), n=4)
    c = cli_json("campbell", MODEL, "--speeds", "0:20000:3", "--modes", "4", "--json")
    assert r["frequencies_hz"].shape == (3, 4)
    assert same(r["speeds_rpm"], c["speeds_rpm"])
    assert same(r["frequencies_hz"], c["frequencies_hz"]) and same(r["damping_ratios"], c["damping_ratios"])
    assert plain(r["whirl"]) == c["whirl"]


def test_frf_equals_cli(cli_json):
    r = sd.Model.load(MODEL).frf("shaft@0:y", "shaft@0:y", fmax=3000, points=200, speed_rpm=1000)
    c = cli_json("frf", MODEL, "--in", "shaft@0:y", "--out", "shaft@0:y", "--fmax", "3000", "--points", "200",
                 "--speed", "1000", "--json")
    for k in ("frequency_hz", "magnitude", "phase_rad"):
        assert same(r[k], c[k]), k
    assert plain(r["peaks"]) == c["peaks"]


@pytest.mark.parametrize(
    "call, argv",
    [
        (lambda m: m.modal(n=0), ["modal", MODEL, "--modes", "0"]),
        (lambda m: m.modal(speed_rpm=-5), ["modal", MODEL, "--speed=-5"]),
        (lambda m: m.campbell("0:100"), ["campbell", MODEL, "--speeds", "0:100"]),
        (lambda m: m.frf("nope@0:y", "shaft@0:y"), ["frf", MODEL, "--in", "nope@0:y", "--out", "shaft@0:y"]),
        (lambda m: m.frf("shaft@0:y", "shaft@0:y", points=1), ["frf", MODEL, "--in", "shaft@0:y", "--out",
                                                              "shaft@0:y", "--points", "1"]),
    ],
)
def test_model_errors_are_the_cli_messages(cli, call, argv):
    with pytest.raises(sd.SpindleError) as e:
        call(sd.Model.load(MODEL))
    assert str(e.value) == cli_error(cli(*argv, check=False))
    assert isinstance(e.value, ValueError)


def test_model_load_errors(cli, tmp_path):
    with pytest.raises(sd.SpindleError, match="cannot read"):
        sd.Model.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(MODEL.read_text().replace("speed_rpm", "speed_rmp", 1))
    with pytest.raises(sd.SpindleError) as e:
        sd.Model.load(bad)
    assert str(e.value) == cli_error(cli("modal", bad, check=False))
    with pytest.raises(sd.SpindleError):
        sd.Model.from_toml("not = [toml")


# --- bearing ----------------------------------------------------------------------


def test_bearing_equals_cli(cli_json):
    r = sd.bearing("B7010C", 12000, axial_displacement=2e-5, radial=(3e-6, -1e-6), defect="outer:1e-3@0")
    c = cli_json("bearing", "--type", "B7010C", "--speed", "12000", "--axial-displacement", "2e-5",
                 "--radial=3e-6,-1e-6", "--defect", "outer:1e-3@0", "--json")
    assert r["stiffness"].shape == (5, 5) and r["forces"].shape == (5,)
    assert same(r["stiffness"], c["stiffness"]) and same(r["forces"], c["forces"])
    assert plain(r["balls"]) == c["balls"] and plain(r["frequencies_hz"]) == c["frequencies_hz"]
    assert plain(r["frequencies_nominal_hz"]) == c["frequencies_nominal_hz"]


def test_bearing_axial_force_equals_cli(cli_json):
    r = sd.bearing("B7010C", 6000, axial_force=500.0)
    c = cli_json("bearing", "--type", "B7010C", "--speed", "6000", "--axial-force", "500", "--json")
    assert same(r["delta"], c["delta"]) and same(r["forces"], c["forces"])
    # the solve carries the requested axial force (Newton tolerance well below 1e-6 N)
    assert abs(r["forces"][0] - 500.0) < 1e-6 * 500


@pytest.mark.parametrize(
    "kw, argv",
    [
        (dict(axial_displacement=1.0), ["--axial-displacement", "1.0"]),
        (dict(axial_displacement=1e-5, radial=(1.0, 0.0)), ["--axial-displacement", "1e-5", "--radial", "1.0,0"]),
    ],
)
def test_bearing_errors_are_the_cli_messages(cli, kw, argv):
    with pytest.raises(sd.SpindleError) as e:
        sd.bearing("B7010C", 1000, **kw)
    assert str(e.value) == cli_error(cli("bearing", "--type", "B7010C", "--speed", "1000", *argv, check=False))


def test_bearing_bad_type_and_defect():
    # the command line refuses these in its argument parser; here report() does
    for kw in (dict(), dict(axial_displacement=1e-5, axial_force=100.0)):
        with pytest.raises(sd.SpindleError, match="exactly one of --axial-displacement and --axial-force"):
            sd.bearing("B7010C", 1000, **kw)
    with pytest.raises(sd.SpindleError, match="NOPE"):
        sd.bearing("NOPE", 1000, axial_displacement=1e-5)
    with pytest.raises(sd.SpindleError, match="--defect"):
        sd.bearing("B7010C", 1000, axial_displacement=1e-5, defect="middle:1e-3@0")


# --- simulate and read_signal -----------------------------------------------------


def test_simulate_equals_cli(outer_run):
    r = sd.simulate(CASE, duration=0.02)
    cli_data = np.load(outer_run / "signals.npy")
    assert same(r.to_array(), cli_data)
    summary = json.loads((outer_run / "summary.json").read_text())
    assert list(r.columns) == summary["columns"][1:]
    # by name: "t" is the time, every other name its column
    assert same(r["t"], cli_data[:, 0]) and r["t"] is r.time
    assert same(r[ACC], cli_data[:, summary["columns"].index(ACC)])
    with pytest.raises(KeyError):
        r["nope"]
    for k, v in summary.items():
        if k not in ("run_time_s", "real_time_factor", "case", "model"):
            assert plain(r.summary[k]) == v, k


def test_simulate_dict_and_out(outer_run, tmp_path):
    case = tomllib.loads(CASE.read_text())
    r = sd.simulate(case, duration=0.02, base_dir=CASE.parent, out=tmp_path / "run")
    assert same(r.to_array(), np.load(outer_run / "signals.npy"))
    assert (tmp_path / "run" / "signals.npy").read_bytes() == (outer_run / "signals.npy").read_bytes()
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["signals.csv", "signals.npy", "summary.json"]


def test_simulate_errors_are_the_cli_messages(cli, tmp_path):
    with pytest.raises(sd.SpindleError) as e:
        sd.simulate(CASE, duration=-1.0)
    assert str(e.value) == cli_error(cli("simulate", CASE, "--duration=-1", "--out", tmp_path / "x", check=False))
    bad = tmp_path / "bad.toml"
    bad.write_text(CASE.read_text().replace("speed_rpm", "speed_rmp", 1))
    with pytest.raises(sd.SpindleError) as e:
        sd.simulate(bad)
    assert str(e.value) == cli_error(cli("simulate", bad, "--out", tmp_path / "y", check=False))
    with pytest.raises(sd.SpindleError, match="case dict"):
        sd.simulate({"speed_rpm": None})


def test_read_signal_equals_cli_column(outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    cols = json.loads((outer_run / "summary.json").read_text())["columns"]
    assert same(x, np.load(outer_run / "signals.npy")[:, cols.index(ACC)])
    assert info["fs"] == json.loads((outer_run / "summary.json").read_text())["sample_rate_hz"]
    with pytest.raises(sd.SpindleError, match="no such column"):
        sd.read_signal(outer_run / "signals.npy", var="nope")
    with pytest.raises(sd.SpindleError):
        sd.read_signal(outer_run / "missing.npy")


def test_gil_is_released_during_computation():
    """While a simulation runs in another thread, this thread keeps running Python: with
    the GIL held for the whole call it would run only at the call's ends (a handful of
    iterations), with the GIL released it runs ~1e5+ iterations per 0.1 s."""
    t = threading.Thread(target=lambda: sd.simulate(CASE, duration=0.1))
    count = 0
    t.start()
    time.sleep(0.05)  # let the call enter Rust
    while t.is_alive():
        count += 1
    t.join()
    assert count > 1000


# --- envelope and spectrum --------------------------------------------------------


def test_envelope_equals_cli(cli_json, outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    r = sd.envelope(x, info["fs"], bearing="B7010C", rpm=1000)
    c = cli_json("envelope", outer_run / "signals.npy", "--var", ACC, "--bearing", "B7010C", "--rpm", "1000", "--json")
    assert plain(r["verdict"]) == c["verdict"]
    for k in ("families", "peaks", "band_hz", "fault_frequencies_hz", "notes", "also_present", "df_hz",
              "kurtogram_best", "bands_tried"):
        assert plain(r[k]) == c[k], k
    assert same(r["envelope_spectrum"]["frequency_hz"], c["envelope_spectrum"]["frequency_hz"])
    assert same(r["envelope_spectrum"]["amplitude"], c["envelope_spectrum"]["amplitude"])


def test_envelope_geometry_and_band_equal_cli(cli_json, outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    r = sd.envelope(x, info["fs"], geometry=(16, 11.1, 65.0, 15.0), shaft_hz=1000 / 60, band=(2000, 8000),
                    prewhiten=False, peaks=5)
    c = cli_json("envelope", outer_run / "signals.npy", "--var", ACC, "--geometry", "16,11.1,65,15",
                 "--shaft-hz", repr(1000 / 60), "--band", "2000:8000", "--no-prewhiten", "--peaks", "5", "--json")
    assert plain(r["verdict"]) == c["verdict"] and plain(r["peaks"]) == c["peaks"] and plain(r["families"]) == c["families"]


def test_envelope_without_bearing_equals_cli(cli_json, outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    r = sd.envelope(x, info["fs"])
    c = cli_json("envelope", outer_run / "signals.npy", "--var", ACC, "--json")
    assert "verdict" not in r and plain(r["peaks"]) == c["peaks"] and plain(r["band_hz"]) == c["band_hz"]


def test_spectrum_equals_cli(cli_json, outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    for kw, argv in [
        (dict(), []),
        (dict(window="flattop", fmax=5000.0), ["--window", "flattop", "--fmax", "5000"]),
        (dict(welch=256, psd=True), ["--welch", "256", "--psd"]),
    ]:
        r = sd.spectrum(x, info["fs"], **kw)
        c = cli_json("spectrum", outer_run / "signals.npy", "--var", ACC, *argv, "--json")
        assert same(r["frequency_hz"], c["frequency_hz"]) and same(r["values"], c["values"])
        assert plain(r["peaks"]) == c["peaks"] and plain(r["df_hz"]) == c["df_hz"] and plain(r["units"]) == c["units"]


def _write_npy(path, x):
    np.save(path, np.asarray(x, dtype="<f8"))
    return path


@pytest.mark.parametrize("fn", [sd.envelope, sd.spectrum])
def test_bad_arrays(fn, cli, tmp_path):
    good = np.sin(np.arange(4096) * 0.3)
    with pytest.raises(TypeError, match="dtype complex128"):
        fn(good.astype(complex), 1000.0)
    with pytest.raises(TypeError, match="dtype <U1|dtype object"):
        fn(np.array(["a", "b"]), 1000.0)
    with pytest.raises(ValueError, match=r"1-D .* shape \(2, 2048\)"):
        fn(good.reshape(2, 2048), 1000.0)
    with pytest.raises(TypeError, match="fs"):
        fn(good, "1000")
    verb = fn.__name__
    # NaN and empty records: the library refuses them as it does a file's samples
    nan = good.copy()
    nan[7] = math.nan
    for x in (nan, np.zeros(0)):
        with pytest.raises(sd.SpindleError) as e:
            fn(x, 1000.0)
        expected = cli_error(cli(verb, _write_npy(tmp_path / "x.npy", x), "--fs", "1000", check=False))
        assert str(e.value) == expected.replace(str(tmp_path / "x.npy"), "<array>")
    with pytest.raises(sd.SpindleError) as e:
        fn(good, -1.0)
    assert str(e.value) == cli_error(cli(verb, _write_npy(tmp_path / "g.npy", good), "--fs=-1", check=False))
    # integer and float32 samples are converted exactly
    r32 = fn(good.astype(np.float32), 1000.0)
    r64 = fn(good.astype(np.float32).astype(np.float64), 1000.0)
    assert r32["peaks"] == r64["peaks"]
    ints = (good * 1000).astype(np.int32)
    assert fn(ints, 1000.0)["peaks"] == fn(ints.astype(np.float64), 1000.0)["peaks"]
    # a strided view is the same samples as its contiguous copy
    wide = np.repeat(good, 2)
    assert fn(wide[::2], 1000.0)["peaks"] == fn(np.ascontiguousarray(wide[::2]), 1000.0)["peaks"]
    # booleans, Python objects, long doubles, scalars and 3-D arrays are refused by type or shape
    with pytest.raises(TypeError, match="dtype bool"):
        fn(good > 0, 1000.0)
    with pytest.raises(TypeError, match="dtype object"):
        fn(np.array([1.0, None] * 8), 1000.0)
    if np.dtype(np.longdouble).itemsize > 8:
        with pytest.raises(TypeError, match="dtype float128|dtype longdouble"):
            fn(good.astype(np.longdouble), 1000.0)
    with pytest.raises(ValueError, match=r"1-D .* shape \(\)"):
        fn(np.float64(1.0), 1000.0)
    with pytest.raises(ValueError, match=r"1-D .* shape \(2, 2, 1024\)"):
        fn(good.reshape(2, 2, 1024), 1000.0)
    # an infinite sample is refused as a file's would be
    inf = good.copy()
    inf[3] = math.inf
    with pytest.raises(sd.SpindleError) as e:
        fn(inf, 1000.0)
    expected = cli_error(cli(verb, _write_npy(tmp_path / "i.npy", inf), "--fs", "1000", check=False))
    assert str(e.value) == expected.replace(str(tmp_path / "i.npy"), "<array>")


def test_envelope_option_errors_are_the_cli_messages(cli, outer_run):
    x, info = sd.read_signal(outer_run / "signals.npy", var=ACC)
    for kw, argv in [
        (dict(bearing="B7010C"), ["--bearing", "B7010C"]),
        (dict(shaft_hz=10.0), ["--shaft-hz", "10"]),
        (dict(geometry="3,1,2"), ["--geometry", "3,1,2", "--shaft-hz", "10"]),
        (dict(band="5:1"), ["--band", "5:1"]),
    ]:
        if "geometry" in kw:
            kw = dict(kw, shaft_hz=10.0)
        with pytest.raises(sd.SpindleError) as e:
            sd.envelope(x, info["fs"], **kw)
        assert str(e.value) == cli_error(cli("envelope", outer_run / "signals.npy", "--var", ACC, *argv, check=False))
