//! Trajectory evaluation as evo and the KITTI devkit define it: association, alignment (origin,
//! 4-DoF, SE(3), Sim(3)), APE/ATE, RPE and the KITTI odometry metric.

mod align;
mod ape;
mod associate;
mod evaluate;
mod kitti_metric;
mod output;
mod poses;
mod relation;
mod rpe;
mod stats;

pub use align::{align, AlignMode, Alignment, GravityAxis};
pub use ape::{ape, wrap_pi, yaw_pitch_roll_rad, ApeSeries, ApeSummary, AttitudeErrors};
pub use associate::{associate, nearest_stamps, Associated, AssociationKind, AssociationOptions};
pub use evaluate::{evaluate, EvalOptions, EvalSummary, Evaluation};
pub use kitti_metric::{
    kitti_metric, kitti_segments, KittiDrift, KittiMetric, KITTI_SEGMENT_LENGTHS_M, KITTI_STEP_FRAMES,
};
pub use output::write_aligned_estimate;
pub use poses::{read_pose_series, PoseMatrix, PoseSeries};
pub use relation::{rotation_angle_rad, PoseRelation};
pub use rpe::{rpe, rpe_pairs, DeltaUnit, RpeOptions, RpeSeries, RpeSummary};
pub use stats::{RmseMae, Stats};
