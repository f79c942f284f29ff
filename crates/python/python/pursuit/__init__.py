"""Pursuit: classical motion analysis and tracking (Rust) on numpy arrays.

Detectors, dense and sparse optical flow (LK, KLT tracklets), the
motion-form report, single-object trackers, recognize-track, the Kalman filter,
multi-target tracking and the benchmark formats of the Pursuit crates,
built from the same registries as the ``pursuit`` command, so a method name
and its ``key=value`` parameters mean the same thing here and there::

    import pursuit
    det = pursuit.Detector("mog2", history=500)
    mask = det.apply(frame)                 # uint8 (H, W): 0, 127 shadow, 255
    uv = pursuit.flow(a, b, method="tvl1")  # float32 (H, W, 2)
    t = pursuit.Tracker("kcf")
    t.init(frame0, (x, y, w, h))
    box, confidence, state = t.update(frame1)
    nxt, status, err = pursuit.calcOpticalFlowPyrLK(a, b, points, None)
    rt = pursuit.RecognizeTrack("best")     # pursuit recognize-track
    ids0 = rt.init(frame0, first_mask)
    ids1 = rt.step(frame1)                  # uint16 (H, W) object ids

Conventions: frames are uint8 (H, W) gray or (H, W, 3) **RGB** (OpenCV
reads BGR: convert with ``frame[..., ::-1]``), borrowed without a copy when
C-contiguous; boxes are 0-based ``(x, y, w, h)``; the GIL is released while
the library works; library errors raise :class:`pursuit.Error` (a
``ValueError``) with the library's message, I/O errors ``OSError``.
``pursuit.ray`` maps sequences to Ray tasks (needs ``ray``).
"""

from ._pursuit import (  # noqa: F401
    FLOW_UNKNOWN,
    OPTFLOW_LK_GET_MIN_EIGENVALS,
    OPTFLOW_USE_INITIAL_FLOW,
    DenseFlow,
    Detector,
    Error,
    KalmanFilter,
    MultiTracker,
    PointTracker,
    RecognizeTrack,
    Sequence,
    Tracker,
    __version__,
    analyze_flow,
    analyze_flow_regions,
    calcOpticalFlowPyrLK,
    detector_methods,
    flow,
    flow_methods,
    lk,
    multitracker_methods,
    point_tracker_params,
    read_flo,
    read_image,
    read_kitti_flow,
    read_mot,
    read_object_ids,
    read_otb,
    recognize_track_variants,
    tracker_methods,
    train_model,
    write_cdnet_result,
    write_flo,
    write_kitti_flow,
    write_mot,
    write_object_ids,
    write_otb,
    write_png,
)

__all__ = [
    "FLOW_UNKNOWN",
    "OPTFLOW_LK_GET_MIN_EIGENVALS",
    "OPTFLOW_USE_INITIAL_FLOW",
    "DenseFlow",
    "Detector",
    "Error",
    "KalmanFilter",
    "MultiTracker",
    "PointTracker",
    "RecognizeTrack",
    "Sequence",
    "Tracker",
    "__version__",
    "analyze_flow",
    "analyze_flow_regions",
    "calcOpticalFlowPyrLK",
    "detector_methods",
    "flow",
    "flow_methods",
    "lk",
    "multitracker_methods",
    "point_tracker_params",
    "read_flo",
    "read_image",
    "read_kitti_flow",
    "read_mot",
    "read_object_ids",
    "read_otb",
    "recognize_track_variants",
    "tracker_methods",
    "train_model",
    "write_cdnet_result",
    "write_flo",
    "write_kitti_flow",
    "write_mot",
    "write_object_ids",
    "write_otb",
    "write_png",
]
