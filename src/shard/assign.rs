//! The cost model of a tile and the balanced assignment of tiles to tasks (longest first onto the
//! least loaded task: within 4/3 of the optimum makespan, Graham 1969).

use super::plan_file::Cost;

/// CPU seconds per point read and decoded (LAZ ~5 M points/s on 2 cores: 0.4 core-us a point).
pub const CPU_S_PER_POINT_READ: f64 = 0.4e-6;
/// CPU seconds per image pixel decoded and uploaded (PNG ~150 Mpx/s: ~13 core-ns a pixel).
pub const CPU_S_PER_PIXEL: f64 = 13e-9;
/// CPU seconds per coloured point over the depth maps and visibility tests of its images
/// (rayon CPU twins; measured on the simulated corridor, docs/scale_out.md).
pub const CPU_S_PER_POINT_COLORED: f64 = 6e-6;

/// Predicted CPU seconds of a tile with these counts.
pub fn predicted_cpu_s(points: u64, points_read: u64, pixels: u64) -> f64 {
    points_read as f64 * CPU_S_PER_POINT_READ
        + pixels as f64 * CPU_S_PER_PIXEL
        + points as f64 * CPU_S_PER_POINT_COLORED
}

/// Tile ids per task: tiles in decreasing predicted cost (ties: lower id) each onto the task with
/// the least load so far (ties: lower index); each task's list ascending. `tasks` must be >= 1.
pub fn balance(costs: &[Cost], tasks: usize) -> Vec<Vec<u32>> {
    let tasks = tasks.max(1);
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].predicted_cpu_s.total_cmp(&costs[a].predicted_cpu_s).then(a.cmp(&b)));
    let mut load = vec![0.0f64; tasks];
    let mut out = vec![Vec::new(); tasks];
    for k in order {
        let mut best = 0;
        for (i, l) in load.iter().enumerate() {
            if *l < load[best] {
                best = i;
            }
        }
        load[best] += costs[k].predicted_cpu_s;
        out[best].push(k as u32);
    }
    for list in &mut out {
        list.sort_unstable();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cost(s: f64) -> Cost {
        Cost { predicted_cpu_s: s, ..Cost::default() }
    }

    #[test]
    fn every_tile_once_and_loads_within_graham_bound() {
        let costs: Vec<Cost> = [7.0, 3.0, 5.0, 1.0, 8.0, 2.0, 6.0, 4.0].iter().map(|&s| cost(s)).collect();
        let tasks = balance(&costs, 3);
        let mut all: Vec<u32> = tasks.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..8).collect::<Vec<u32>>());
        let loads: Vec<f64> =
            tasks.iter().map(|t| t.iter().map(|&k| costs[k as usize].predicted_cpu_s).sum()).collect();
        // Total 36 over 3 tasks: the optimum makespan is 12; LPT stays within 4/3 of it.
        let makespan = loads.iter().copied().fold(0.0, f64::max);
        assert!(makespan <= 12.0 * 4.0 / 3.0, "{loads:?}");
        assert_eq!(balance(&costs, 8).iter().filter(|t| t.len() == 1).count(), 8);
    }
}
