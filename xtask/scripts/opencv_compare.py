#!/usr/bin/env python3
"""OpenCV side of `cargo xtask compare`.

Reads the same input files the Rust side wrote, runs each named case with
cv2 (OpenCV version printed), and prints one JSON object:
{"opencv": version, "threads": n, "cases": {name: fastest_seconds}}.
Cases mirror xtask/src/compare/cases.rs; keep the two lists in step.

Usage: opencv_compare.py --dir DIR --threads N --runs R case [case ...]
       opencv_compare.py --dir DIR --dump OUT case [case ...]
With --dump, each case runs once and its outputs are written raw (C order,
native little-endian) to OUT/<case>.<i>.bin, for the agreement checks.
"""
import argparse
import json
import time

import cv2
import numpy as np


def load(d, name, flags=cv2.IMREAD_UNCHANGED):
    img = cv2.imread(f"{d}/{name}", flags)
    if img is None:
        raise SystemExit(f"cannot read {d}/{name}")
    return img


def cases(d):
    gray = load(d, "gray.png", cv2.IMREAD_GRAYSCALE)
    h, w = gray.shape
    mask = load(d, "mask.png", cv2.IMREAD_GRAYSCALE)
    mx = np.fromfile(f"{d}/map_x.f32", dtype=np.float32).reshape(h, w)
    my = np.fromfile(f"{d}/map_y.f32", dtype=np.float32).reshape(h, w)
    k3 = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))
    with open(f"{d}/warps.json") as f:
        warps = json.load(f)
    affine = np.array(warps["affine"], dtype=np.float64)
    homography = np.array(warps["homography"], dtype=np.float64)
    return {
        "gaussian_5x5": lambda: cv2.GaussianBlur(gray, (5, 5), 1.1),
        "gaussian_9x9": lambda: cv2.GaussianBlur(gray, (9, 9), 2.0),
        "sobel_dx": lambda: cv2.Sobel(gray, cv2.CV_16S, 1, 0, ksize=3),
        "pyr_down": lambda: cv2.pyrDown(gray),
        "median_3x3": lambda: cv2.medianBlur(gray, 3),
        "median_5x5": lambda: cv2.medianBlur(gray, 5),
        "box_5x5": lambda: cv2.blur(gray, (5, 5)),
        "erode_3x3": lambda: cv2.erode(mask, k3),
        "dilate_3x3": lambda: cv2.dilate(mask, k3),
        "components_8": lambda: cv2.connectedComponentsWithStats(mask, connectivity=8),
        "remap_bilinear": lambda: cv2.remap(gray, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE),
        "warp_affine_bilinear": lambda: cv2.warpAffine(
            gray, affine, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0
        ),
        "warp_perspective_bilinear": lambda: cv2.warpPerspective(
            gray, homography, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0
        ),
        "resize_bilinear_half": lambda: cv2.resize(gray, (w // 2, h // 2), interpolation=cv2.INTER_LINEAR),
        "resize_bilinear_up": lambda: cv2.resize(gray, (w * 3 // 2, h * 3 // 2), interpolation=cv2.INTER_LINEAR),
        "integral": lambda: cv2.integral(gray),
        "integral_sq": lambda: cv2.integral2(gray, sdepth=cv2.CV_32S, sqdepth=cv2.CV_64F),
        "good_features": lambda: cv2.goodFeaturesToTrack(gray, 500, 0.01, 10),
        "canny": lambda: cv2.Canny(gray, 50, 150),
        "felzenszwalb": (lambda bgr, seg: (lambda: seg.processImage(bgr)))(
            load(d, "rgb.png", cv2.IMREAD_COLOR),
            cv2.ximgproc.segmentation.createGraphSegmentation(sigma=0.8, k=500, min_size=20),
        ),
        "rgb_to_gray": (lambda rgb: (lambda: cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)))(
            cv2.cvtColor(load(d, "rgb.png", cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        ),
    }


def fastest_time(f, runs, min_time):
    """Fastest of at least `runs` runs after 3 warm-ups, running on until
    `min_time` seconds have passed (as xtask's `fastest_time_over`)."""
    for _ in range(3):
        f()
    best = float("inf")
    n = 0
    start = time.perf_counter()
    while n < runs or time.perf_counter() - start < min_time:
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
        n += 1
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir")
    ap.add_argument("--gftt", help="print cv2.goodFeaturesToTrack(gray, 500, 0.01, 10) of this image as JSON")
    ap.add_argument("--threads", type=int, default=0, help="0 = OpenCV default (all cores)")
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--min-time", type=float, default=0.0, help="seconds each case runs at least")
    ap.add_argument("--dump", help="write each case's outputs to this folder instead of timing")
    ap.add_argument("names", nargs="*")
    a = ap.parse_args()
    if a.gftt:
        gray = cv2.imread(a.gftt, cv2.IMREAD_GRAYSCALE)
        pts = cv2.goodFeaturesToTrack(gray, 500, 0.01, 10)
        print(json.dumps([[float(p[0][0]), float(p[0][1])] for p in pts]))
        return
    if a.threads > 0:
        cv2.setNumThreads(a.threads)
    table = cases(a.dir)
    names = a.names or list(table)
    if a.dump:
        for n in names:
            r = table[n]()
            for i, arr in enumerate(r if isinstance(r, tuple) else (r,)):
                np.ascontiguousarray(arr).tofile(f"{a.dump}/{n}.{i}.bin")
        return
    out = {}
    for n in names:
        if n in table:
            out[n] = fastest_time(table[n], a.runs, a.min_time)
    print(json.dumps({"opencv": cv2.__version__, "threads": cv2.getNumThreads(), "cases": out}))


if __name__ == "__main__":
    main()
