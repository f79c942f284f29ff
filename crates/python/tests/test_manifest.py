"""One manifest for `pursuit batch` and `pursuit.ray`: the same command over
the same folder writes the same files and the same OUT/manifest.json (byte
for byte), and a run interrupted under one is resumed by the other."""

import json
import pathlib
import shutil

import pytest

ray = pytest.importorskip("ray")

import pursuit  # noqa: E402
import pursuit.ray as pr  # noqa: E402


@pytest.fixture(scope="module")
def ray_local():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def root(cli, tmp_path_factory):
    """Three CDnet-layout sequences of different lengths, two levels deep."""
    r = tmp_path_factory.mktemp("seqs")
    for i, frames in enumerate((12, 30, 20)):
        cli("synth", "--preset", "background", "--layout", "cdnet", "--frames", frames,
            "--size", "96x72", "--seed", i, "--png", "--name", f"s{i}", "--out", r / f"set{i}")
    return r


def _tree(d: pathlib.Path) -> dict:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def _batch(cli, root, out, *cmd, jobs=2):
    return cli("batch", "--input", root, "--jobs", jobs, "--out", out, *cmd)


def _mark_pending(out: pathlib.Path, name: str):
    m = json.loads((out / pr.MANIFEST).read_text())
    for e in m["sequences"]:
        if e["name"] == name:
            e["status"] = "pending"
    (out / pr.MANIFEST).write_text(json.dumps(m, indent=2, sort_keys=True) + "\n")
    shutil.rmtree(out / name)


def test_batch_and_ray_write_the_same_manifest_and_resume_each_other(
    cli, ray_local, root, tmp_path
):
    names = [n for n, _ in pr.discover(root)]
    assert len(names) == 3 and all(n.count("/") == 2 for n in names), names
    batch_out, ray_out = tmp_path / "batch", tmp_path / "ray"
    _batch(cli, root, batch_out, "detect", "--method", "mog2")
    m = pr.run_sequences(root, ray_out, task="detect", method="mog2", workers=2)
    assert sorted(m["run"]["done"]) == names
    a, b = _tree(batch_out), _tree(ray_out)
    assert sorted(a) == sorted(b)
    assert len([k for k in a if k.endswith(".png")]) == 12 + 30 + 20
    assert a == b  # masks and manifest.json, byte for byte
    on_disk = json.loads(a["manifest.json"])
    assert on_disk["command"] == ["detect", "--method", "mog2"]
    assert on_disk["input"] == str(root.resolve())
    assert [(e["name"], e["frames"], e["status"]) for e in on_disk["sequences"]] == [
        (n, f, "done") for n, f in zip(names, (12, 30, 20))
    ]

    # Interrupted under Ray (one sequence not done), resumed by batch.
    c = tmp_path / "ray-then-batch"
    shutil.copytree(ray_out, c)
    _mark_pending(c, names[1])
    line = _batch(cli, root, c, "detect", "--method", "mog2", jobs=1)
    assert "1 run now" in line and "2 done before" in line, line
    assert _tree(c) == a

    # Interrupted under batch, resumed by Ray.
    d = tmp_path / "batch-then-ray"
    shutil.copytree(batch_out, d)
    _mark_pending(d, names[0])
    m = pr.run_sequences(root, d, task="detect", method="mog2")
    assert m["run"]["done"] == [names[0]] and sorted(m["run"]["skipped"]) == names[1:]
    assert _tree(d) == a

    # Parameters are recorded the way batch is given them.
    assert pr.command_of("detect", "mog2", {"history": 50, "var_threshold": 25.0}, None, True) == [
        "detect", "--method", "mog2", "--set", "history=50", "--set", "var_threshold=25",
        "--raw", "--shadows",
    ]
    e = tmp_path / "params"
    _batch(cli, root, e, "detect", "--method", "mog2", "--set", "history=50", "--raw")
    _mark_pending(e, names[2])
    m = pr.run_sequences(root, e, task="detect", method="mog2", params={"history": 50}, post=None)
    assert m["run"]["done"] == [names[2]]
    f = tmp_path / "params-ray"
    pr.run_sequences(root, f, task="detect", method="mog2", params={"history": 50}, post=None)
    assert _tree(e) == _tree(f)

    # Another command in the same folder is refused by both.
    with pytest.raises(ValueError, match="not `detect --method mog`"):
        pr.run_sequences(root, batch_out, task="detect", method="mog")
    with pytest.raises(AssertionError, match="holds a batch of `detect --method mog2`"):
        _batch(cli, root, ray_out, "detect", "--method", "mog")


def test_a_failing_sequence_is_recorded_as_batch_records_it(cli, ray_local, root, tmp_path):
    seqs = tmp_path / "seqs"
    shutil.copytree(root, seqs)
    bad = [p for _, p in pr.discover(seqs)][1]
    for f in (bad / "input").iterdir():
        f.write_bytes(b"not an image")
    out = tmp_path / "out"
    with pytest.raises(pursuit.Error, match="1 of 3 sequences failed"):
        pr.run_sequences(seqs, out, task="detect", method="mog2")
    m = json.loads((out / pr.MANIFEST).read_text())
    st = {e["name"]: e["status"] for e in m["sequences"]}
    assert sorted(st.values()) == ["done", "done", "failed"]
    failed = [e for e in m["sequences"] if e["status"] == "failed"][0]
    assert failed["error"] and not (out / failed["name"]).exists()
    # batch reads the same manifest and retries only the failed one.
    with pytest.raises(AssertionError, match="1 of 3 sequences failed"):
        _batch(cli, seqs, out, "detect", "--method", "mog2")
