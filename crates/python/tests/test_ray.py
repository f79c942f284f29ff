"""pursuit.ray on a local Ray instance (ray.init(num_cpus=2)): every
sequence done once, outputs equal to processing the sequences one by one
without Ray (and so independent of the number of workers), a re-run resumes
from the manifest, and the throughput at one and two workers is printed."""

import filecmp
import json
import pathlib
import shutil

import pytest

ray = pytest.importorskip("ray")

import pursuit  # noqa: E402
import pursuit.ray as pr  # noqa: E402

N_SEQ = 4


@pytest.fixture(scope="module")
def ray_local():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    # Start both worker processes before timing anything.
    ray.get([ray.remote(lambda: 0).remote() for _ in range(4)])
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def cdnet_root(cli, tmp_path_factory):
    root = tmp_path_factory.mktemp("many")
    for i in range(N_SEQ):
        cli("synth", "--preset", "background", "--layout", "cdnet", "--frames", 40,
            "--size", "320x240", "--seed", i, "--png", "--name", f"seq{i}",
            "--out", root / f"set{i}")
    return root


def _same_tree(a: pathlib.Path, b: pathlib.Path):
    fa = sorted(p.name for p in a.iterdir())
    assert fa == sorted(p.name for p in b.iterdir())
    match, mismatch, errors = filecmp.cmpfiles(a, b, fa, shallow=False)
    assert not mismatch and not errors, (mismatch, errors)


def test_find_sequences_sees_the_cdnet_layout(cdnet_root):
    seqs = pr.find_sequences(cdnet_root)
    assert [s.name for s in seqs] == [f"seq{i}" for i in range(N_SEQ)]
    # Named by their path below the root, as pursuit batch names them.
    names = [n for n, _ in pr.discover(cdnet_root)]
    assert [n.split("/")[0] for n in names] == [f"set{i}" for i in range(N_SEQ)]
    assert all(n.endswith(f"/seq{i}") for i, n in enumerate(names))


def test_ray_outputs_equal_local_and_resume(ray_local, cdnet_root, tmp_path):
    seqs = pr.discover(cdnet_root)
    names = [n for n, _ in seqs]
    local = tmp_path / "local"
    for n, s in seqs:
        r = pr.process_sequence(s, local / n, task="detect", method="mog2")
        assert r["frames"] == 40
    results = {}
    for workers in (1, 2):
        out = tmp_path / f"ray{workers}"
        m = pr.run_sequences(cdnet_root, out, task="detect", method="mog2", workers=workers)
        assert sorted(m["run"]["done"]) == names
        assert m["run"]["frames"] == 40 * N_SEQ
        for n in names:
            _same_tree(local / n, out / n)
        on_disk = json.loads((out / pr.MANIFEST).read_text())
        assert on_disk["pursuit_batch"] == 1
        assert on_disk["command"] == ["detect", "--method", "mog2"]
        assert [e["name"] for e in on_disk["sequences"]] == names
        assert all(e["status"] == "done" and e["frames"] == 40 for e in on_disk["sequences"])
        assert not (out / pr.STAGING).exists()
        results[workers] = m["run"]
    for w, r in results.items():
        print(f"\nray workers={w}: {r['frames']} frames of 320x240 in {r['seconds']:.2f} s "
              f"= {r['fps']:.1f} frames/s")
    print(f"ray speed-up 2 vs 1 workers: {results[2]['fps'] / results[1]['fps']:.2f}x")

    # Resume: a finished run does nothing again...
    out = tmp_path / "ray2"
    again = pr.run_sequences(cdnet_root, out, task="detect", method="mog2")
    assert again["run"]["done"] == [] and len(again["run"]["skipped"]) == N_SEQ
    # ...and a run stopped before two sequences finished redoes only those.
    m = json.loads((out / pr.MANIFEST).read_text())
    redo = [names[1], names[3]]
    for e in m["sequences"]:
        if e["name"] == redo[0]:
            e["status"] = "pending"
            shutil.rmtree(out / e["name"])
        if e["name"] == redo[1]:
            e["status"] = "pending"
            shutil.rmtree(out / e["name"])
            (out / e["name"]).mkdir()
            (out / e["name"] / "bin000001.png").write_bytes(b"half-written garbage")
    (out / pr.MANIFEST).write_text(json.dumps(m))
    (out / pr.STAGING / "0000").mkdir(parents=True)
    resumed = pr.run_sequences(cdnet_root, out, task="detect", method="mog2")
    assert sorted(resumed["run"]["done"]) == redo
    for n in names:
        _same_tree(local / n, out / n)
    # Other options in the same folder are refused, not mixed.
    with pytest.raises(ValueError, match="options"):
        pr.run_sequences(cdnet_root, out, task="detect", method="mog")


def test_ray_track_and_mot_tasks_equal_local(ray_local, otb_seq, mot_seq, tmp_path):
    for task, seq, method, name in (("track", otb_seq, "kcf", "boxes.txt"),
                                    ("mot", mot_seq, "sort", "tracks.txt")):
        local = tmp_path / f"local-{task}"
        pr.process_sequence(seq, local, task=task, method=method)
        m = pr.run_sequences([seq], tmp_path / task, task=task, method=method)
        assert m["run"]["done"] == [seq.name]
        assert m["command"] == [task, "--tracker", method]
        assert (tmp_path / task / seq.name / name).read_text() == (local / name).read_text()
