//! Corners CSV plot layouts: `plot_id,x1,y1,x2,y2,x3,y3,x4,y4`, one quadrilateral plot a line,
//! corners in boundary order.

use std::path::Path;

use glam::DVec2;

use super::plot::RawPlot;
use crate::{Error, Result};

/// The header a corners CSV starts with.
pub const CORNERS_HEADER: &str = "plot_id,x1,y1,x2,y2,x3,y3,x4,y4";

/// Reads a corners CSV (header line required; blank lines and `#` comments skipped).
pub fn read_corners_csv(path: &Path) -> Result<Vec<RawPlot>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let header: String = lines.next().map(|(_, l)| l.replace(' ', "")).unwrap_or_default();
    if header.trim() != CORNERS_HEADER {
        return Err(Error::format(path, Some(0), format!("expected the header '{CORNERS_HEADER}', got '{header}'")));
    }
    let mut out = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let location = format!("line {}", n + 1);
        if fields.len() != 9 {
            return Err(Error::format(path, Some(n as u64), format!("expected 9 fields, got {}", fields.len())));
        }
        let values: Vec<f64> = fields[1..]
            .iter()
            .map(|f| f.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::format(path, Some(n as u64), format!("plot '{}': {e}", fields[0])))?;
        let ring = values.chunks(2).map(|c| DVec2::new(c[0], c[1])).collect();
        out.push(RawPlot { id: fields[0].to_string(), location, ring });
    }
    Ok(out)
}
