"""KLT points, pyramidal LK, the motion-form report and recognize-track
against the `pursuit` command on the same synthetic frames.

Points are compared value for value (the command's CSV prints the shortest
text that reads back as the same float32), id masks and figure-18 images
pixel for pixel, the model file and the motion-form JSON exactly.
"""

import json

import numpy as np
import pytest

import pursuit


def _read_points_csv(path):
    """The command's point-track CSV as {frame: (ids, xy float32, status, err float32)}."""
    rows = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    out = {}
    for f in np.unique(rows[:, 0]).astype(int):
        r = rows[rows[:, 0] == f]
        out[int(f)] = (
            r[:, 1].astype(np.uint64),
            r[:, 2:4].astype(np.float32),
            r[:, 4].astype(np.uint8),
            r[:, 5].astype(np.float32),
        )
    return out


def _frames(seq_dir):
    return [(n, f) for n, f in pursuit.Sequence(seq_dir)]


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--max-corners", "60", "--set", "fb_threshold=0.5", "--set", "residual=ssd"],
         {"max_corners": 60, "fb_threshold": 0.5, "residual": "ssd"}),
    ],
)
def test_point_tracker_rows_equal_cli(cli, otb_seq, tmp_path, cli_args, kwargs):
    out = tmp_path / "points.csv"
    cli("points", "--input", otb_seq / "img", "--out", out, *cli_args)
    theirs = _read_points_csv(out)
    pt = pursuit.PointTracker(**kwargs)
    frames = _frames(otb_seq / "img")
    ours = {}
    for n, f in frames:
        ids, xy, st, err = pt.push(f)
        assert ids.dtype == np.uint64 and xy.dtype == np.float32 and xy.shape == (len(ids), 2)
        if len(ids):
            ours[n] = (ids, xy, st, err)
    assert pt.frames == len(frames)
    assert sorted(ours) == sorted(theirs)
    assert sum(len(v[0]) for v in ours.values()) > 50, "points are tracked"
    for n in theirs:
        for a, b in zip(ours[n], theirs[n]):
            assert np.array_equal(a, b), f"frame {n}"
    alive = pt.alive()
    assert alive and all(t["end"] is None for t in alive)
    kills = pt.kills()
    assert set(kills) == {"lost", "forward_backward", "previous_patch", "initial_patch"}
    ended = pt.drain_finished()
    assert sum(kills.values()) == len(ended) and pt.drain_finished() == []


def test_lk_equals_the_klt_forward_step_of_the_cli(cli, flow_frames, tmp_path):
    # The command's KLT tracks frame 0's points into frame 1 with PyramidLk
    # at the default parameters: the rows it keeps are lk's estimates.
    seq = flow_frames[0].parent
    out = tmp_path / "points.csv"
    cli("points", "--input", seq, "--out", out)
    rows = _read_points_csv(out)
    (n0, f0), (n1, f1) = _frames(seq)[:2]
    ids0, xy0, _, _ = rows[n0]
    ids1, xy1, st1, _ = rows[n1]
    nxt, status, err = pursuit.lk(f0, f1, xy0)
    assert nxt.shape == xy0.shape and status.shape == (len(xy0), 1) and err.shape == (len(xy0), 1)
    by_id = {int(i): k for k, i in enumerate(ids0)}
    # Rows of tracklets born in frame 0 and tracked into frame 1 (not re-detections).
    tracked = [k for k in range(len(ids1)) if st1[k] == 1 and int(ids1[k]) in by_id]
    assert len(tracked) > 10
    for k in tracked:
        j = by_id[int(ids1[k])]
        assert status[j, 0] == 1
        assert np.array_equal(nxt[j], xy1[k]), f"point {ids1[k]}"
    # OpenCV's names, shapes and flags give the same values.
    cv_pts = xy0.reshape(-1, 1, 2)
    nxt2, status2, err2 = pursuit.calcOpticalFlowPyrLK(
        f0, f1, cv_pts, None, winSize=(21, 21), maxLevel=3, criteria=(3, 30, 0.01)
    )
    assert nxt2.shape == cv_pts.shape
    assert np.array_equal(nxt2.reshape(-1, 2), nxt) and np.array_equal(status2, status)
    assert np.array_equal(err2, err)
    # Initial estimates: starting at the answer changes little.
    nxt3, status3, _ = pursuit.calcOpticalFlowPyrLK(
        f0, f1, cv_pts, nxt2, flags=pursuit.OPTFLOW_USE_INITIAL_FLOW
    )
    ok = (status3[:, 0] == 1) & (status[:, 0] == 1)
    assert np.abs(nxt3[ok] - nxt2[ok]).max() < 0.05
    with pytest.raises(pursuit.Error, match="square"):
        pursuit.calcOpticalFlowPyrLK(f0, f1, cv_pts, None, winSize=(21, 15))
    with pytest.raises(pursuit.Error, match="win_size"):
        pursuit.lk(f0, f1, xy0, win_size=4)


def test_lk_recovers_a_known_shift():
    rng = np.random.default_rng(3)
    base = rng.integers(0, 256, (120, 160)).astype(np.float32)
    # Smooth texture: a shifted copy by (2.5, -1.25) px via its Fourier phase.
    k = np.fft.fft2(base)
    fy = np.fft.fftfreq(120)[:, None]
    fx = np.fft.fftfreq(160)[None, :]
    lowpass = np.exp(-((fx**2 + fy**2) / (2 * 0.05**2)))
    a = np.real(np.fft.ifft2(k * lowpass))
    b = np.real(np.fft.ifft2(k * lowpass * np.exp(-2j * np.pi * (fx * 2.5 + fy * -1.25))))
    norm = lambda x: np.clip((x - a.min()) / (a.max() - a.min()) * 255, 0, 255).astype(np.uint8)
    pa, pb = norm(a), norm(b)
    pts = np.array([[x, y] for x in range(40, 121, 20) for y in range(30, 91, 20)], np.float32)
    nxt, status, err = pursuit.lk(pa, pb, pts)
    assert status.all()
    d = nxt - pts
    assert np.abs(d[:, 0] - 2.5).max() < 0.1 and np.abs(d[:, 1] + 1.25).max() < 0.1
    assert (err >= 0).all()


def test_analyze_flow_equals_cli_json(cli, tmp_path):
    h, w = 48, 64
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    fields = {
        "expansion": np.dstack([(x - 20) / 25, (y - 10) / 25]),
        "rotation": np.dstack([-(y - 24) * 0.02, (x - 32) * 0.02]),
        "translation": np.dstack([np.full_like(x, 1.5), np.full_like(x, -0.5)]),
    }
    for name, f in fields.items():
        f = np.ascontiguousarray(f, dtype=np.float32)
        f[0, 0] = pursuit.FLOW_UNKNOWN  # unknown vectors are left out on both sides
        path = tmp_path / f"{name}.flo"
        pursuit.write_flo(path, f)
        theirs = json.loads(cli("flow", "analyze", path, "--json"))
        ours = pursuit.analyze_flow(pursuit.read_flo(path))
        assert ours["class"] == name
        affine = ours.pop("affine")
        assert ours == theirs, name
        assert set(affine) == {"a", "b", "centroid", "rms_radius", "residual"}
    # A mask restricts the report; regions are the per-label masks.
    f = fields["expansion"].astype(np.float32)
    labels = np.zeros((h, w), np.uint8)
    labels[:, : w // 2] = 1
    labels[:, w // 2 :] = 3
    regions = pursuit.analyze_flow_regions(f, labels)
    assert [l for l, _ in regions] == [1, 3]
    for l, r in regions:
        assert r == pursuit.analyze_flow(f, (labels == l).astype(np.uint8))
    with pytest.raises(pursuit.Error):
        pursuit.analyze_flow(np.zeros((1, 2, 2), np.float32))


@pytest.fixture(scope="session")
def davis_seq(cli, tmp_path_factory):
    """A DAVIS-layout `battery-2` scene (three moving objects): JPEGImages/, Annotations/, ids/."""
    out = tmp_path_factory.mktemp("davis") / "synth"
    cli("synth", "--preset", "battery-2", "--layout", "masks", "--out", out,
        "--frames", 8, "--size", "96x72", "--seed", 1)
    seq = out / "battery-2"
    assert (seq / "ids" / "00000.png").exists()
    return seq


def _ids(path):
    return pursuit.read_object_ids(path)


# Rows of the legend `pursuit recognize-track --viz` draws over figure 18.
LEGEND_ROWS = 2 + 10 * 5


@pytest.mark.parametrize("variant", ["thesis", "best"])
def test_recognize_track_equals_cli(cli, davis_seq, tmp_path, variant):
    out, viz, model = tmp_path / "ids", tmp_path / "viz", tmp_path / "m.model"
    cli("recognize-track", "--input", davis_seq / "JPEGImages",
        "--init", davis_seq / "Annotations" / "00000.png", "--variant", variant,
        "--out", out, "--viz", viz, "--save-model", model)
    seq = pursuit.Sequence(davis_seq / "JPEGImages")
    frames = []
    while (m := seq.read_with_meta()) is not None:
        frames.append(m)
    rt = pursuit.RecognizeTrack(variant)
    init = _ids(davis_seq / "Annotations" / "00000.png")
    assert init.dtype == np.uint16
    ours_model = tmp_path / "ours.model"
    first = rt.init(frames[0][2], init, save_model=ours_model)
    assert rt.ids == [1, 2, 3] and rt.variant == variant
    assert ours_model.read_text() == model.read_text()
    stem = lambda name: name.rsplit(".", 1)[0]
    assert np.array_equal(first, _ids(out / f"{stem(frames[0][1])}.png"))
    moved = False
    for _, name, f in frames[1:]:
        ids = rt.step(f)
        assert ids.dtype == np.uint16 and ids.shape == f.shape[:2]
        assert np.array_equal(ids, _ids(out / f"{stem(name)}.png")), name
        fig = rt.figure18(f)
        # The CLI's --viz frame is figure18 with a legend drawn over its top
        # rows (a title and four swatch lines, 10 px each from y = 2).
        png = pursuit.read_image(viz / f"{stem(name)}.png")
        assert np.array_equal(fig[LEGEND_ROWS:], png[LEGEND_ROWS:]), name
        assert not np.array_equal(fig[:LEGEND_ROWS], png[:LEGEND_ROWS]), "legend drawn"
        moved |= not np.array_equal(ids, first)
    assert moved, "the objects move"


def test_recognize_track_auto_and_model_equal_cli(cli, davis_seq, tmp_path):
    model = tmp_path / "m.model"
    frames_dir, ann = davis_seq / "JPEGImages", davis_seq / "Annotations" / "00000.png"
    cli("recognize-track", "--input", frames_dir, "--init", ann, "--variant", "presence",
        "--out", tmp_path / "first", "--save-model", model)
    frames = list(pursuit.Sequence(frames_dir))
    names = sorted(p.stem for p in frames_dir.iterdir())
    for mode in ("auto", "model"):
        out = tmp_path / mode
        args = ["--auto"] if mode == "auto" else ["--init", ann]
        cli("recognize-track", "--input", frames_dir, *args, "--model", model,
            "--variant", "presence", "--out", out)
        rt = pursuit.RecognizeTrack("presence", model=model)
        first = rt.init_auto(frames[0][1]) if mode == "auto" else rt.init(frames[0][1], _ids(ann))
        got = [first] + [rt.step(f) for _, f in frames[1:]]
        for name, ids in zip(names, got):
            assert np.array_equal(ids, _ids(out / f"{name}.png")), f"{mode} {name}"
    # The same model given as text.
    rt = pursuit.RecognizeTrack("presence", model_text=model.read_text())
    assert np.array_equal(rt.init_auto(frames[0][1]), _ids(tmp_path / "auto" / f"{names[0]}.png"))
    with pytest.raises(pursuit.Error, match="model"):
        pursuit.RecognizeTrack("presence").init_auto(frames[0][1])
    with pytest.raises(pursuit.Error, match="valid"):
        pursuit.RecognizeTrack("nope")
    with pytest.raises(pursuit.Error, match="init"):
        pursuit.RecognizeTrack("thesis").step(frames[0][1])
    with pytest.raises(pursuit.Error, match="no object"):
        pursuit.RecognizeTrack("thesis").init(frames[0][1], np.zeros((72, 96), np.uint16))


def test_train_model_equals_cli_model_file(cli, davis_seq, tmp_path):
    model = tmp_path / "t.model"
    cli("recognize-track", "train", "--input", davis_seq / "JPEGImages",
        "--masks", davis_seq / "ids", "--every", 3, "--repeats", 1, "--hidden", 16,
        "--seed", 2, "--model", model)
    frames = [f for _, f in pursuit.Sequence(davis_seq / "JPEGImages")]
    masks = [_ids(p) for p in sorted((davis_seq / "ids").glob("*.png"))]
    assert len(masks) == len(frames)
    text, report = pursuit.train_model(frames[::3], masks[::3], hidden=16, seed=2)
    assert text == model.read_text()
    assert report["objects"] == 3 and report["spots"] > 0
    # NaN when the spots are too few for a validation split (as the command prints).
    va = report["validation_accuracy"]
    assert (va != va or 0.0 <= va <= 1.0) and report["train_accuracy"] > 0.5
    assert "best" in pursuit.recognize_track_variants()
