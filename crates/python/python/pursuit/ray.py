"""Many sequences on a Ray cluster: one Ray task per sequence, each streaming
its frames through the bindings, results gathered in a manifest.

::

    import ray, pursuit.ray as pr
    ray.init()                          # local; or ray.init(address="auto") on a cluster
    manifest = pr.run_sequences("cdnet/", "out/", task="detect", method="mog2")

Sequences are the sub-folders of a root in the benchmark layouts (CDnet
``input/``, OTB ``img/``, MOTChallenge ``img1/``; see :func:`find_sequences`)
or an explicit list of folders, found and named as ``pursuit batch`` finds
and names them (a sequence's name is its path below the root,
``baseline/highway``). Each sequence is written into the staging folder
``OUT/.batch-partial/`` and renamed to ``OUT/<name>/`` when it finished,
and ``OUT/manifest.json`` is rewritten atomically after each sequence, in
the **same format as** ``pursuit batch`` (see :func:`command_of` and
``crates/python/README.md``, "The batch manifest"): a run of
``run_sequences(root, out, task="detect", method="mog2")`` and one of
``pursuit batch --input root --out out detect --method mog2`` write the
same files and the same manifest, and either resumes the other. Outputs do
not depend on the number of workers: each sequence is processed by one
task, from its first frame, with the same code as :func:`process_sequence`
run locally.

Tasks:

- ``"detect"``: a :class:`pursuit.Detector` (``method``, ``params``,
  ``post``, default ``True``: the command's default post-processing) over
  the frames, one CDnet mask ``bin%06d.png`` per frame (``pursuit
  detect``'s output);
- ``"track"``: a :class:`pursuit.Tracker` (``method``, ``params``) from the
  first row of the sequence's ``groundtruth_rect.txt``, boxes to
  ``boxes.txt`` in the OTB format (``pursuit track``'s output);
- ``"mot"``: a :class:`pursuit.MultiTracker` (``method``, ``params``) on
  ``det/det.txt``, tracks to ``tracks.txt`` in the MOTChallenge format
  (``pursuit mot``'s output).

On a real cluster: start Ray on the nodes (``ray start --head`` on one,
``ray start --address=HEAD:6379`` on the others), install this package on
every node (``pip install ./crates/python``) or pass
``runtime_env={"pip": [...]}`` to ``ray.init``, put the sequences and
``OUT`` on storage every node sees (NFS, a shared mount), and call
``ray.init(address="auto")`` before :func:`run_sequences`.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import time
from typing import Any, Iterable, Optional, Union

import numpy as np

import pursuit

PathLike = Union[str, os.PathLike]

#: The manifest's file name in ``OUT`` (``pursuit batch``'s).
MANIFEST = "manifest.json"
#: The manifest format's version, the value of its ``"pursuit_batch"`` key.
MANIFEST_VERSION = 1
#: The staging folder in ``OUT`` (``pursuit batch``'s).
STAGING = ".batch-partial"
#: Folder levels searched below a root (``pursuit batch``'s).
MAX_DEPTH = 4
#: Extensions of frame files (``formats::sequence::IMAGE_EXTENSIONS``).
IMAGE_EXTENSIONS = ("png", "jpg", "jpeg", "bmp", "tif", "tiff", "ppm", "pgm")
TASKS = ("detect", "track", "mot")


def _layout(d: pathlib.Path) -> Optional[str]:
    for mark in ("input", "img", "img1"):
        if (d / mark).is_dir():
            return mark
    try:
        has_frames = any(
            p.is_file() and p.suffix[1:].lower() in IMAGE_EXTENSIONS for p in d.iterdir()
        )
    except OSError:
        return None
    return "frames" if has_frames else None


def discover(root: PathLike, skip: Optional[PathLike] = None) -> list[tuple[str, pathlib.Path]]:
    """``(name, folder)`` of every sequence under ``root``, sorted by name,
    exactly as ``pursuit batch --input root`` finds them: a folder holding
    ``input/`` (CDnet), ``img/`` (OTB), ``img1/`` (MOTChallenge) or frame
    files is a sequence, named by its ``/``-separated path below ``root``;
    other folders are searched below, :data:`MAX_DEPTH` levels deep; hidden
    folders and ``skip`` (the output folder) are left out. ``root`` itself,
    when it is a sequence, is the one sequence, named by its folder name."""
    root = pathlib.Path(root)
    if _layout(root) is not None:
        return [(root.resolve().name, root)]
    skip_r = pathlib.Path(skip).resolve() if skip is not None else None
    found: list[tuple[str, pathlib.Path]] = []

    def walk(d: pathlib.Path, rel: tuple, depth: int) -> None:
        subs = sorted(
            (p for p in d.iterdir() if not p.name.startswith(".") and p.is_dir()),
            key=lambda p: os.fsencode(p.name),
        )
        for p in subs:
            if skip_r is not None and p.resolve() == skip_r:
                continue
            r = rel + (p.name,)
            if _layout(p) is not None:
                found.append(("/".join(r), p))
            elif depth < MAX_DEPTH:
                walk(p, r, depth + 1)

    walk(root, (), 1)
    found.sort(key=lambda t: t[0])
    return found


def find_sequences(root: PathLike) -> list[pathlib.Path]:
    """The sequence folders under ``root`` (see :func:`discover`), sorted by name."""
    return [p for _, p in discover(root)]


def frames_dir(seq: pathlib.Path) -> pathlib.Path:
    """The frames folder of a sequence in a benchmark layout."""
    for mark in ("input", "img", "img1"):
        if (seq / mark).is_dir():
            return seq / mark
    return seq


def _fmt(v: Any) -> str:
    """A parameter value as the bindings pass it to the library (and as
    ``--set`` would be typed): bools ``true``/``false``, None ``none``,
    integral floats without ``.0``."""
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return str(v)


def command_of(
    task: str = "detect",
    method: str = "mog2",
    params: Optional[dict] = None,
    post: Any = True,
    shadows: bool = False,
) -> list[str]:
    """The ``pursuit batch`` command (after ``--out OUT``) that writes what
    :func:`process_sequence` writes with these options, as it is recorded
    in the manifest's ``"command"``: ``detect --method M [--set K=V ...]
    [--raw | --post K=V ...] [--shadows]``, ``track --tracker M [--set
    K=V ...]``, ``mot --tracker M [--set K=V ...]`` (``--set`` in the
    order of ``params``). A manifest of ``pursuit batch`` is resumed here
    (and the other way round) when its command is this one."""
    if task not in TASKS:
        raise ValueError(f"task `{task}`: expected one of {', '.join(TASKS)}")
    sets = [a for k, v in (params or {}).items() for a in ("--set", f"{k}={_fmt(v)}")]
    if task == "detect":
        cmd = ["detect", "--method", method, *sets]
        if post is None or post is False:
            cmd.append("--raw")
        elif isinstance(post, dict):
            cmd += [a for k, v in post.items() for a in ("--post", f"{k}={_fmt(v)}")]
        elif post is not True:
            raise ValueError("post: expected None, a bool or a dict")
        if shadows:
            cmd.append("--shadows")
        return cmd
    if post not in (None, True) or shadows:
        raise ValueError(f"post and shadows are options of the detect task, not {task}")
    return [task, "--tracker", method, *sets]


def _write_json_atomic(path: pathlib.Path, value: Any) -> None:
    # The bytes serde_json::to_string_pretty writes (keys sorted, two-space
    # indent, UTF-8) and a newline, through a temporary file named as
    # `formats::write_atomic_io` names it (batch removes leftovers).
    text = json.dumps(value, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def process_sequence(
    seq: PathLike,
    out: PathLike,
    task: str = "detect",
    method: str = "mog2",
    params: Optional[dict] = None,
    post: Any = True,
    shadows: bool = False,
    threads: Optional[int] = None,
) -> dict:
    """Streams one sequence through the bindings and writes its outputs into
    ``out`` (created). Returns ``{"frames", "seconds", "outputs"}``.

    ``threads`` sets ``RAYON_NUM_THREADS`` for this process before the
    library's first parallel call (one thread per task is the right choice
    when every core already runs a task)."""
    if threads is not None:
        os.environ["RAYON_NUM_THREADS"] = str(threads)
    seq = pathlib.Path(seq)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = dict(params or {})
    t0 = time.perf_counter()
    n = 0
    if task == "detect":
        det = pursuit.Detector(method, post=post, **params)
        for number, frame in pursuit.Sequence(frames_dir(seq)):
            pursuit.write_cdnet_result(out, number, det.apply(frame), shadows=shadows)
            n += 1
        outputs = ["bin%06d.png"]
    elif task == "track":
        init = pursuit.read_otb(seq / "groundtruth_rect.txt")[0]
        tracker = pursuit.Tracker(method, **params)
        boxes = []
        for i, (_, frame) in enumerate(pursuit.Sequence(frames_dir(seq))):
            if i == 0:
                boxes.append(tracker.init(frame, tuple(float(v) for v in init)))
            else:
                boxes.append(tracker.update(frame)[0])
            n += 1
        pursuit.write_otb(out / "boxes.txt", boxes)
        outputs = ["boxes.txt"]
    elif task == "mot":
        dets = pursuit.read_mot(seq / "det" / "det.txt")
        frames = pursuit.Sequence(frames_dir(seq)).frames
        if frames is None:
            frames = int(dets[:, 0].max()) if len(dets) else 0
        mt = pursuit.MultiTracker(method, **params)
        rows = []
        for f in range(1, frames + 1):
            d = dets[(dets[:, 0] == f) & (dets[:, 4] > 0) & (dets[:, 5] > 0)][:, 2:7]
            for tid, b, score, _ in mt.update(d):
                rows.append((f, tid, *b, score))
            n += 1
        pursuit.write_mot(out / "tracks.txt", np.array(rows, dtype=np.float64).reshape(-1, 7))
        outputs = ["tracks.txt"]
    else:
        raise ValueError(f"task `{task}`: expected one of {', '.join(TASKS)}")
    return {"frames": n, "seconds": time.perf_counter() - t0, "outputs": outputs}


def read_manifest(out: PathLike) -> Optional[dict]:
    """The manifest of ``out`` (``pursuit batch``'s format), or None when
    there is none yet; a file in another format raises ``ValueError``."""
    p = pathlib.Path(out) / MANIFEST
    if not p.exists():
        return None
    with open(p, encoding="utf-8") as f:
        m = json.load(f)
    if not isinstance(m, dict) or m.get("pursuit_batch") != MANIFEST_VERSION:
        raise ValueError(
            f'{p}: not a batch manifest (no "pursuit_batch": {MANIFEST_VERSION}); '
            "remove it or use another output folder"
        )
    return m


def _entries(m: dict) -> dict:
    return {s["name"]: s for s in m.get("sequences", [])}


def run_sequences(
    sequences: Union[PathLike, Iterable[PathLike]],
    out: PathLike,
    task: str = "detect",
    method: str = "mog2",
    params: Optional[dict] = None,
    post: Any = True,
    shadows: bool = False,
    workers: Optional[int] = None,
    threads_per_task: Optional[int] = 1,
    resume: bool = True,
) -> dict:
    """Processes every sequence as one Ray task (``ray.init`` must have been
    called) and returns the manifest, with this run's ``"run"`` summary
    (``done``, ``skipped``, ``failed``, ``frames``, ``seconds``, ``fps``,
    ``workers``; not written to the file).

    ``sequences`` is a root folder (found as :func:`discover` finds them,
    the manifest's ``"input"`` the root) or a list of sequence folders
    (named by their path below their common parent, which is the
    ``"input"``). Sequences start longest first (frames x pixels), at most
    ``workers`` tasks in flight (default: as many as the cluster has CPUs).
    With ``resume``, sequences the manifest marks ``done`` whose folder
    exists are skipped; a manifest of another command or input is an error
    (use another ``out``, or ``resume=False`` to run every sequence again).
    A sequence that fails is marked ``failed`` with its error, the others
    go on, and the run then raises ``pursuit.Error`` naming the failures."""
    import ray

    cmd = command_of(task, method, params, post, shadows)
    out = pathlib.Path(out)
    if isinstance(sequences, (str, os.PathLike)):
        root = pathlib.Path(sequences)
        if not root.is_dir():
            raise ValueError(f"input folder {root} does not exist or is not a folder")
        found = discover(root, skip=out if out.exists() else None)
        input_abs = root.resolve()
    else:
        paths = [pathlib.Path(s).resolve() for s in sequences]
        if not paths:
            raise ValueError("no sequences given")
        if len(paths) == 1:
            input_abs = paths[0]
            found = [(paths[0].name, paths[0])]
        else:
            input_abs = pathlib.Path(os.path.commonpath(paths))
            found = sorted(((p.relative_to(input_abs).as_posix(), p) for p in paths))
    names = [n for n, _ in found]
    if len(set(names)) != len(names):
        raise ValueError(f"sequence names must be unique: {names}")
    if not found:
        raise ValueError(f"no sequences in {sequences}")
    input_s = str(input_abs)
    previous = read_manifest(out) if out.exists() else None
    if previous is not None and resume and (
        previous.get("command") != cmd or previous.get("input") != input_s
    ):
        raise ValueError(
            f"{out} holds a batch of `{' '.join(previous.get('command', []))}` over "
            f"{previous.get('input')}, not `{' '.join(cmd)}` over {input_s} (other options): "
            "use another output folder or resume=False"
        )
    if previous is None and out.is_dir() and any(out.iterdir()):
        raise ValueError(f"{out} is not empty and has no {MANIFEST}: use a new or empty folder")
    out.mkdir(parents=True, exist_ok=True)
    staging = out / STAGING
    if staging.exists():
        shutil.rmtree(staging)
    for p in out.glob(f".{MANIFEST}.tmp-*"):
        p.unlink(missing_ok=True)

    old = _entries(previous) if previous is not None else {}
    state: dict = {}
    todo = []
    def probe(path):
        # Frame count and size when the sequence opens (else it fails in its task).
        try:
            src = pursuit.Sequence(frames_dir(path))
            return src.frames, src.size
        except (OSError, ValueError):
            return None, (0, 0)

    for name, path in found:
        frames, size = probe(path)
        e = old.get(name)
        if resume and e is not None and e.get("status") == "done" and (out / name).is_dir():
            state[name] = {"name": name, "frames": frames, "status": "done"}
        else:
            state[name] = {"name": name, "frames": frames, "status": "pending"}
            todo.append((name, path, (frames or 1) * size[0] * size[1]))
    # Sequences of an earlier run no longer found keep their record.
    for name, e in old.items():
        state.setdefault(name, e)

    def save():
        _write_json_atomic(out / MANIFEST, {
            "command": cmd,
            "input": input_s,
            "pursuit_batch": MANIFEST_VERSION,
            "sequences": [state[k] for k in sorted(state)],
        })

    save()
    # Longest first, as pursuit batch: the last task to finish is a short one.
    todo.sort(key=lambda t: (-t[2], t[0]))
    if workers is None:
        workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
    remote = ray.remote(num_cpus=1)(process_sequence)
    staging.mkdir()
    t0 = time.perf_counter()
    pending: dict = {}
    queue = list(enumerate(todo))
    frames_run = 0
    failed = []
    while queue or pending:
        while queue and len(pending) < workers:
            i, (name, path, _) = queue.pop(0)
            stage = staging / f"{i:04}"
            ref = remote.remote(str(path), str(stage), task, method, params, post, shadows,
                                threads_per_task)
            pending[ref] = (name, stage)
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            name, stage = pending.pop(ref)
            try:
                result = ray.get(ref)
            except Exception as e:  # the task's error, recorded like batch's
                cause = getattr(e, "cause", None) or e
                msg = str(cause).strip().splitlines()[-1] if str(cause).strip() else repr(cause)
                state[name] = {"name": name, "frames": state[name]["frames"],
                               "status": "failed", "error": msg}
                failed.append((name, msg))
                shutil.rmtree(stage, ignore_errors=True)
            else:
                dest = out / name
                if dest.exists():
                    shutil.rmtree(dest)
                dest.parent.mkdir(parents=True, exist_ok=True)
                os.replace(stage, dest)
                state[name] = {"name": name, "frames": state[name]["frames"], "status": "done"}
                frames_run += result["frames"]
            save()
    secs = time.perf_counter() - t0
    shutil.rmtree(staging, ignore_errors=True)
    manifest = {
        "command": cmd,
        "input": input_s,
        "pursuit_batch": MANIFEST_VERSION,
        "sequences": [state[k] for k in sorted(state)],
    }
    if failed:
        raise pursuit.Error(
            f"{len(failed)} of {len(found)} sequences failed (see {out / MANIFEST}); "
            f"first: {failed[0][0]}: {failed[0][1]}"
        )
    manifest["run"] = {
        "done": [n for n, _, _ in todo],
        "skipped": [n for n, _ in found if n not in {t[0] for t in todo}],
        "failed": [n for n, _ in failed],
        "frames": frames_run,
        "seconds": secs,
        "fps": frames_run / secs if secs > 0 else 0.0,
        "workers": workers,
    }
    return manifest
