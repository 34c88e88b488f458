//! `georay status`: which tiles of a plan are done (valid marker) and which pending, with the
//! predicted cost beside the measured one.

use serde::Serialize;

use super::plan_file::LoadedPlan;
use super::run_shard::valid_marker;

/// One tile's state.
#[derive(Debug, Clone, Serialize)]
pub struct TileStatus {
    pub tile: u32,
    pub task: usize,
    pub done: bool,
    pub points: u64,
    pub images: u64,
    pub predicted_cpu_s: f64,
    /// Measured wall seconds of the tile (done tiles only).
    pub measured_s: Option<f64>,
    pub peak_rss_mib: Option<f64>,
}

/// A plan's progress.
#[derive(Debug, Clone, Serialize)]
pub struct PlanStatus {
    pub tiles: Vec<TileStatus>,
    pub done: usize,
    pub pending: usize,
    /// Tasks with every tile done.
    pub tasks_done: usize,
    pub tasks: usize,
    pub predicted_cpu_s_done: f64,
    pub measured_s_done: f64,
}

/// The state of every tile of `plan`.
pub fn plan_status(plan: &LoadedPlan) -> PlanStatus {
    let task_of = |id: u32| plan.plan.tasks.iter().position(|t| t.contains(&id)).unwrap_or(0);
    let tiles: Vec<TileStatus> = plan
        .plan
        .tiles
        .iter()
        .map(|t| {
            let done = valid_marker(plan, t.id);
            TileStatus {
                tile: t.id,
                task: task_of(t.id),
                done: done.is_some(),
                points: t.cost.points,
                images: t.cost.images,
                predicted_cpu_s: t.cost.predicted_cpu_s,
                measured_s: done.as_ref().map(|d| d.elapsed_s),
                peak_rss_mib: done.as_ref().map(|d| d.peak_rss_mib),
            }
        })
        .collect();
    let done = tiles.iter().filter(|t| t.done).count();
    let tasks_done = plan
        .plan
        .tasks
        .iter()
        .filter(|ids| ids.iter().all(|&id| tiles.get(id as usize).is_some_and(|t| t.done)))
        .count();
    PlanStatus {
        done,
        pending: tiles.len() - done,
        tasks_done,
        tasks: plan.plan.tasks.len(),
        predicted_cpu_s_done: tiles.iter().filter(|t| t.done).map(|t| t.predicted_cpu_s).sum(),
        measured_s_done: tiles.iter().filter_map(|t| t.measured_s).sum(),
        tiles,
    }
}
