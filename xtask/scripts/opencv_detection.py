#!/usr/bin/env python3
"""OpenCV side of the motion-detection part of `cargo xtask compare`.

Two modes, each printing one JSON object on stdout:

  accuracy --data DIR [--dump OUT] [--threads N]
      For every ChangeDetection.net video DIR/cdnet/<category>/<video>
      (discovered, not listed here), decodes all frames in order with
      cv2.imread and runs OpenCV's MOG2 (history 500, varThreshold 16,
      detectShadows on), KNN, bgsegm MOG, bgsegm GSOC, bgsegm CNT and bgsegm
      GMG (all with OpenCV's defaults otherwise), each raw and followed by
      cv2.medianBlur(mask, 5). Scores with the CDnet rules: only frames inside
      temporalROI.txt that have a ground-truth file and pixels inside ROI.bmp;
      ground truth 0 (static) and 50 (shadow) negative, 85 (outside ROI) and
      170 (unknown) ignored, 255 positive; a result pixel is positive iff 255
      (MOG2/KNN shadows, 127, count as background).
      {"opencv": version, "videos": [{sequence, frames, width, height,
        index0, first, last}], "rows": [{method, post, sequence, tp, fp, fn,
        tn, recall, precision, f, pwc}]}
      With --dump OUT, also writes each video's decoded frames as raw RGB
      (OUT/<category>_<video>.rgb: frames of height*width*3 bytes, in order)
      so the Rust side can run on the identical pixels. --threads defaults to
      1: GSOC's result depends on the thread count otherwise.

  speed --data DIR --threads N [--frames F] [--warmup W] [--sequence S]
      Times MOG2, KNN and an absdiff pipeline (BGR->gray, absdiff with the
      previous gray frame, threshold at 25) per frame, the median over F
      frames after W warm-up frames, on one CDnet video (the first
      discovered, or S) at its resolution and at 640x480 (frames resized with
      cv2.resize beforehand, outside the timing). N = 0 keeps OpenCV's default
      thread count (all cores).
      {"opencv": version, "threads": n, "sequence": s,
       "cases": {"<method>@<w>x<h>": median_seconds_per_frame}}

Mirrors xtask/src/compare/detection.rs; keep the two in step.
"""
import argparse
import glob
import json
import os
import sys
import time

import cv2
import numpy as np


def videos(data):
    """CDnet video folders under DATA/cdnet/*/*, sorted: (name, path)."""
    out = []
    for d in sorted(glob.glob(os.path.join(data, "cdnet", "*", "*"))):
        if os.path.isdir(os.path.join(d, "input")) and os.path.isfile(os.path.join(d, "temporalROI.txt")):
            rel = os.path.relpath(d, os.path.join(data, "cdnet")).replace(os.sep, "/")
            out.append((rel, d))
    return out


def frame_number(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    digits = "".join(c for c in stem if c.isdigit())
    return int(digits)


def load_video(d):
    files = sorted(glob.glob(os.path.join(d, "input", "in*.jpg")))
    if not files:
        raise SystemExit(f"{d}: no input/in*.jpg")
    frames = []
    for f in files:
        img = cv2.imread(f, cv2.IMREAD_COLOR)
        if img is None:
            raise SystemExit(f"cannot read {f}")
        frames.append(img)
    return [frame_number(f) for f in files], frames


def methods():
    bg = cv2.bgsegm
    return [
        ("mog2", lambda: cv2.createBackgroundSubtractorMOG2(500, 16, True)),
        ("knn", lambda: cv2.createBackgroundSubtractorKNN()),
        ("mog", lambda: bg.createBackgroundSubtractorMOG()),
        ("gsoc", lambda: bg.createBackgroundSubtractorGSOC()),
        ("cnt", lambda: bg.createBackgroundSubtractorCNT()),
        ("gmg", lambda: bg.createBackgroundSubtractorGMG()),
    ]


def confusion(mask, gt, roi):
    ev = (roi > 0) & (gt != 85) & (gt != 170)
    pos = mask == 255
    truth = gt == 255
    tp = int(np.count_nonzero(ev & pos & truth))
    fp = int(np.count_nonzero(ev & pos & ~truth))
    fn = int(np.count_nonzero(ev & ~pos & truth))
    tn = int(np.count_nonzero(ev & ~pos & ~truth))
    return np.array([tp, fp, fn, tn], dtype=np.int64)


def row(method, post, seq, c):
    tp, fp, fn, tn = (int(v) for v in c)
    ratio = lambda a, b: a / b if b else 0.0
    return {
        "method": method, "post": post, "sequence": seq,
        "tp": tp, "fp": fp, "fn": fn, "tn": tn,
        "recall": ratio(tp, tp + fn), "precision": ratio(tp, tp + fp),
        "f": ratio(2 * tp, 2 * tp + fp + fn), "pwc": 100.0 * ratio(fn + fp, tp + fp + fn + tn),
    }


def accuracy(a):
    # GSOC's random sampling is split over threads, so its masks change with
    # the thread count (highway F 0.966 with one thread, 0.968..0.970 with
    # two); one thread by default makes the scores reproducible.
    if a.threads > 0:
        cv2.setNumThreads(a.threads)
    out_videos, rows = [], []
    for seq, d in videos(a.data):
        numbers, frames = load_video(d)
        h, w = frames[0].shape[:2]
        first, last = map(int, open(os.path.join(d, "temporalROI.txt")).read().split())
        roi = cv2.imread(os.path.join(d, "ROI.bmp"), cv2.IMREAD_GRAYSCALE)
        if roi is None:
            roi = np.full((h, w), 255, np.uint8)
        roi = roi[:h, :w]  # CDnet's traffic ROI.bmp is wider than its frames
        gts = {}
        for n in numbers:
            p = os.path.join(d, "groundtruth", "gt%06d.png" % n)
            if first <= n <= last and os.path.isfile(p):
                gts[n] = cv2.imread(p, cv2.IMREAD_GRAYSCALE)
        out_videos.append({"sequence": seq, "frames": len(frames), "width": w, "height": h,
                           "index0": numbers[0], "first": first, "last": last, "scored": len(gts)})
        if a.dump:
            name = seq.replace("/", "_")
            with open(os.path.join(a.dump, name + ".rgb"), "wb") as fh:
                for f in frames:
                    fh.write(cv2.cvtColor(f, cv2.COLOR_BGR2RGB).tobytes())
        for name, make in methods():
            sub = make()
            raw = np.zeros(4, np.int64)
            med = np.zeros(4, np.int64)
            for n, f in zip(numbers, frames):
                m = sub.apply(f)
                if n in gts:
                    raw += confusion(m, gts[n], roi)
                    med += confusion(cv2.medianBlur(m, 5), gts[n], roi)
            rows.append(row(name, "raw", seq, raw))
            rows.append(row(name, "median5", seq, med))
            print(f"{seq} {name}: F {rows[-2]['f']:.3f} / median5 {rows[-1]['f']:.3f}", file=sys.stderr)
    print(json.dumps({"opencv": cv2.__version__, "videos": out_videos, "rows": rows}))


class AbsDiff:
    """BGR -> gray, |gray - previous gray|, threshold at 25 (mask 0 / 255)."""

    def __init__(self):
        self.prev = None

    def apply(self, f):
        g = cv2.cvtColor(f, cv2.COLOR_BGR2GRAY)
        if self.prev is None:
            self.prev = g
        d = cv2.absdiff(g, self.prev)
        self.prev = g
        return cv2.threshold(d, 24, 255, cv2.THRESH_BINARY)[1]  # >= 25 moves


def per_frame(make, frames, warmup, count):
    sub = make()
    ts = []
    for i in range(warmup + count):
        f = frames[i % len(frames)]
        t = time.perf_counter()
        sub.apply(f)
        dt = time.perf_counter() - t
        if i >= warmup:
            ts.append(dt)
    ts.sort()
    return ts[len(ts) // 2]


def speed(a):
    if a.threads > 0:
        cv2.setNumThreads(a.threads)
    vids = videos(a.data)
    if not vids:
        raise SystemExit(f"no CDnet videos under {a.data}/cdnet")
    if a.sequence:
        vids = [v for v in vids if v[0] == a.sequence]
        if not vids:
            raise SystemExit(f"no CDnet video {a.sequence} under {a.data}/cdnet")
    seq, d = vids[0]
    files = sorted(glob.glob(os.path.join(d, "input", "in*.jpg")))[: a.warmup + a.frames]
    native = [cv2.imread(f, cv2.IMREAD_COLOR) for f in files]
    h, w = native[0].shape[:2]
    sizes = [((w, h), native), ((640, 480), [cv2.resize(f, (640, 480), interpolation=cv2.INTER_LINEAR) for f in native])]
    cases = {}
    makers = [
        ("mog2", lambda: cv2.createBackgroundSubtractorMOG2(500, 16, True)),
        ("knn", lambda: cv2.createBackgroundSubtractorKNN()),
        ("absdiff", AbsDiff),
    ]
    for (sw, sh), frames in sizes:
        for name, make in makers:
            cases[f"{name}@{sw}x{sh}"] = per_frame(make, frames, a.warmup, a.frames)
    print(json.dumps({"opencv": cv2.__version__, "threads": cv2.getNumThreads(), "sequence": seq, "cases": cases}))


def main():
    ap = argparse.ArgumentParser()
    sp = ap.add_subparsers(dest="mode", required=True)
    acc = sp.add_parser("accuracy")
    acc.add_argument("--data", required=True)
    acc.add_argument("--dump", help="write the decoded frames here as raw RGB")
    acc.add_argument("--threads", type=int, default=1, help="0 = OpenCV default; 1 makes GSOC deterministic")
    spd = sp.add_parser("speed")
    spd.add_argument("--data", required=True)
    spd.add_argument("--threads", type=int, default=0, help="0 = OpenCV default (all cores)")
    spd.add_argument("--frames", type=int, default=150)
    spd.add_argument("--warmup", type=int, default=20)
    spd.add_argument("--sequence")
    a = ap.parse_args()
    if a.mode == "accuracy":
        accuracy(a)
    else:
        speed(a)


if __name__ == "__main__":
    main()
