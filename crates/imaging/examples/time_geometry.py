"""cv2 counterpart of time_geometry.rs (same 640x480 input and maps).

python3 crates/imaging/examples/time_geometry.py
"""
import time

import cv2
import numpy as np

W, H = 640, 480
s = 1
vals = np.empty(W * H, dtype=np.uint32)
# Same xorshift as the Rust example.
for i in range(W * H):
    s ^= (s << 13) & 0xFFFFFFFF
    s ^= s >> 17
    s ^= (s << 5) & 0xFFFFFFFF
    vals[i] = s >> 28
ys, xs = np.mgrid[0:H, 0:W]
src = (((xs * 3 + ys * 5) // 4 + vals.reshape(H, W)) & 0xFF).astype(np.uint8)
srcf = src.astype(np.float32)
a, sc = np.deg2rad(5.0), 0.93
cx, cy = W / 2, H / 2
mx = (sc * (np.cos(a) * (xs - cx) - np.sin(a) * (ys - cy)) + cx).astype(np.float32)
my = (sc * (np.sin(a) * (xs - cx) + np.cos(a) * (ys - cy)) + cy).astype(np.float32)
M = cv2.getRotationMatrix2D((cx, cy), np.rad2deg(a), 1 / sc)


def median_us(f, reps=200):
    f()
    t = []
    for _ in range(reps):
        s0 = time.perf_counter()
        f()
        t.append((time.perf_counter() - s0) * 1e6)
    return min(t)  # least disturbed run on a shared machine


def pyramid():
    p = srcf
    for _ in range(3):
        p = cv2.pyrDown(p)


ops = [
    ("pyr_down_u8", lambda: cv2.pyrDown(src)),
    ("pyr_down_f32", lambda: cv2.pyrDown(srcf)),
    ("pyr_up_u8", lambda: cv2.pyrUp(src)),
    ("remap_linear_u8", lambda: cv2.remap(src, mx, my, cv2.INTER_LINEAR)),
    ("warp_affine_linear_u8", lambda: cv2.warpAffine(src, M, (W, H), flags=cv2.INTER_LINEAR)),
    ("resize_linear_u8", lambda: cv2.resize(src, (W * 2 // 3, H * 2 // 3), interpolation=cv2.INTER_LINEAR)),
    ("integral_sum_sq_u8", lambda: cv2.integral2(src)),
    ("pyramid4_f32", pyramid),
]
for label, n in [("1thread", 1), ("all", -1)]:
    cv2.setNumThreads(n)
    for name, f in ops:
        print(f"{label:8} {name:24} {median_us(f):9.1f} us")
