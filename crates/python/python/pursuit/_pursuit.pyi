"""Type stubs of the compiled module ``pursuit._pursuit`` (re-exported by ``pursuit``).

Frames: uint8 (H, W) gray or (H, W, 3) RGB. Boxes: 0-based (x, y, w, h).
"""

import os
import pathlib
from typing import Any, Iterator, Literal, Optional, Sequence as _Seq, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
FLOW_UNKNOWN: float

_Path = Union[str, os.PathLike[str]]
_Frame = npt.NDArray[np.uint8]
_Box = Tuple[float, float, float, float]
_Param = Union[bool, int, float, str, None]
_ArrayLike = Any

class Error(ValueError):
    """An error reported by the Pursuit library; the message is the library's."""

class Detector:
    """A motion detector (background subtractor) from the detection registry.

    ``Detector("mog2", history=500)`` builds what ``pursuit detect --method
    mog2 --set history=500`` builds. Without ``post`` the masks are raw (as
    OpenCV's ``apply``); ``post=True`` or a dict adds the command's
    post-processing.
    """

    def __init__(
        self, name: str, *, post: Union[None, bool, dict[str, _Param]] = None, **params: _Param
    ) -> None: ...
    def apply(self, frame: _Frame) -> npt.NDArray[np.uint8]:
        """Feeds the next frame; returns its (H, W) mask: 0, 255, 127 shadow."""
    def background(self) -> Optional[npt.NDArray[np.uint8]]:
        """The background image (the frames' shape), or None."""
    def getBackgroundImage(self) -> Optional[npt.NDArray[np.uint8]]:
        """OpenCV's name for :meth:`background`."""
    def reset(self) -> None:
        """Forgets everything: the next frame starts a new sequence."""
    @property
    def name(self) -> str: ...

class DenseFlow:
    """A dense optical-flow method (horn-schunck, lucas-kanade, farneback, tvl1)."""

    def __init__(self, method: str = "tvl1", **params: _Param) -> None: ...
    def calc(
        self, prev: _Frame, next: _Frame, flow: Optional[npt.NDArray[np.float32]] = None
    ) -> npt.NDArray[np.float32]:
        """Flow from prev to next, float32 (H, W, 2); ``flow`` is an initial estimate."""
    @property
    def name(self) -> str: ...

def flow(
    prev: _Frame, next: _Frame, method: str = "tvl1", **params: _Param
) -> npt.NDArray[np.float32]:
    """Dense optical flow from prev to next: float32 (H, W, 2) of (dx, dy)."""

class Tracker:
    """A single-object appearance tracker (meanshift, camshift, template, mosse, kcf, staple)."""

    def __init__(self, name: str = "staple", **params: _Param) -> None: ...
    def init(self, frame: _Frame, box: _Box) -> _Box:
        """Starts on ``box`` in ``frame``; returns the box used (clipped to the frame)."""
    def update(
        self, frame: _Frame
    ) -> Tuple[_Box, float, Literal["tracking", "uncertain", "lost"]]:
        """Tracks into the next frame: (box, confidence, state)."""
    @property
    def name(self) -> str: ...

class KalmanFilter:
    """Linear Kalman filter with OpenCV's constructor and attribute names (float64)."""

    statePost: npt.NDArray[np.float64]
    errorCovPost: npt.NDArray[np.float64]
    transitionMatrix: npt.NDArray[np.float64]
    measurementMatrix: npt.NDArray[np.float64]
    controlMatrix: npt.NDArray[np.float64]
    processNoiseCov: npt.NDArray[np.float64]
    measurementNoiseCov: npt.NDArray[np.float64]
    innovation: npt.NDArray[np.float64]
    innovationCov: npt.NDArray[np.float64]
    gain: npt.NDArray[np.float64]

    def __init__(self, dynam_params: int, measure_params: int, control_params: int = 0) -> None: ...
    def predict(self, control: Optional[_ArrayLike] = None) -> npt.NDArray[np.float64]:
        """Time update; returns the predicted state (N, 1)."""
    def correct(self, measurement: _ArrayLike) -> npt.NDArray[np.float64]:
        """Measurement update; returns the corrected state (N, 1)."""
    @property
    def dims(self) -> Tuple[int, int, int]: ...
    @property
    def mahalanobis(self) -> float: ...
    @property
    def log_likelihood(self) -> float: ...

class MultiTracker:
    """Multi-target tracking of per-frame detections (pursuit, sort, bytetrack, ocsort)."""

    def __init__(self, name: str = "pursuit", **params: _Param) -> None: ...
    def update(
        self, detections: _ArrayLike
    ) -> list[Tuple[int, _Box, float, Literal["tentative", "confirmed", "coasting"]]]:
        """One frame's detections (K, 5) x,y,w,h,score or (K, 4); returns its tracks."""
    @property
    def frame(self) -> int: ...
    @property
    def name(self) -> str: ...
    def __len__(self) -> int: ...

class Sequence:
    """A frame sequence (folder, printf pattern, .y4m, video), frames RGB (H, W, 3)."""

    def __init__(self, path: _Path) -> None: ...
    @property
    def size(self) -> Tuple[int, int]:
        """(width, height)."""
    @property
    def frames(self) -> Optional[int]: ...
    def read(self) -> Tuple[bool, Optional[_Frame]]:
        """OpenCV's VideoCapture.read(): (True, frame) or (False, None)."""
    def read_with_meta(self) -> Optional[Tuple[int, str, _Frame]]: ...
    def __iter__(self) -> Iterator[Tuple[int, _Frame]]: ...
    def __next__(self) -> Tuple[int, _Frame]: ...

def detector_methods() -> list[dict[str, Any]]: ...
def flow_methods() -> list[dict[str, Any]]: ...
def tracker_methods() -> list[dict[str, Any]]: ...
def multitracker_methods() -> dict[str, list[Tuple[str, str]]]: ...
def read_image(path: _Path, gray: bool = False) -> _Frame: ...
def write_png(path: _Path, image: _Frame) -> None: ...
def read_flo(path: _Path) -> npt.NDArray[np.float32]: ...
def write_flo(path: _Path, flow: npt.NDArray[np.float32]) -> None: ...
def read_kitti_flow(path: _Path) -> npt.NDArray[np.float32]: ...
def write_kitti_flow(path: _Path, flow: npt.NDArray[np.float32]) -> None: ...
def read_mot(path: _Path) -> npt.NDArray[np.float64]:
    """(K, 7) frame, id, x, y, w, h, conf; boxes 0-based."""
def write_mot(
    path: _Path, records: _ArrayLike, layout: Literal["results", "gt"] = "results"
) -> None: ...
def read_otb(path: _Path) -> npt.NDArray[np.float32]:
    """(K, 4) x, y, w, h; 0-based."""
def write_otb(path: _Path, boxes: _ArrayLike) -> None: ...
def write_cdnet_result(
    dir: _Path, number: int, mask: npt.NDArray[np.uint8], shadows: bool = False
) -> pathlib.Path:
    """Writes ``dir/bin%06d.png`` for frame ``number``; returns its path."""
def read_object_ids(path: _Path) -> npt.NDArray[np.uint16]:
    """Object-id mask (palette index or gray value; 0 = background), (H, W)."""
def write_object_ids(path: _Path, ids: npt.NDArray[Any], palette: bool = False) -> None:
    """Gray id PNG (8 or 16 bit), or a DAVIS palette PNG with ``palette=True``."""

# Sparse optical flow (pursuit points)

OPTFLOW_USE_INITIAL_FLOW: int
OPTFLOW_LK_GET_MIN_EIGENVALS: int

_Points = npt.NDArray[np.float32]
_LkResult = Tuple[_Points, npt.NDArray[np.uint8], npt.NDArray[np.float32]]

def lk(
    prev: _Frame,
    next: _Frame,
    points: _ArrayLike,
    guesses: Optional[_ArrayLike] = None,
    *,
    win_size: int = 21,
    max_level: int = 3,
    max_iter: int = 30,
    epsilon: float = 0.01,
    min_eig_threshold: float = 1e-4,
    min_eigenvals: bool = False,
) -> _LkResult:
    """Pyramidal Lucas-Kanade: (next_points like points' shape (N, 2) or (N, 1, 2),
    status (N, 1) uint8, err (N, 1) float32)."""

def calcOpticalFlowPyrLK(
    prevImg: _Frame,
    nextImg: _Frame,
    prevPts: _ArrayLike,
    nextPts: Optional[_ArrayLike] = None,
    winSize: Tuple[int, int] = (21, 21),
    maxLevel: int = 3,
    criteria: Optional[Tuple[int, int, float]] = None,
    flags: int = 0,
    minEigThreshold: float = 1e-4,
) -> _LkResult:
    """OpenCV's cv2.calcOpticalFlowPyrLK (square odd window; RGB frames converted to gray)."""

class PointTracker:
    """The KLT tracklet tracker of ``pursuit points``:
    ``PointTracker(max_corners=500, fb_threshold=0.5)`` is ``--max-corners 500
    --set fb_threshold=0.5``."""

    def __init__(self, max_corners: int = 500, **params: _Param) -> None: ...
    def push(
        self, frame: _Frame
    ) -> Tuple[
        npt.NDArray[np.uint64], _Points, npt.NDArray[np.uint8], npt.NDArray[np.float32]
    ]:
        """The frame's rows (ids, points (N, 2), status, errors), as the command's CSV."""
    def alive(self) -> list[dict[str, Any]]: ...
    def drain_finished(self) -> list[dict[str, Any]]: ...
    def kills(self) -> dict[str, int]: ...
    @property
    def frames(self) -> int: ...

def point_tracker_params() -> list[Tuple[str, str, str]]: ...

# Motion form (pursuit flow analyze)

def analyze_flow(
    flow: npt.NDArray[np.float32],
    mask: Optional[npt.NDArray[np.uint8]] = None,
    *,
    min_motion: float = 0.05,
    min_magnitude: float = 0.05,
) -> dict[str, Any]:
    """The ``pursuit flow analyze --json`` report (class, divergence, curl,
    deformation, mean, foe, time_to_contact, pixels) plus ``affine``."""

def analyze_flow_regions(
    flow: npt.NDArray[np.float32],
    labels: npt.NDArray[np.uint8],
    *,
    min_motion: float = 0.05,
    min_magnitude: float = 0.05,
) -> list[Tuple[int, dict[str, Any]]]: ...

# Recognize-track (pursuit recognize-track)

class RecognizeTrack:
    """``RecognizeTrack("best", model=None, seed=0)`` is ``pursuit recognize-track
    --variant best [--model FILE] [--seed N]``."""

    def __init__(
        self,
        variant: str = "best",
        *,
        model: Optional[_Path] = None,
        model_text: Optional[str] = None,
        seed: int = 0,
    ) -> None: ...
    def init(
        self, frame: _Frame, mask: npt.NDArray[Any], save_model: Optional[_Path] = None
    ) -> npt.NDArray[np.uint16]:
        """Starts from the first frame's id mask (trains without a model); the first id image."""
    def init_auto(self, frame: _Frame, min_area: int = 100) -> npt.NDArray[np.uint16]:
        """Starts from static recognition (``--auto``; needs a model)."""
    def step(self, frame: _Frame) -> npt.NDArray[np.uint16]:
        """The next frame's object-id image (H, W)."""
    def figure18(self, frame: _Frame) -> _Frame:
        """The figure-18 colouring of the current labels (``--viz``)."""
    @property
    def ids(self) -> list[int]: ...
    @property
    def variant(self) -> str: ...

def train_model(
    frames: _Seq[_Frame],
    masks: _Seq[npt.NDArray[Any]],
    *,
    features: str = "size+mean+variance",
    hidden: int = 180,
    seed: int = 0,
) -> Tuple[str, dict[str, Any]]:
    """The ``recognize-track train --model`` file's text and a training report."""

def recognize_track_variants() -> list[str]: ...
