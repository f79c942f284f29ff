"""OpenCV reference runs on the CDnet sequences (OpenCV 5.1.0, numpy).

Decodes each sequence with cv2 once, writes the frames as raw RGB
(/tmp/cdnet_<video>.rgb: n frames of h*w*3 bytes) so the Rust side sees the
same pixels, runs cv2's MOG2 (history 500, varThreshold 16, shadows on) and
bgsegm MOG, writes the MOG2 masks (/tmp/cdnet_<video>_mog2.u8), prints the
CDnet F-measure of both and MOG2's frames per second at 1 thread and the
default thread count.

    python3 crates/detection/scripts/cv2_cdnet.py
"""
import glob, os, sys, time
import cv2
import numpy as np

ROOT = "/work/shared/datasets/cdnet"
SEQS = ["baseline/highway", "cameraJitter/traffic"]


def f_measure(masks, gts, roi, first, last, index0):
    tp = fp = fn = 0
    for i, (m, g) in enumerate(zip(masks, gts)):
        n = index0 + i
        if n < first or n > last:
            continue
        ev = (roi > 0) & (g != 85) & (g != 170)
        pos = m == 255
        truth = g == 255
        tp += int(np.sum(ev & pos & truth))
        fp += int(np.sum(ev & pos & ~truth))
        fn += int(np.sum(ev & ~pos & truth))
    return 2 * tp / max(1, 2 * tp + fp + fn)


def main():
    print("OpenCV", cv2.__version__)
    for seq in SEQS:
        d = os.path.join(ROOT, seq)
        files = sorted(glob.glob(os.path.join(d, "input", "in*.jpg")))
        index0 = int(os.path.basename(files[0])[2:8])
        frames = [cv2.imread(f) for f in files]
        gts = [cv2.imread(os.path.join(d, "groundtruth", "gt%06d.png" % (index0 + i)), cv2.IMREAD_GRAYSCALE) for i in range(len(frames))]
        roi = cv2.imread(os.path.join(d, "ROI.bmp"), cv2.IMREAD_GRAYSCALE)
        if roi.shape != gts[0].shape:
            roi = roi[: gts[0].shape[0], : gts[0].shape[1]]
        first, last = map(int, open(os.path.join(d, "temporalROI.txt")).read().split())
        name = seq.split("/")[1]
        with open("/tmp/cdnet_%s.rgb" % name, "wb") as fh:
            for f in frames:
                fh.write(cv2.cvtColor(f, cv2.COLOR_BGR2RGB).tobytes())
        h, w = frames[0].shape[:2]
        print(f"{seq}: {len(frames)} frames {w}x{h}, first index {index0}, temporal ROI {first}..{last}")
        res = {}
        for threads in (1, cv2.getNumberOfCPUs()):
            cv2.setNumThreads(threads)
            mog2 = cv2.createBackgroundSubtractorMOG2(500, 16, True)
            t = time.perf_counter()
            masks = [mog2.apply(f) for f in frames]
            dt = time.perf_counter() - t
            print(f"  cv2 MOG2 threads={threads}: {len(frames) / dt:.1f} fps")
            res["mog2"] = masks
        with open("/tmp/cdnet_%s_mog2.u8" % name, "wb") as fh:
            for m in res["mog2"]:
                fh.write(m.tobytes())
        print("  cv2 MOG2 F = %.4f" % f_measure(res["mog2"], gts, roi, first, last, index0))
        mog = cv2.bgsegm.createBackgroundSubtractorMOG()
        masks = [mog.apply(f) for f in frames]
        print("  cv2 bgsegm MOG F = %.4f" % f_measure(masks, gts, roi, first, last, index0))


if __name__ == "__main__":
    sys.exit(main())
