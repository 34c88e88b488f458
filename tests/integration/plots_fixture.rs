//! One small plot trial shared by the plots tests: 3 dates x 2 platforms of a 20 m field (6 plots),
//! written once per test process by the simulator (exact truth beside it).

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use georay::sim::plots_series::{generate_plot_series, SeriesSummary};
use georay::sim::{SceneKind, SimConfig};

/// Days after planting of the shared trial; the sampling happens before the second date.
pub const DAYS: [f64; 3] = [16.0, 30.0, 44.0];

pub struct Series {
    pub base: SimConfig,
    pub summary: SeriesSummary,
    pub dir: PathBuf,
}

pub fn base_config() -> SimConfig {
    SimConfig {
        scene: SceneKind::Plots,
        length_m: 20.0,
        image_size_px: [320, 200],
        kitti_sequence: false,
        ..SimConfig::default()
    }
}

/// The shared trial (generated on first use; kept for the process's life).
pub fn series() -> &'static Series {
    static SERIES: OnceLock<Series> = OnceLock::new();
    SERIES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let base = base_config();
        let summary = generate_plot_series(&base, &DAYS, &dir.join("trial"), &mut |_| {}).unwrap();
        Series { base, summary, dir }
    })
}

/// The project files of the shared trial.
pub fn projects() -> Vec<PathBuf> {
    series().summary.datasets.iter().map(|d| d.project.clone()).collect()
}

/// Runs `georay plots` on the shared trial's projects with `args`; returns (status code, stdout, stderr).
pub fn run_plots(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("plots")
        .args(projects())
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::var("XDG_RUNTIME_DIR").unwrap_or_else(|_| "/tmp".into()))
        .output()
        .unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), text(&out.stdout), text(&out.stderr))
}

/// Truth plant height of a plot on a date (ISO), from the simulator's truth/plant_rows.csv
/// (None: no plants stand, the plot was sampled).
pub fn truth_height_m(date: &str, plot_id: &str) -> Option<f64> {
    static ROWS: OnceLock<Vec<(String, String, f64)>> = OnceLock::new();
    let rows = ROWS.get_or_init(|| {
        let text = std::fs::read_to_string(series().dir.join("trial/truth/plant_rows.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[0].to_string(), f[2].to_string(), f[8].parse::<f64>().unwrap())
            })
            .collect()
    });
    rows.iter().filter(|r| r.0 == date && r.1 == plot_id).map(|r| r.2).reduce(f64::max)
}
