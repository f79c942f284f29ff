"""Times OpenCV's MOG2 (500, 16, shadows) and the absdiff pipeline (BGR ->
gray, absdiff with the previous gray frame, threshold at 25) like
`cargo xtask compare` and `examples/time_mog2.rs`: the first 110 frames of
CDnet highway at 320x240 and resized to 640x480 (cv2.resize, bilinear),
median per-frame wall time after 10 warm-up frames, 1 thread and the
default count; also process CPU time per frame. OpenCV 5.1.0.

    python3 crates/detection/scripts/time_mog2.py [DATA_DIR]
"""
import glob, os, sys, time
import cv2

WARMUP, FRAMES = 10, 100
data = sys.argv[1] if len(sys.argv) > 1 else "/work/shared/datasets"
files = sorted(glob.glob(os.path.join(data, "cdnet/baseline/highway/input/in*.jpg")))[: WARMUP + FRAMES]
native = [cv2.imread(f, cv2.IMREAD_COLOR) for f in files]
vga = [cv2.resize(f, (640, 480), interpolation=cv2.INTER_LINEAR) for f in native]


class AbsDiff:
    def __init__(self):
        self.prev = None

    def apply(self, f):
        g = cv2.cvtColor(f, cv2.COLOR_BGR2GRAY)
        if self.prev is None:
            self.prev = g
        d = cv2.absdiff(g, self.prev)
        self.prev = g
        return cv2.threshold(d, 24, 255, cv2.THRESH_BINARY)[1]


def per_frame(make, frames):
    sub, ts = make(), []
    for i, f in enumerate(frames):
        if i == WARMUP:
            c0 = time.process_time()
        t = time.perf_counter()
        sub.apply(f)
        if i >= WARMUP:
            ts.append(time.perf_counter() - t)
    cpu = (time.process_time() - c0) / len(ts)
    ts.sort()
    return ts[len(ts) // 2], cpu


print("| method | size | 1T fps | 1T ms CPU/frame | all fps | all ms CPU/frame |")
default_threads = cv2.getNumThreads()
for frames in (native, vga):
    h, w = frames[0].shape[:2]
    for name, make in (("mog2", lambda: cv2.createBackgroundSubtractorMOG2(500, 16, True)), ("absdiff", AbsDiff)):
        r = []
        for threads in (1, default_threads):
            cv2.setNumThreads(threads)
            r.append(per_frame(make, frames))
        print(f"| cv2 {name} | {w}x{h} | {1 / r[0][0]:.1f} | {1e3 * r[0][1]:.3f} | {1 / r[1][0]:.1f} | {1e3 * r[1][1]:.3f} |")
