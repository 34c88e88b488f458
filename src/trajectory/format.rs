//! Trajectory file formats: the format enum, detection by extension and content, and one reader entry.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::sbet::{read_sbet_trajectory, SbetOptions, SBET_RECORD_BYTES};
use super::Trajectory;
use crate::{Error, Result};

/// A trajectory file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryFormat {
    /// Applanix SBET (binary).
    Sbet,
    /// TUM RGB-D text.
    Tum,
    /// KITTI odometry poses (optionally with a times file).
    Kitti,
    /// EuRoC MAV ground-truth CSV.
    Euroc,
    /// georay's header-driven CSV.
    Csv,
}

impl TrajectoryFormat {
    /// Lower-case name as used in project files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sbet => "sbet",
            Self::Tum => "tum",
            Self::Kitti => "kitti",
            Self::Euroc => "euroc",
            Self::Csv => "csv",
        }
    }
}

/// Options of [`read_trajectory`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// SBET conversion (frame, heading convention, time base).
    pub sbet: SbetOptions,
    /// KITTI times file; None gives frame indices as seconds.
    pub kitti_times_path: Option<PathBuf>,
}

/// Read a trajectory of a known format.
pub fn read_trajectory(path: &Path, format: TrajectoryFormat, options: &ReadOptions) -> Result<Trajectory> {
    match format {
        TrajectoryFormat::Sbet => read_sbet_trajectory(path, &options.sbet),
        TrajectoryFormat::Tum => super::tum::read_tum(path),
        TrajectoryFormat::Kitti => super::kitti::read_kitti(path, options.kitti_times_path.as_deref()),
        TrajectoryFormat::Euroc => super::euroc::read_euroc(path),
        TrajectoryFormat::Csv => super::csv::read_csv(path),
    }
}

/// Guess a trajectory format from the extension and the first data line. None when it is not one.
pub fn detect_trajectory_format(path: &Path) -> Result<Option<TrajectoryFormat>> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext == "sbet" || ext == "out" && name.starts_with("sbet") {
        return Ok(Some(TrajectoryFormat::Sbet));
    }
    if ext == "tum" {
        return Ok(Some(TrajectoryFormat::Tum));
    }
    // Only the head is looked at (a 1 M-pose file need not be read twice); the length from metadata.
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut bytes = Vec::with_capacity(4096);
    std::io::Read::read_to_end(&mut std::io::Read::take(&mut file, 4096), &mut bytes)
        .map_err(|e| Error::io(path, e))?;
    let head = &bytes[..];
    let Ok(text) = std::str::from_utf8(head).or_else(|e| std::str::from_utf8(&head[..e.valid_up_to()])) else {
        return Ok(None);
    };
    if text.chars().any(|c| c.is_control() && !c.is_whitespace()) {
        // Binary: an SBET has no magic, so only a whole number of records hints at one.
        let sbet_like = file_len > 0 && file_len % SBET_RECORD_BYTES as u64 == 0;
        return Ok(sbet_like.then_some(TrajectoryFormat::Sbet));
    }
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let Some(first) = lines.next() else {
        return Ok(None);
    };
    if first.starts_with("time_s") {
        return Ok(Some(TrajectoryFormat::Csv));
    }
    if first.starts_with("#timestamp") || first.starts_with("# timestamp [ns]") {
        return Ok(Some(TrajectoryFormat::Euroc));
    }
    let data = std::iter::once(first).chain(lines).find(|l| !l.starts_with('#'));
    let Some(data) = data else { return Ok(None) };
    let commas = data.split(',').count();
    let numeric = |fields: Vec<&str>| fields.iter().all(|f| f.parse::<f64>().is_ok());
    if commas >= 8 && numeric(data.split(',').map(str::trim).collect()) {
        return Ok(Some(TrajectoryFormat::Euroc));
    }
    let fields: Vec<&str> = data.split_whitespace().collect();
    if !numeric(fields.clone()) {
        return Ok(None);
    }
    Ok(match fields.len() {
        8 => Some(TrajectoryFormat::Tum),
        12 => Some(TrajectoryFormat::Kitti),
        _ => None,
    })
}

/// Why `path` is not a recognised trajectory, naming the line that decided it: the first
/// non-text byte, the first data line and its field count, or the absence of any data line.
pub fn unrecognised_trajectory(path: &Path) -> Error {
    const EXPECTED: &str = "expected a trajectory (TUM: 8 numbers a line, KITTI: 12, EuRoC: '#timestamp' CSV, \
         georay CSV: a 'time_s,...' header), a KITTI calib or a project file";
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => return Error::io(path, e),
    };
    let text_end = std::str::from_utf8(&bytes).map_or_else(|e| e.valid_up_to(), |t| t.len());
    let control = bytes[..text_end].iter().position(|&b| b.is_ascii_control() && !b.is_ascii_whitespace());
    let bad_byte = control.or((text_end < bytes.len()).then_some(text_end));
    let line_of = |at: usize| bytes[..at].iter().filter(|&&b| b == b'\n').count();
    if let Some(at) = bad_byte {
        return super::text::line_error(path, line_of(at), format!("byte {at} is not text; {EXPECTED}"));
    }
    let text = String::from_utf8_lossy(&bytes);
    let first = super::text::data_lines(&text).next().map(|(i, line)| {
        let fields = line.split(|c: char| c.is_whitespace() || c == ',').filter(|f| !f.is_empty()).count();
        (i, line.chars().take(60).collect::<String>(), fields)
    });
    match first {
        Some((i, shown, fields)) => {
            super::text::line_error(path, i, format!("'{shown}' has {fields} fields; {EXPECTED}"))
        }
        None => Error::format(path, None, format!("no poses: no data line; {EXPECTED}")),
    }
}
