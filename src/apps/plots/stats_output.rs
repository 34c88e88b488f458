//! stats.csv and stats.json: every plot of the layout, per dataset (date and platform).

use std::path::Path;

use serde::Serialize;

use super::stats::PlotStats;
use crate::io::write_bytes_atomically;
use crate::{Error, Result};

/// The statistics of one dataset.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetStats {
    pub dataset: String,
    pub date: String,
    pub platform: String,
    pub plots: Vec<PlotStats>,
}

/// The CSV header of [`write_stats_csv`].
pub const STATS_CSV_HEADER: &str = "date,platform,dataset,plot_id,points,density_per_m2,canopy_points,canopy_cover,\
ground_z_m,height_p50_m,height_p90_m,height_p95_m,height_p99_m";

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v:.4}"))
}

/// Quotes a CSV field when it needs it (RFC 4180).
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// One line per dataset and plot; empty cells where a value does not exist.
pub fn stats_csv(all: &[DatasetStats]) -> String {
    let mut out = format!("{STATS_CSV_HEADER}\n");
    for d in all {
        for s in &d.plots {
            out.push_str(&format!(
                "{},{},{},{},{},{:.3},{},{},{},{},{},{},{}\n",
                field(&d.date),
                field(&d.platform),
                field(&d.dataset),
                field(&s.plot_id),
                s.points,
                s.density_per_m2,
                s.canopy_points,
                cell(s.canopy_cover),
                cell(s.ground_z_m),
                cell(s.height_p50_m),
                cell(s.height_p90_m),
                cell(s.height_p95_m),
                cell(s.height_p99_m)
            ));
        }
    }
    out
}

/// Writes `stats.csv` and `stats.json` into `dir` (each atomically).
pub fn write_stats(dir: &Path, all: &[DatasetStats]) -> Result<()> {
    write_bytes_atomically(&dir.join("stats.csv"), stats_csv(all).as_bytes())?;
    let json = serde_json::to_string_pretty(all).map_err(|e| Error::InvalidInput(format!("stats.json: {e}")))?;
    write_bytes_atomically(&dir.join("stats.json"), json.as_bytes())
}
