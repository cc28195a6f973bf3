"""A sweep on a ``dask.distributed`` cluster: the same ``cases/<id>/`` folders, row
files and manifest as ``spindle sweep``, resumable the same way.

Only the case dicts go to the workers and only the manifest rows come back (the
signals stay in ``out_dir``), so ``out_dir`` must be a directory that every worker and
the client see at the same path (a shared file system on a cluster).

On one machine::

    from dask.distributed import Client, LocalCluster
    from spindle_dynamics.dask import run_sweep
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        rows = run_sweep("data/sweeps/defect-size.toml", "out/sweep", client)

On a Slurm cluster (``pip install dask-jobqueue``), the same call::

    from dask_jobqueue import SLURMCluster
    cluster = SLURMCluster(cores=1, processes=1, memory="2GB", walltime="02:00:00")
    cluster.scale(jobs=64)
    rows = run_sweep("sweep.toml", "/shared/scratch/sweep", Client(cluster))

On Kubernetes (``dask-kubernetes``: ``KubeCluster(name="sweep", image=...)``, an image
with this package installed) or over SSH (``dask.distributed.SSHCluster(["head",
"node1", "node2"])``), likewise: build the cluster, pass ``Client(cluster)``.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Union

from . import sweep as _sweep

PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["run_sweep"]


def run_sweep(
    sweep_file: PathLike,
    out_dir: PathLike,
    client: Any,
    *,
    full: bool = False,
    catalogue: Optional[PathLike] = None,
    yes: bool = False,
    shard: Optional[tuple] = None,
) -> List[Dict[str, Any]]:
    """Runs the cases of ``sweep_file`` on ``client`` (a ``dask.distributed.Client``),
    one task per distinct case, into ``out_dir``; writes ``manifest.parquet`` and
    ``manifest.csv`` there with ``spindle sweep``'s writer (equal to its manifest to the
    byte) and returns the rows in case order.

    Complete cases are skipped (rerun to resume after an interruption). ``shard`` =
    ``(I, N)`` takes every N-th case from the I-th, as ``spindle sweep --shard I/N``.
    ``yes`` confirms a sweep above the command line's limit of 2e7 time steps.
    """
    _sweep.check(sweep_file, yes=yes)
    every = _sweep.cases(sweep_file, full=full, catalogue=catalogue)
    i, n = shard if shard is not None else (0, 1)
    if not (0 <= i < n):
        raise ValueError(f"--shard {i}/{n}: give I/N with 0 <= I < N (e.g. 0/4)")
    mine = [c for c in every if c["case"]["index"] % n == i]
    todo = _sweep.distinct(mine)
    out = os.path.abspath(os.fspath(out_dir))
    os.makedirs(out, exist_ok=True)
    futures = client.map(_sweep.run_case, todo, out_dir=out, pure=False)
    rows = client.gather(futures)
    ordered = _sweep.rows_in_order(mine, rows)
    _sweep.write_manifest(sweep_file, ordered, out, (i, n))
    return ordered
