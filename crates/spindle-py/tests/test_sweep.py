"""Sweeps from Python and on a Dask LocalCluster against `spindle sweep`: the same case
directories and the same manifest, to the byte."""

import json

import numpy as np
import pytest

import spindle_dynamics as sd
from spindle_dynamics import sweep
from conftest import DATA, cli_error, same_message

CASE = DATA / "cases" / "outer-1mm.toml"


def write_sweep(path, speeds, lengths):
    """A grid of len(speeds) x len(lengths) short cases (4 ms) on the outer-race case."""
    path.write_text(
        f'name = "py test"\nbase = "{CASE.as_posix()}"\ncombine = "grid"\nset = {{ duration = 0.004 }}\n\n'
        f'[[axes]]\nfield = "speed_rpm"\nvalues = {json.dumps(speeds)}\n\n'
        f'[[axes]]\nfield = "defects[0].length"\nvalues = {json.dumps(lengths)}\n'
    )
    return path


@pytest.fixture(scope="module")
def sweep8(tmp_path_factory, cli):
    """An 8-case sweep and its `spindle sweep` output directory."""
    d = tmp_path_factory.mktemp("sweep8")
    s = write_sweep(d / "sweep.toml", [1000.0, 2000.0], [0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3])
    cli("sweep", s, "--out", d / "cli", "--quiet")
    return s, d / "cli"


def same_tree(a, b, ids):
    for i in ids:
        for f in ("signals.npy", "signals.csv"):
            assert (a / "cases" / i / f).read_bytes() == (b / "cases" / i / f).read_bytes(), (i, f)


def test_cases_are_the_sweep(sweep8):
    s, ref = sweep8
    cs = sweep.cases(s)
    assert len(cs) == 8 and [c["case"]["index"] for c in cs] == list(range(8))
    assert {c["engine"] for c in cs} == {"reduced"}
    ids = sorted(p.name for p in (ref / "cases").iterdir())
    assert sorted(c["case"]["id"] for c in cs) == ids
    assert cs[5]["case"]["params"] == [2000.0, 1.0e-3]


def test_run_case_and_manifest_equal_cli(sweep8, tmp_path):
    s, ref = sweep8
    cs = sweep.cases(s)
    rows = [sweep.run_case(c, tmp_path) for c in cs]
    assert all(r["status"] == "ok" and not r["skipped"] for r in rows)
    sweep.write_manifest(s, rows, tmp_path)
    assert (tmp_path / "manifest.parquet").read_bytes() == (ref / "manifest.parquet").read_bytes()
    assert (tmp_path / "manifest.csv").read_bytes() == (ref / "manifest.csv").read_bytes()
    same_tree(tmp_path, ref, [c["case"]["id"] for c in cs])
    # a complete case is skipped, with the same row
    again = sweep.run_case(cs[0], tmp_path)
    assert again["skipped"] and {k: v for k, v in again.items() if k != "skipped"} == {
        k: v for k, v in rows[0].items() if k != "skipped"}


def test_sweep_errors_are_the_cli_messages(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'base = "{CASE.as_posix()}"\ncombine = "grid"\n[[axes]]\nfield = "speed_rmp"\nvalues = [1.0]\n')
    with pytest.raises(sd.SpindleError) as e:
        sweep.cases(bad)
    assert same_message(str(e.value), cli_error(cli("sweep", bad, "--out", tmp_path / "o", check=False)))
    big = tmp_path / "big.toml"
    big.write_text(f'base = "{CASE.as_posix()}"\ncombine = "grid"\nset = {{ duration = 1000.0 }}\n'
                   '[[axes]]\nfield = "speed_rpm"\nvalues = [1000.0, 2000.0]\n')
    with pytest.raises(sd.SpindleError) as e:
        sweep.check(big)
    assert same_message(str(e.value), cli_error(cli("sweep", big, "--out", tmp_path / "o2", check=False)))
    with pytest.raises(sd.SpindleError, match="case dict"):
        sweep.run_case({"case": {}}, tmp_path)


def test_failed_case_is_a_row(tmp_path):
    s = tmp_path / "s.toml"
    s.write_text(f'base = "{CASE.as_posix()}"\ncombine = "grid"\nset = {{ duration = 0.004 }}\n'
                 '[[axes]]\nfield = "speed_rpm"\nvalues = [1000.0, 1.0e9]\n')
    rows = [sweep.run_case(c, tmp_path / "o") for c in sweep.cases(s)]
    assert [r["status"] for r in rows] == ["ok", "failed"] and "speed" in rows[1]["error"]


def test_dask_local_cluster_equals_cli(sweep8, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import pandas as pd
    from spindle_dynamics.dask import run_sweep

    s, ref = sweep8
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc:
        with distributed.Client(lc) as client:
            rows = run_sweep(s, tmp_path, client)
            assert len(rows) == 8 and not any(r["skipped"] for r in rows)
            # the cluster has its two worker processes
            assert len(client.scheduler_info()["workers"]) == 2
            assert (tmp_path / "manifest.parquet").read_bytes() == (ref / "manifest.parquet").read_bytes()
            assert (tmp_path / "manifest.csv").read_bytes() == (ref / "manifest.csv").read_bytes()
            same_tree(tmp_path, ref, [r["id"] for r in rows])
            # resumes: a rerun skips every case and writes the same manifest
            (tmp_path / "manifest.parquet").unlink()
            rows2 = run_sweep(s, tmp_path, client)
            assert all(r["skipped"] for r in rows2)
            assert (tmp_path / "manifest.parquet").read_bytes() == (ref / "manifest.parquet").read_bytes()
            # a shard
            run_sweep(s, tmp_path / "sh", client, shard=(1, 3))
            assert (tmp_path / "sh" / "manifest-1-of-3.csv").is_file()
    m = pd.read_parquet(tmp_path / "manifest.parquet")
    assert len(m) == 8 and set(m["status"]) == {"ok"}
    assert np.array_equal(m["speed_rpm"].to_numpy(), [1000.0] * 4 + [2000.0] * 4)
    with pytest.raises(ValueError, match="--shard 3/3"):
        run_sweep(s, tmp_path, None, shard=(3, 3))


def test_check_counts_the_cases_and_steps(sweep8):
    s, _ = sweep8
    n, steps = sweep.check(s)
    cs = sweep.cases(s)
    assert n == len(cs) == 8 and steps == sum(c["case"]["steps"] for c in cs)
    # above the confirmation limit (2e7 steps) `yes=True` gives the counts instead of the error
    big = write_sweep(s.parent / "big.toml", [1000.0, 2000.0], [1.0e-3]).read_text().replace(
        "duration = 0.004", "duration = 1000.0")
    (s.parent / "big.toml").write_text(big)
    n, steps = sweep.check(s.parent / "big.toml", yes=True)
    assert n == 2 and steps > 2e7
    with pytest.raises(sd.SpindleError, match="--yes"):
        sweep.check(s.parent / "big.toml")


def test_duplicate_cases_run_once_with_the_cli_manifest(cli, tmp_path):
    """A sweep that names one case twice: `distinct` runs it once, `rows_in_order` gives
    each occurrence its row, and the manifest is `spindle sweep`'s, to the byte."""
    s = write_sweep(tmp_path / "dup.toml", [1000.0, 1000.0], [1.0e-3])
    cli("sweep", s, "--out", tmp_path / "cli", "--quiet")
    cs = sweep.cases(s)
    assert len(cs) == 2 and cs[0]["case"]["id"] == cs[1]["case"]["id"]
    todo = sweep.distinct(cs)
    assert todo == [cs[0]]
    rows = [sweep.run_case(c, tmp_path / "py") for c in todo]
    ordered = sweep.rows_in_order(cs, rows)
    assert [r["index"] for r in ordered] == [0, 1] and ordered[0]["id"] == ordered[1]["id"]
    sweep.write_manifest(s, ordered, tmp_path / "py")
    for f in ("manifest.parquet", "manifest.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
