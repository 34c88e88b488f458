//! The report's SBET accuracy part: the trajectory's Applanix accuracy file (`smrmsg_*.out`, named by
//! `[trajectory] accuracy_path` or found beside the trajectory file), summarised per component
//! (median, 95th percentile, max) with a chart of the position RMS over time.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::chart::{LineChart, Series, PALETTE};
use super::draw::save_png;
use super::report_figure::Figure;
use crate::project::Project;
use crate::trajectory::smrmsg::{read_smrmsg, SmrmsgRecord};
use crate::Result;

/// Median, 95th percentile and max of one component.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    pub median: f64,
    pub p95: f64,
    pub max: f64,
}

impl Spread {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.collect();
        v.sort_by(f64::total_cmp);
        // Nearest-rank percentiles: the value at rank ceil(q n).
        let at = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Self { median: at(0.5), p95: at(0.95), max: v[v.len() - 1] }
    }
}

/// The summary of an accuracy file.
#[derive(Debug, Clone, Serialize)]
pub struct SbetAccuracy {
    pub file: PathBuf,
    pub records: usize,
    /// First and last record time (GPS seconds of the week), seconds.
    pub time_span_s: [f64; 2],
    pub north_rms_m: Spread,
    pub east_rms_m: Spread,
    pub down_rms_m: Spread,
    /// sqrt(north^2 + east^2) per record.
    pub horizontal_rms_m: Spread,
    pub roll_rms_arcmin: Spread,
    pub pitch_rms_arcmin: Spread,
    pub heading_rms_arcmin: Spread,
    pub figure: Figure,
}

/// The accuracy file of `project`: `[trajectory] accuracy_path`, else the first (by name)
/// `smrmsg*.out` beside the trajectory file.
pub fn accuracy_file(project: &Project) -> Option<PathBuf> {
    if let Some(p) = &project.trajectory.accuracy_path {
        return Some(p.clone());
    }
    let dir = project.trajectory.path.parent()?;
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().to_lowercase()).unwrap_or_default();
            p.is_file() && name.starts_with("smrmsg") && name.ends_with(".out")
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// The accuracy summary of `project` with its chart in `out/figures/<stem>_accuracy.png`, or None
/// when the project has no accuracy file. A file that is there but unreadable is an error.
pub fn sbet_accuracy(project: &Project, out: &Path, stem: &str) -> Result<Option<SbetAccuracy>> {
    let Some(path) = accuracy_file(project) else { return Ok(None) };
    let records = read_smrmsg(&path)?;
    let spread = |f: fn(&SmrmsgRecord) -> f64| Spread::of(records.iter().map(f));
    let t0 = records[0].time_s;
    let horizontal = spread(|r| r.position_rms_m.x.hypot(r.position_rms_m.y));
    let down = spread(|r| r.position_rms_m.z);
    let series = |label: &str, k: usize, f: fn(&SmrmsgRecord) -> f64| Series {
        label: label.into(),
        color: PALETTE[k],
        points: records.iter().map(|r| [r.time_s - t0, f(r)]).collect(),
    };
    let chart = LineChart {
        title: "SBET accuracy (smrmsg): position RMS over time".into(),
        x_label: "time since the first accuracy record, s".into(),
        y_label: "RMS, m".into(),
        series: vec![
            series("north", 0, |r| r.position_rms_m.x),
            series("east", 1, |r| r.position_rms_m.y),
            series("down", 2, |r| r.position_rms_m.z),
        ],
        equal_aspect: false,
        width_px: 1000,
        height_px: 360,
    };
    let file = format!("figures/{stem}_accuracy.png");
    let image = chart.draw()?;
    save_png(&out.join(&file), &image)?;
    let caption = format!(
        "Position RMS of the trajectory's accuracy file ({} records over {:.1} s): horizontal median {:.3} m, p95 \
         {:.3} m, max {:.3} m; down median {:.3} m, max {:.3} m.",
        records.len(),
        records[records.len() - 1].time_s - t0,
        horizontal.median,
        horizontal.p95,
        horizontal.max,
        down.median,
        down.max
    );
    Ok(Some(SbetAccuracy {
        file: path,
        records: records.len(),
        time_span_s: [t0, records[records.len() - 1].time_s],
        north_rms_m: spread(|r| r.position_rms_m.x),
        east_rms_m: spread(|r| r.position_rms_m.y),
        down_rms_m: down,
        horizontal_rms_m: horizontal,
        roll_rms_arcmin: spread(|r| r.attitude_rms_arcmin.x),
        pitch_rms_arcmin: spread(|r| r.attitude_rms_arcmin.y),
        heading_rms_arcmin: spread(|r| r.attitude_rms_arcmin.z),
        figure: Figure::new(&file, caption, &image),
    }))
}
