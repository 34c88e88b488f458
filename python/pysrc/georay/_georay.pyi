"""Type stubs of georay's native module (georay._georay); import `georay`, not this module."""

from os import PathLike
from pathlib import Path
from typing import Any, Dict, Iterable, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_Points = npt.ArrayLike
"""(N, 3) float64 (or float32) array; float64 C-contiguous arrays are borrowed, not copied."""
_Backend = Literal["cpu", "gpu", "auto"]
_Vec3 = Tuple[float, float, float]

class Camera:
    """A camera: model, image size, depth limits (camera frame x right, y down, z forward;
    OpenCV pixel convention: the centre of the top-left pixel is (0, 0))."""

    @staticmethod
    def pinhole(
        width: int,
        height: int,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        dist: Optional[Sequence[float]] = None,
        *,
        min_depth_m: Optional[float] = None,
        max_range_m: Optional[float] = None,
    ) -> Camera:
        """OpenCV pinhole; `dist` = k1, k2, p1, p2[, k3[, k4, k5, k6]] (cv2.projectPoints' model)."""
    @staticmethod
    def fisheye(
        width: int,
        height: int,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        dist: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        *,
        min_depth_m: Optional[float] = None,
        max_range_m: Optional[float] = None,
    ) -> Camera:
        """OpenCV fisheye (Kannala-Brandt k1..k4), as cv2.fisheye.projectPoints."""
    @staticmethod
    def equirectangular(
        width: int, height: int, *, min_depth_m: Optional[float] = None, max_range_m: Optional[float] = None
    ) -> Camera:
        """A 360-degree equirectangular panorama."""
    @property
    def model(self) -> Literal["pinhole", "fisheye", "equirectangular"]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def min_depth_m(self) -> float: ...
    @property
    def max_range_m(self) -> float: ...
    @property
    def K(self) -> Optional[npt.NDArray[np.float64]]:
        """3x3 camera matrix (None for equirectangular)."""
    def project(
        self, points: _Points, camera_from_world: Optional[npt.ArrayLike] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """(uv (N, 2) float64, NaN where not valid; valid (N,) bool). Points in the camera frame, or
        in the world when the 4x4 `camera_from_world` is given."""
    def reject_reasons(self, points: _Points, camera_from_world: Optional[npt.ArrayLike] = None) -> List[str]:
        """Per point "" (projected) or behind_camera | outside_image | beyond_range | non_finite |
        outside_model_domain."""
    def pixel_to_ray(self, uv: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """(N, 3) unit rays in the camera frame through (N, 2) pixels (iterative undistortion)."""

class Trajectory:
    """Time-indexed world_from_body poses; lerp + slerp; a time outside the span raises
    TimeOutOfRangeError."""

    def __init__(self, times_s: npt.ArrayLike, positions_m: _Points, quaternions_xyzw: npt.ArrayLike) -> None: ...
    @staticmethod
    def read(
        path: _Path, format: Optional[Literal["sbet", "tum", "kitti", "euroc", "csv"]] = None, times: Optional[_Path] = None
    ) -> Trajectory:
        """Reads any supported trajectory file (format detected when None)."""
    def pose_at(self, times: Union[float, npt.ArrayLike]) -> npt.NDArray[np.float64]:
        """(N, 4, 4) world_from_body matrices ((4, 4) for a scalar time)."""
    def matrices(self) -> npt.NDArray[np.float64]:
        """Every pose as (N, 4, 4)."""
    @property
    def times_s(self) -> npt.NDArray[np.float64]: ...
    @property
    def positions_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def quaternions_xyzw(self) -> npt.NDArray[np.float64]: ...
    @property
    def span_s(self) -> Optional[Tuple[float, float]]: ...
    @property
    def format(self) -> Optional[str]: ...
    def __len__(self) -> int: ...

class Project:
    """A project TOML with its trajectory and image catalogue."""

    @staticmethod
    def open(path: _Path) -> Project: ...
    @property
    def path(self) -> Path: ...
    @property
    def trajectory(self) -> Trajectory: ...
    @property
    def lidar_files(self) -> List[Path]: ...
    @property
    def cameras(self) -> Dict[str, Camera]: ...

class RegistrationResult:
    """The outcome of `register`."""

    @property
    def target_from_source(self) -> npt.NDArray[np.float64]:
        """4x4 float64: maps source points into the target frame."""
    @property
    def fitness(self) -> float: ...
    @property
    def inlier_rmse(self) -> float:
        """Metres."""
    @property
    def converged(self) -> bool: ...
    @property
    def degenerate(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def correspondences(self) -> int: ...
    @property
    def backend(self) -> Literal["cpu", "gpu"]: ...
    def as_dict(self) -> Dict[str, Any]: ...

class Result:
    """A result record: `r.key`, `r["key"]`, `r.as_dict()` (the CLI's --json keys)."""

    def __getattr__(self, name: str) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __contains__(self, key: str) -> bool: ...
    def keys(self) -> List[str]: ...
    def as_dict(self) -> Dict[str, Any]: ...

class View:
    """Where render_points looks from (float64 coordinates in the points' frame)."""

    @staticmethod
    def look_at(
        width: int,
        height: int,
        eye: _Vec3,
        target: _Vec3,
        *,
        up: _Vec3 = (0.0, 0.0, 1.0),
        fov_deg: float = 55.0,
        point_size_px: float = 2.0,
        background: Tuple[int, int, int] = (18, 20, 26),
        eye_dome: bool = True,
    ) -> View: ...
    @staticmethod
    def top(
        width: int,
        height: int,
        center: _Vec3,
        metres_per_px: float,
        *,
        point_size_px: float = 2.0,
        background: Tuple[int, int, int] = (18, 20, 26),
        eye_dome: bool = True,
    ) -> View: ...

def device_info(backend: _Backend = "auto") -> Dict[str, Any]:
    """What `backend` resolves to: {"backend", "adapter", "is_cpu_adapter"}."""

def read_points(path: _Path) -> Dict[str, npt.NDArray[Any]]:
    """xyz (N, 3) float64 and the file's fields: intensity, gps_time, rgb (N, 3) uint16,
    classification, return_number, number_of_returns, extra fields by name."""

def write_points(path: _Path, points: Dict[str, npt.ArrayLike]) -> None:
    """Writes LAS/LAZ, PLY or KITTI .bin by extension, atomically."""

def register(
    source_xyz: _Points,
    target_xyz: _Points,
    *,
    init: Optional[npt.ArrayLike] = None,
    method: Literal["plane", "point"] = "plane",
    voxel_m: float = 0.25,
    correspondence_per_voxel: float = 3.0,
    coarse_correspondence_per_voxel: Optional[float] = None,
    max_iterations: int = 50,
    huber_m: Optional[float] = None,
    outlier_std: float = 3.0,
    backend: _Backend = "auto",
) -> RegistrationResult:
    """Multi-scale ICP as `georay register`."""

def colorize(
    project: Project,
    input: Optional[_Path],
    output: _Path,
    *,
    policy: Literal["medoid", "nearest-distance", "nearest-time", "best-angle", "weighted"] = "medoid",
    chunk_points: Optional[int] = None,
    time_window_s: float = 4.0,
    occluder_window_s: float = 2.0,
    splat_radius_px: int = 3,
    max_incidence_deg: Optional[float] = None,
    depth_tolerance_m: Optional[float] = None,
    depth_tolerance_relative: Optional[float] = None,
    depth_test: bool = True,
    normalize_exposure: bool = False,
    solve_exposure: bool = False,
    backface_test: bool = True,
    backface_min_cos: float = 0.0,
    uncolored_rgb: Tuple[int, int, int] = (0, 0, 0),
    backend: _Backend = "auto",
) -> Dict[str, Any]:
    """Colours a LAS/LAZ from the project's images; returns the `colorize --json` summary."""

def backproject(project: Project, point: _Vec3, *, max_range_m: float = 100.0) -> List[Dict[str, Any]]:
    """Every image that sees `point`, nearest first."""

def intersect(
    project: Project,
    observations: Iterable[Union[str, Tuple[str, str, Tuple[float, float]]]],
    *,
    pixel_sigma_px: Optional[float] = None,
) -> Result:
    """Least-squares ray intersection of pixel observations ("CAMERA/IMAGE:U,V" or tuples)."""

def evaluate(
    gt: _Path,
    est: _Path,
    *,
    align: Literal["none", "origin", "4dof", "se3", "sim3"] = "none",
    n_align: Optional[int] = None,
    t_max_diff: float = 0.01,
    t_offset: float = 0.0,
    rpe_delta: float = 1.0,
    rpe_unit: Literal["frames", "m"] = "frames",
    pose_relation: Literal["trans", "rot", "full", "angle_deg", "angle_rad"] = "trans",
    kitti_metric: bool = False,
    gravity_axis: Literal["x", "y", "z"] = "z",
    ref_times: Optional[_Path] = None,
    est_times: Optional[_Path] = None,
) -> Result:
    """APE / RPE (evo's definitions), KITTI drift; the `georay eval --json` keys."""

def objects(
    project: Project,
    detections: _Path,
    out: _Path,
    *,
    names: Optional[_Path] = None,
    coco_annotations: Optional[_Path] = None,
    central_fraction: float = 0.5,
    tau_min_m: float = 0.5,
    tau_relative: float = 0.1,
    min_points: int = 3,
    size_correction: bool = True,
    sync_window_s: float = 0.05,
    support_window_s: float = 0.25,
    min_confidence: float = 0.0,
    min_observations: int = 2,
    frame_origin: Optional[_Vec3] = None,
    backend: _Backend = "auto",
) -> Dict[str, Any]:
    """3D objects from 2D detections and the synchronised LiDAR (`georay objects --no-views`):
    the `--json` summary plus "map", the merged objects."""

def lanes(
    project: _Path,
    out: _Path,
    *,
    lidar: Optional[str] = None,
    narrow_ft: float = 11.0,
    chunk_points: int = 1048576,
    max_range_m: float = 30.0,
    marking_threshold: float = 2.0,
) -> Dict[str, Any]:
    """Lane markings, widths and ROIs (`georay lanes extract`): {"summary", "rois"}."""

def plots(
    projects: Sequence[_Path],
    layout: _Path,
    *,
    layout_epsg: Optional[int] = None,
    layout_frame: Optional[Literal["wgs84", "mapping"]] = None,
    canopy_min_height_m: float = 0.05,
    ground_cell_m: float = 1.0,
    out: Optional[_Path] = None,
) -> List[Dict[str, Any]]:
    """Per-plot statistics of every dataset (`georay plots`' stats.json)."""

def render_points(
    xyz: _Points, colors: Optional[npt.ArrayLike] = None, view: Optional[View] = None
) -> npt.NDArray[np.uint8]:
    """(H, W, 3) uint8 picture of the points (headless; needs a wgpu adapter, lavapipe will do)."""

def simulate(
    out: _Path,
    *,
    scene: Literal["corridor", "plots", "lanes"] = "corridor",
    length_m: float = 120.0,
    seed: int = 1,
    lidar_noise_m: float = 0.0,
    boresight_error_deg: float = 0.0,
    exposure_sigma: float = 0.0,
) -> Dict[str, Any]:
    """A synthetic dataset with exact truth (`georay sim`); the defaults are the demo corridor's."""

def odometry(
    input: _Path,
    out: _Path,
    *,
    imu: Optional[_Path] = None,
    lidar_only: bool = False,
    deskew: bool = True,
    voxel_m: float = 0.5,
    map_voxel_m: float = 1.0,
    min_range_m: float = 2.0,
    max_range_m: float = 100.0,
    output_voxel_m: float = 0.2,
    scans: Optional[int] = None,
) -> Tuple[Result, Trajectory]:
    """LiDAR(-inertial) odometry of a KITTI-style sequence (`georay odometry`): writes its outputs
    into `out`; returns the summary and one lidar0_from_lidar pose per scan."""
