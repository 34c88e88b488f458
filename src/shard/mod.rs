//! Corridor jobs beyond one machine: a plan of tiles along the trajectory (`plan`), one task's
//! tiles colorized by index (`run_shard`, for Slurm arrays and Kubernetes Indexed Jobs), and the
//! merge into the single-process result, byte for byte (`merge`).

pub mod assign;
pub mod fingerprint;
pub mod merge;
pub mod plan_estimate;
pub mod plan_file;
pub mod plan_make;
pub mod plan_tiles;
pub mod run_shard;
pub mod status;
pub mod tile_views;

pub use merge::{merge_plan, MergeSummary};
pub use plan_estimate::{estimate_plan, PaperPlan};
pub use plan_file::{LoadedPlan, Plan, Tile};
pub use plan_make::{make_plan, PlanOptions};
pub use run_shard::{run_shard, run_shard_with_views, ShardSummary};
pub use status::{plan_status, PlanStatus};
