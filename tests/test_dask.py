"""Rendering on Dask (frontend.dask_render) against one machine: batches and a banded canvas."""
from __future__ import annotations

import os
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("dask.distributed")

from frontend import batch, dask_render   # noqa: E402
from frontend.cli import main   # noqa: E402
from tilerast.band import band_rows   # noqa: E402
from tilerast.render import RenderSettings, render_commands   # noqa: E402

from .test_band import MIXED, _frame   # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = sorted((ROOT / "svg").rglob("*.svg"))
# Starting a cluster and its two worker processes (numpy, numba, the kernels) is most of this
# file's time; a hang guard for every wait on it.
HANG = 300


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
    with cluster, distributed.Client(cluster) as c:
        c.wait_for_workers(2, timeout=HANG)
        yield c


def _outputs(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_dask_batch_equals_directory_mode(client, tmp_path):
    plain, onto = tmp_path / "plain", tmp_path / "dask"
    assert main(["render", str(ROOT / "svg"), "-o", str(plain), "--workers", "2"]) == 0
    summary = dask_render.render_many(SAMPLES, onto, client, root=ROOT / "svg")
    assert summary.done == len(SAMPLES) and not summary.failed
    a, b = _outputs(plain), _outputs(onto)
    assert len(a) == len(SAMPLES) and a == b


def test_tasks_hold_many_files(client, tmp_path, monkeypatch):
    sizes = []
    real = client.map

    def spy(fn, tasks, **kw):
        sizes.extend(len(t) for t in tasks)
        return real(fn, tasks, **kw)
    monkeypatch.setattr(client, "map", spy)
    jobs = [(str(SAMPLES[0]), str(tmp_path / f"{i}.png")) for i in range(40)]
    summary = dask_render.run_jobs(jobs, client, batch.Options(RenderSettings()))
    assert summary.done == 40 and sizes == [5] * 8   # 4 tasks a worker, not 40
    monkeypatch.setattr(dask_render, "BATCH_FILES", 3)
    sizes.clear()
    dask_render.run_jobs(jobs[:10], client, batch.Options(RenderSettings()))
    assert sizes == [2] * 5


def test_a_failed_file_is_reported_not_raised(client, tmp_path):
    bad = tmp_path / "bad.svg"
    bad.write_text("<svg xmlns='http://www.w3.org/2000/svg'><rect")
    summary = dask_render.render_many([SAMPLES[0], bad], tmp_path / "o", client)
    assert summary.done == 1 and [Path(s).name for s, _ in summary.failed] == ["bad.svg"]


def test_three_band_canvas_equals_the_single_machine_render(client, tmp_path):
    import tifffile
    settings = RenderSettings(tile_size=64, workers=1)
    cl, vp = _frame(MIXED, 300, 768, settings)
    bands = band_rows(vp.height, 256, 256)
    assert len(bands) == 3
    rows = []
    dask_render.render_canvas(cl, vp, settings, client, tmp_path / "c.tif", bands, rows.append)
    assert rows == [256, 256, 256]
    whole = render_commands(cl, vp, settings).image
    np.testing.assert_array_equal(tifffile.imread(tmp_path / "c.tif"), whole)
    # the CommandList went to each worker once, and each set the frame up once
    setups = client.run(lambda: len(dask_render._frames))
    assert sorted(setups.values()) in ([0, 1], [1, 1])


def test_cli_dask_canvas(tmp_path):
    import tifffile
    src = tmp_path / "m.svg"
    src.write_bytes(MIXED)
    assert main(["render", str(src), "-o", str(tmp_path / "m.tif"), "--height", "600",
                 "--dask", "local:1"]) == 0
    assert main(["render", str(src), "-o", str(tmp_path / "m.png"), "--height", "600"]) == 0
    from PIL import Image
    np.testing.assert_array_equal(tifffile.imread(tmp_path / "m.tif"),
                                  np.asarray(Image.open(tmp_path / "m.png").convert("RGBA")))
    # one file and a .png on the cluster: that file, not a folder of that name
    assert main(["render", str(src), "-o", str(tmp_path / "d.png"), "--height", "600",
                 "--dask", "local:1", "--quiet"]) == 0
    assert (tmp_path / "d.png").read_bytes() == (tmp_path / "m.png").read_bytes()


def test_a_worker_killed_mid_batch_still_gives_every_output_once(client, tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    heavy = ROOT / "svg/samples/tilerast-demo.svg"
    for i in range(48):
        shutil.copy(heavy, src / f"d{i:02d}.svg")
    expected = _outputs(_render_one(heavy, tmp_path / "ref"))["d.png"]
    out = tmp_path / "out"
    done = {}
    run = threading.Thread(target=lambda: done.update(s=dask_render.render_many(
        sorted(src.glob("*.svg")), out, client)))
    pids = client.run(os.getpid)
    run.start()
    deadline = time.monotonic() + HANG
    while not (out.exists() and any(out.iterdir())) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert run.is_alive()   # an output is there, the batch is not done
    os.kill(next(iter(pids.values())), signal.SIGKILL)   # one worker, mid-batch
    run.join(HANG)
    assert not run.is_alive()
    summary = done["s"]
    assert summary.done == 48 and not summary.failed
    got = _outputs(out)
    assert sorted(got) == [f"d{i:02d}.png" for i in range(48)]   # no temporary left
    assert all(v == expected for v in got.values())
    client.wait_for_workers(2, timeout=HANG)   # the nanny started a new one


def _render_one(svg: Path, folder: Path) -> Path:
    folder.mkdir()
    assert main(["render", str(svg), "-o", str(folder / "d.png"), "--workers", "1"]) == 0
    return folder
