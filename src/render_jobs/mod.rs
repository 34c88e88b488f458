//! Batch rendering for render farms: a job file of views (top-view tiles, perspective views every N
//! m, fly-through frames, image overlays) rendered on one device, resumable and split into shards.

pub mod job_file;
pub mod run;
pub mod views;

pub use job_file::{RenderJob, ViewSpec};
pub use run::{render_views, run_render_job, RenderSummary};
