"""A study's shards as tasks of Dask distributed.

Each task runs one shard exactly as ``cannula sample SCENE --shard k/n`` does (same rows, same
Parquet file, bit for bit) and returns its path; the client gathers the paths in shard order and
``read`` concatenates them. Any Dask cluster works: a ``LocalCluster`` on one machine, or
dask-jobqueue / dask-kubernetes on Slurm or Kubernetes (the command line's array jobs are the
other route: ``docs`` in the README).

>>> from dask.distributed import Client, LocalCluster          # doctest: +SKIP
>>> with LocalCluster(n_workers=2, host="127.0.0.1") as c, Client(c) as client:  # doctest: +SKIP
...     paths = cannula.dask.sample("three-tube", "out", shards=4, count=100_000)
"""
from __future__ import annotations

import os


def _shard(scene, output, shard, study):
    from . import Scene

    return str(Scene.load(scene).sample(output, shard=shard, **study))


def sample(scene, directory, shards, *, client=None, **study):
    """Runs the ``shards`` shards of a study of ``scene`` (a scene file path or an embedded
    scene's name: something every worker can load) as Dask tasks. Each writes
    ``<directory>/<scene name>-<k>-of-<shards>.parquet``. ``study`` takes the keywords of
    ``Scene.sample`` (``count``, ``grid``, ``seed``, ``alpha_deg``, ``beta_span_mm``, ``design``,
    ``accuracy_m``, …). Returns the paths in shard order."""
    from dask.distributed import get_client

    from . import Scene

    if not (isinstance(shards, int) and shards >= 1):
        raise ValueError(f"shards = {shards!r}: must be an integer ≥ 1")
    name = Scene.load(scene).name  # refuses a bad scene before any task starts
    client = client or get_client()
    os.makedirs(directory, exist_ok=True)
    futures = [
        client.submit(_shard, scene, os.path.join(directory, f"{name}-{k}-of-{shards}.parquet"), (k, shards), study, pure=False)
        for k in range(shards)
    ]
    return client.gather(futures)


def read(paths):
    """The rows of the shard files ``paths``, in order, as one pyarrow Table."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    return pa.concat_tables([pq.read_table(p) for p in paths])
