"""Sweeps (data/sweeps/FORMAT.md) from Python: a sweep file as case dicts, one case run
into a sweep directory, and the manifest, exactly as ``spindle sweep`` does them.

A case dict holds everything a worker needs and nothing else: ``case`` (the resolved
case: ``index``, ``id``, ``params``, ``case_toml``, ``model_toml``, ``steps``...),
``diagnosis`` (the sweep's diagnosis settings), ``engine`` (``"reduced"`` or
``"full"``) and ``catalogue`` (an extra catalogue path, or None). It is plain data
(str, int, float, list, dict), so it pickles to any process or machine.

The loop of ``spindle sweep`` in Python::

    from spindle_dynamics import sweep
    cases = sweep.cases("data/sweeps/defect-size.toml")
    rows = [sweep.run_case(c, "out/sweep") for c in sweep.distinct(cases)]
    sweep.write_manifest("data/sweeps/defect-size.toml", sweep.rows_in_order(cases, rows), "out/sweep")
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from . import _native

PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["cases", "check", "distinct", "rows_in_order", "run_case", "write_manifest"]


def cases(sweep_file: PathLike, *, full: bool = False, catalogue: Optional[PathLike] = None) -> List[Dict[str, Any]]:
    """The cases of a sweep file, in sweep order, as dicts (see the module docs).
    ``full`` integrates the full FE model (``spindle sweep --full``); ``catalogue`` is
    an extra bearing catalogue (``--catalogue``). Invalid axes raise
    :class:`~spindle_dynamics.SpindleError` with the field path, before anything runs."""
    return _native.sweep_cases(os.fspath(sweep_file), bool(full), None if catalogue is None else os.fspath(catalogue))


def check(sweep_file: PathLike, *, yes: bool = False) -> Tuple[int, int]:
    """``(cases, time steps)`` of a sweep; raises the command line's error when the
    sweep exceeds the confirmation limit (2e7 time steps) and ``yes`` is false."""
    return _native.sweep_check(os.fspath(sweep_file), bool(yes))


def run_case(case: Dict[str, Any], out_dir: PathLike) -> Dict[str, Any]:
    """Runs one case dict into the sweep directory ``out_dir`` (``inputs/<id>/``,
    ``cases/<id>/``, ``rows/<id>.json``) and returns its manifest row as a dict, with
    ``skipped`` = True when the case's outputs were complete before (it then did not
    run, as in ``spindle sweep``). Never raises for a failed case: the row's ``status``
    is ``"failed"`` and ``error`` says why."""
    row, skipped = _native.sweep_run_case(case, os.fspath(out_dir))
    row["skipped"] = skipped
    return row


def distinct(cases: Sequence[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """The cases with distinct ids, first occurrences in order (a random sample may draw
    one case twice; it runs once)."""
    seen = set()
    out = []
    for c in cases:
        if c["case"]["id"] not in seen:
            seen.add(c["case"]["id"])
            out.append(c)
    return out


def rows_in_order(cases: Sequence[Dict[str, Any]], rows: Sequence[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """One row per case of ``cases`` in order, from the rows of their distinct ids, each
    with the case's own ``index``."""
    by_id = {r["id"]: r for r in rows}
    out = []
    for c in cases:
        r = dict(by_id[c["case"]["id"]])
        r["index"] = c["case"]["index"]
        out.append(r)
    return out


def write_manifest(
    sweep_file: PathLike,
    rows: Sequence[Dict[str, Any]],
    out_dir: PathLike,
    shard: Tuple[int, int] = (0, 1),
) -> List[str]:
    """Writes ``manifest.parquet`` and ``manifest.csv`` (``manifest-I-of-N.*`` for a
    shard ``(I, N)``) of ``rows`` (in case order) into ``out_dir`` with the same writer
    as ``spindle sweep``; returns the paths."""
    clean = [{k: v for k, v in r.items() if k != "skipped"} for r in rows]
    return _native.sweep_write_manifest(os.fspath(sweep_file), clean, os.fspath(out_dir), (int(shard[0]), int(shard[1])))
