"""georay: fuse LiDAR point clouds, camera images and trajectories from mobile mapping systems.

numpy arrays in and out over the Rust library: cameras (`Camera.project`), trajectories
(`Trajectory.read`, `pose_at`), point files (`read_points` / `write_points`), multi-scale ICP
(`register`), colorization and QC queries on a project (`Project.open`, `colorize`,
`backproject`, `intersect`), objects from 2D detections and the LiDAR (`objects`), trajectory
evaluation (`evaluate`, evo's numbers), lanes and plots, headless rendering (`render_points`) and
the simulator (`simulate`). Heavy work releases the GIL;
`backend="cpu" | "gpu" | "auto"` as on the CLI, one device per process. Every failure of the
library raises a `georay.Error` subclass with the message the `georay` CLI prints.
"""

from ._errors import (
    ConfigError,
    DegenerateError,
    Error,
    FormatError,
    GpuError,
    InvalidInputError,
    IoError,
    NoAdapterError,
    OutputError,
    TimeOutOfRangeError,
    UnsupportedError,
)
from ._georay import (
    Camera,
    Project,
    RegistrationResult,
    Result,
    Trajectory,
    View,
    __version__,
    backproject,
    colorize,
    device_info,
    evaluate,
    intersect,
    lanes,
    objects,
    odometry,
    plots,
    read_points,
    register,
    render_points,
    simulate,
    write_points,
)

__all__ = [
    "Camera",
    "ConfigError",
    "DegenerateError",
    "Error",
    "FormatError",
    "GpuError",
    "InvalidInputError",
    "IoError",
    "NoAdapterError",
    "OutputError",
    "Project",
    "RegistrationResult",
    "Result",
    "TimeOutOfRangeError",
    "Trajectory",
    "UnsupportedError",
    "View",
    "__version__",
    "backproject",
    "colorize",
    "device_info",
    "evaluate",
    "intersect",
    "lanes",
    "objects",
    "odometry",
    "plots",
    "read_points",
    "register",
    "render_points",
    "simulate",
    "write_points",
]
