"""A study's shards as Dask tasks on a local cluster (two worker processes on 127.0.0.1): the
gathered rows are the command line's `sample --shard k/n` files, bit for bit."""
import subprocess

import pytest

import cannula

distributed = pytest.importorskip("dask.distributed")
pq = pytest.importorskip("pyarrow.parquet")
import cannula.dask  # noqa: E402


def test_dask_shards_are_the_cli_shards(cli, tmp_path):
    study = dict(count=3000, seed=7, beta_span_mm=5.0)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        paths = cannula.dask.sample("three-tube", tmp_path / "dask", 3, client=client, **study)
    assert [p.rsplit("/", 1)[1] for p in paths] == [f"three-tube-{k}-of-3.parquet" for k in range(3)]
    rows = cannula.dask.read(paths)
    assert rows.num_rows == 3000
    for k, p in enumerate(paths):
        want = tmp_path / f"cli-{k}.parquet"
        subprocess.run(
            [cli, "sample", "three-tube", "--count", "3000", "--seed", "7", "--beta-span-mm", "5", "--shard", f"{k}/3", "-o", str(want)],
            check=True,
            capture_output=True,
        )
        assert open(p, "rb").read() == want.read_bytes(), f"shard {k}"
        assert pq.read_table(p).equals(pq.read_table(want))
    # The same rows as one process writing the whole study.
    whole = tmp_path / "whole.parquet"
    cannula.Scene.load("three-tube").sample(whole, **study)
    assert pq.read_table(whole).equals(rows)


def test_a_study_under_loads_from_python_is_the_cli_study(cli, tmp_path):
    # tip-load's tip force and weights: the loaded model per row, with the plate's wrench.
    got = cannula.Scene.load("tip-load").sample(tmp_path / "py.parquet", grid=3)
    want = tmp_path / "cli.parquet"
    subprocess.run([cli, "sample", "tip-load", "--grid", "3", "-o", str(want)], check=True, capture_output=True)
    assert open(got, "rb").read() == want.read_bytes()
    t = pq.read_table(got)
    assert t.num_rows == 27 and all(t.column("stable").to_pylist())
    assert pq.read_metadata(got).metadata[b"cannula.tip_force_n"] == b"[3e-1, 0e0, 0e0]"
    for c in ["base_force_x_n", "base_force_y_n", "base_force_z_n", "base_moment_x_nm", "base_moment_y_nm", "base_moment_z_nm"]:
        assert c in t.column_names


def test_dask_refuses_a_bad_scene_before_any_task(tmp_path):
    with pytest.raises(OSError, match="no such scene file"):
        cannula.dask.sample(tmp_path / "missing.toml", tmp_path, 2, client=object())
    with pytest.raises(ValueError, match="shards = 0"):
        cannula.dask.sample("three-tube", tmp_path, 0, client=object())


def test_slurm_array_script_writes_the_whole_study(cli, repo, tmp_path):
    """assets/jobs/slurm-sample.sh, run as three array tasks, writes the rows of one whole study."""
    import os

    paths = []
    for k in range(3):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID=str(k), SLURM_ARRAY_TASK_COUNT="3", COUNT="90", OUT=str(tmp_path), CANNULA=cli)
        subprocess.run(["bash", str(repo / "assets/jobs/slurm-sample.sh")], env=env, check=True, capture_output=True)
        paths.append(tmp_path / f"three-tube-{k}-of-3.parquet")
    whole = tmp_path / "whole.parquet"
    subprocess.run(
        [cli, "sample", "three-tube", "--count", "90", "--beta-span-mm", "10", "--seed", "7", "-o", str(whole)],
        check=True,
        capture_output=True,
    )
    assert cannula.dask.read(paths).equals(pq.read_table(whole))
