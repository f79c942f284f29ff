#!/usr/bin/env python3
"""OpenCV side of `cargo xtask compare` for sparse flow (issue 9).

Reads a JSON job from --job: accuracy pairs (gray PNGs and point files, one
`x y` per line) and timing cases; runs cv2.calcOpticalFlowPyrLK with the
given parameters; prints JSON: tracked points per pair and the fastest time
per timing case (with pyramid building: the images are passed; without:
estimated, since the Python binding cannot take prebuilt pyramids, as that
time minus the same call with the first point only: both calls build the
same pyramids and derivatives, so the difference is the tracking of the
other points. The former estimate, the time minus
cv2.buildOpticalFlowPyramid of both frames, is kept as
"without_pyr_build": that call returns the levels as new Python arrays
and often costs more than the pair call's own building, which made
"without" near zero or negative for 100 points).
"""
import argparse
import json
import time

import cv2
import numpy as np


def load_points(path):
    pts = np.loadtxt(path, dtype=np.float32, ndmin=2)
    return pts.reshape(-1, 1, 2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--job", required=True)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--runs", type=int, default=10)
    a = ap.parse_args()
    if a.threads > 0:
        cv2.setNumThreads(a.threads)
    job = json.load(open(a.job))
    p = job["params"]
    win = (p["win_size"], p["win_size"])
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, p["max_iter"], p["epsilon"])
    kw = dict(winSize=win, maxLevel=p["max_level"], criteria=crit,
              minEigThreshold=p["min_eig_threshold"])
    out = {"opencv": cv2.__version__, "accuracy": {}, "timing": {}}
    for pair in job.get("pairs", []):
        f0 = cv2.imread(pair["f0"], cv2.IMREAD_GRAYSCALE)
        f1 = cv2.imread(pair["f1"], cv2.IMREAD_GRAYSCALE)
        pts = load_points(pair["points"])
        nxt, st, err = cv2.calcOpticalFlowPyrLK(f0, f1, pts, None, **kw)
        out["accuracy"][pair["name"]] = [
            [float(q[0][0]), float(q[0][1]), int(s[0])] for q, s in zip(nxt, st)
        ]
    for case in job.get("timing", []):
        f0 = cv2.imread(case["f0"], cv2.IMREAD_GRAYSCALE)
        f1 = cv2.imread(case["f1"], cv2.IMREAD_GRAYSCALE)
        pts = load_points(case["points"])

        def with_pyr():
            cv2.calcOpticalFlowPyrLK(f0, f1, pts, None, **kw)

        # The Python binding takes images only (no prebuilt pyramids), so
        # the time without pyramid building is estimated: the pair call
        # minus the same call with one point (identical pyramid and
        # derivative work, one point's tracking).
        one = pts[:1].copy()

        def pair_one():
            cv2.calcOpticalFlowPyrLK(f0, f1, one, None, **kw)

        def build():
            cv2.buildOpticalFlowPyramid(f0, win, p["max_level"], withDerivatives=True)
            cv2.buildOpticalFlowPyramid(f1, win, p["max_level"], withDerivatives=False)

        # The three are timed in turn, run by run, so that a load change on
        # the shared machine affects each alike.
        cases = (("with_pyr", with_pyr), ("pair_one", pair_one), ("build", build))
        for _, f in cases:
            for _ in range(2):
                f()
        res = {name: float("inf") for name, _ in cases}
        for _ in range(a.runs):
            for name, f in cases:
                t = time.perf_counter()
                f()
                res[name] = min(res[name], time.perf_counter() - t)
        res["without_pyr"] = max(res["with_pyr"] - res["pair_one"], 0.0)
        res["without_pyr_build"] = max(res["with_pyr"] - res["build"], 0.0)
        out["timing"][case["name"]] = res
    print(json.dumps(out))


if __name__ == "__main__":
    main()
