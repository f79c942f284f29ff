"""Writes 200 CDnet highway frames resized to 640x480 as raw RGB to
/tmp/mog2_640.rgb and times OpenCV's MOG2 (500, 16, shadows) on them with
1 thread and the default thread count (best of 3). OpenCV 5.1.0.

    python3 crates/detection/scripts/time_mog2.py
"""
import glob, os, time
import cv2
import numpy as np

if not os.path.exists("/tmp/mog2_640.rgb"):
    files = sorted(glob.glob("/work/shared/datasets/cdnet/baseline/highway/input/in*.jpg"))[:200]
    frames = [cv2.resize(cv2.imread(f), (640, 480), interpolation=cv2.INTER_LINEAR) for f in files]
    with open("/tmp/mog2_640.rgb", "wb") as fh:
        for f in frames:
            fh.write(cv2.cvtColor(f, cv2.COLOR_BGR2RGB).tobytes())
raw = np.fromfile("/tmp/mog2_640.rgb", np.uint8).reshape(-1, 480, 640, 3)
frames = [np.ascontiguousarray(f[:, :, ::-1]) for f in raw]
for threads in (1, cv2.getNumberOfCPUs()):
    cv2.setNumThreads(threads)
    best = 1e9
    c0 = time.process_time()
    for _ in range(3):
        m = cv2.createBackgroundSubtractorMOG2(500, 16, True)
        t = time.perf_counter()
        for f in frames:
            m.apply(f)
        best = min(best, time.perf_counter() - t)
    cpu = (time.process_time() - c0) / (3 * len(frames))
    print(f"cv2 MOG2 threads={threads}: {len(frames) / best:.1f} fps wall (best of 3), {1e3 * cpu:.2f} ms CPU per frame")
