//! PNG plots of a trajectory evaluation: top view, APE over time and distance, per-axis errors,
//! RPE over time and KITTI drift per segment length.

use std::path::{Path, PathBuf};

use super::chart::{LineChart, Series, GREY, PALETTE};
use super::draw::save_png;
use crate::eval::{kitti_metric, Evaluation, GravityAxis, PoseMatrix};
use crate::Result;

const WIDTH_PX: u32 = 1100;
const HEIGHT_PX: u32 = 620;

fn chart(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> LineChart {
    LineChart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        equal_aspect: false,
        width_px: WIDTH_PX,
        height_px: HEIGHT_PX,
    }
}

fn series(label: &str, color: [u8; 4], points: Vec<[f64; 2]>) -> Series {
    Series { label: label.into(), color, points }
}

fn axis_name(k: usize) -> &'static str {
    ["x", "y", "z"][k]
}

/// Path length travelled along the reference up to each pair, metres.
fn distances_m(poses: &[PoseMatrix]) -> Vec<f64> {
    let mut total = 0.0;
    let mut out = Vec::with_capacity(poses.len());
    for (i, p) in poses.iter().enumerate() {
        if i > 0 {
            total += (p.translation - poses[i - 1].translation).length();
        }
        out.push(total);
    }
    out
}

/// Write the plots of `evaluation` as `DIR/<stem>_<plot>.png`; returns the files written. The
/// KITTI drift plot is written when the reference path reaches the shortest segment (100 m).
pub fn write_eval_plots(dir: &Path, stem: &str, evaluation: &Evaluation, gravity: GravityAxis) -> Result<Vec<PathBuf>> {
    let reference = &evaluation.associated.reference;
    let aligned = &evaluation.aligned_estimate;
    let unit = evaluation.summary.ape.unit;
    let relation = format!("{:?}", evaluation.summary.ape.pose_relation).to_lowercase();
    let (time, time_label): (Vec<f64>, &str) = match &evaluation.associated.est_times_s {
        Some(t) => (t.iter().map(|v| v - t[0]).collect(), "time since the first pair, s"),
        None => ((0..reference.len()).map(|i| i as f64).collect(), "frame"),
    };
    let distance = distances_m(reference);
    let mut charts: Vec<(&str, LineChart)> = Vec::new();

    let (a, b) = gravity.horizontal();
    let top = |poses: &[PoseMatrix]| poses.iter().map(|p| [p.translation[a], p.translation[b]]).collect();
    let mut view = chart(
        &format!("Top view ({:?} alignment)", evaluation.summary.alignment.mode),
        &format!("{}, m", axis_name(a)),
        &format!("{}, m", axis_name(b)),
        vec![series("ground truth", GREY, top(reference)), series("aligned estimate", PALETTE[0], top(aligned))],
    );
    view.equal_aspect = true;
    charts.push(("trajectory", view));

    let ape = &evaluation.ape.errors;
    let over = |x: &[f64]| x.iter().zip(ape).map(|(x, e)| [*x, *e]).collect::<Vec<_>>();
    let ape_label = format!("APE ({relation}), {unit}");
    charts.push((
        "ape_time",
        chart("APE over time", time_label, &ape_label, vec![series("APE", PALETTE[1], over(&time))]),
    ));
    charts.push((
        "ape_distance",
        chart(
            "APE over distance",
            "reference distance travelled, m",
            &ape_label,
            vec![series("APE", PALETTE[1], over(&distance))],
        ),
    ));

    let axes = (0..3)
        .map(|k| {
            let pts = time.iter().zip(&evaluation.ape.position_delta_m).map(|(t, d)| [*t, d[k]]).collect();
            series(&format!("{} (est - gt)", axis_name(k)), PALETTE[k], pts)
        })
        .collect();
    charts.push(("axes", chart("Per-axis position error", time_label, "error, m", axes)));

    let rpe = &evaluation.rpe;
    let rpe_points = rpe.pairs.iter().zip(&rpe.errors).map(|(&(_, j), e)| [time[j], *e]).collect();
    let delta = evaluation.summary.rpe.delta;
    charts.push((
        "rpe",
        chart(
            &format!("RPE over time (delta {} {:?})", delta.delta, delta.unit),
            time_label,
            &format!("RPE ({relation}), {unit}"),
            vec![series("RPE", PALETTE[2], rpe_points)],
        ),
    ));

    if let Ok(metric) = kitti_metric(reference, aligned) {
        let per =
            |f: fn(&crate::eval::KittiDrift) -> f64| metric.per_length.iter().map(|d| [d.length_m, f(d)]).collect();
        charts.push((
            "kitti_drift",
            chart(
                "KITTI drift per segment length",
                "segment length, m",
                "t_err %  |  r_err deg/100 m",
                vec![
                    series("translation, %", PALETTE[0], per(|d| d.t_err_percent)),
                    series("rotation, deg/100 m", PALETTE[1], per(|d| d.r_err_deg_per_100m)),
                ],
            ),
        ));
    }

    let mut written = Vec::new();
    for (name, c) in charts {
        let path = dir.join(format!("{stem}_{name}.png"));
        save_png(&path, &c.draw()?)?;
        written.push(path);
    }
    Ok(written)
}
