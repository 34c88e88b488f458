//! Check-point files for QC on real data: surveyed 3D points and, per point, the pixels a person
//! measured in named images, as JSON or CSV (README "Check-point files" documents both).
//!
//! JSON: `{"check_points": [{"name", "point_in_world": [x, y, z], "observations": [{"camera",
//! "image", "pixel": [u, v]}]}]}` (a bare array of the same points is accepted too). CSV: a header
//! `name,x_m,y_m,z_m,camera,image,u_px,v_px`, one row per observation; a point's rows repeat its
//! coordinates; a row with empty camera, image, u and v is a point with no observation. Pixels use
//! the OpenCV convention (the centre of the top-left pixel is (0, 0)).

use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::qc::CheckPoint;
use crate::{Error, Result};

/// The CSV header the reader expects (first non-comment line).
pub const CSV_HEADER: &str = "name,x_m,y_m,z_m,camera,image,u_px,v_px";

/// A pixel measured in one image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredPixel {
    /// Camera name (as in the project).
    pub camera: String,
    /// Image file name (as in the camera's timestamp file).
    pub image: String,
    /// Measured pixel, OpenCV convention.
    pub pixel: DVec2,
    /// CSV line of the measurement (1-based); None for JSON.
    #[serde(skip)]
    pub line: Option<u64>,
}

/// A surveyed point and its measured pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveyedPoint {
    /// Label for reports (unique in the file).
    pub name: String,
    /// Surveyed position, mapping frame, metres.
    pub point_in_world: DVec3,
    /// Pixels measured in images; absent in a truth-mode file.
    #[serde(default)]
    pub observations: Vec<MeasuredPixel>,
}

/// A check-point file as read.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckPointFile {
    /// Where it was read from (named in errors).
    pub path: PathBuf,
    /// Points in file order.
    pub points: Vec<SurveyedPoint>,
    /// The file gives measured pixels (an `observations` field in JSON, camera/image columns in CSV):
    /// QC on real data. Otherwise the file is 3D points only, for QC against a truth.
    pub has_observations: bool,
}

impl CheckPointFile {
    /// The points without their observations (truth mode).
    pub fn check_points(&self) -> Vec<CheckPoint> {
        self.points.iter().map(|p| CheckPoint { name: p.name.clone(), point_in_world: p.point_in_world }).collect()
    }

    /// Write as pretty JSON (the format [`read_check_point_file`] reads), atomically.
    pub fn write_json(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(&JsonFile { check_points: self.points.clone() })
            .map_err(|e| Error::InvalidInput(format!("{}: {e}", path.display())))?;
        crate::io::write_bytes_atomically(path, text.as_bytes())
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonFile {
    check_points: Vec<SurveyedPoint>,
}

/// Read a check-point file: `.csv` as CSV, anything else as JSON. Errors name the file and the
/// line; duplicate names, non-finite numbers and (CSV) a point whose rows disagree are errors.
pub fn read_check_point_file(path: &Path) -> Result<CheckPointFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let is_csv = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let file = if is_csv { parse_csv(path, &text)? } else { parse_json(path, &text)? };
    let mut names = std::collections::HashSet::new();
    for p in &file.points {
        if !names.insert(p.name.as_str()) {
            return Err(Error::format(path, None, format!("check point '{}' appears twice", p.name)));
        }
        if !p.point_in_world.is_finite() || p.observations.iter().any(|o| !o.pixel.is_finite()) {
            return Err(Error::format(path, None, format!("check point '{}' has a non-finite number", p.name)));
        }
        if let Some(o) = p.observations.iter().find(|o| o.camera.is_empty() || o.image.is_empty()) {
            return Err(Error::format(path, o.line, format!("check point '{}': empty camera or image name", p.name)));
        }
    }
    if file.points.is_empty() {
        return Err(Error::format(path, None, "no check points"));
    }
    Ok(file)
}

fn parse_json(path: &Path, text: &str) -> Result<CheckPointFile> {
    let expected = "expected {\"check_points\": [{\"name\", \"point_in_world\": [x, y, z], \"observations\": [...]}]}";
    let bad = |e: serde_json::Error| {
        Error::format(path, Some(e.line() as u64), format!("line {}: {e} ({expected})", e.line()))
    };
    let points = if text.trim_start().starts_with('[') {
        serde_json::from_str::<Vec<SurveyedPoint>>(text).map_err(bad)?
    } else {
        serde_json::from_str::<JsonFile>(text).map_err(bad)?.check_points
    };
    // Key presence decides the mode: `"observations": []` on every point is still observation mode.
    let value: serde_json::Value = serde_json::from_str(text).map_err(bad)?;
    let list = value.get("check_points").unwrap_or(&value);
    let has_observations = list.as_array().is_some_and(|a| a.iter().any(|p| p.get("observations").is_some()));
    Ok(CheckPointFile { path: path.to_path_buf(), points, has_observations })
}

fn parse_csv(path: &Path, text: &str) -> Result<CheckPointFile> {
    let mut points: Vec<SurveyedPoint> = Vec::new();
    let mut header_seen = false;
    for (index, raw) in text.lines().enumerate() {
        let line_no = index as u64 + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| Error::format(path, Some(line_no), format!("line {line_no}: {message}"));
        if !header_seen {
            let header: Vec<&str> = line.split(',').map(str::trim).collect();
            if header.join(",") != CSV_HEADER {
                return Err(bad(format!("expected the header {CSV_HEADER}")));
            }
            header_seen = true;
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [name, x, y, z, camera, image, u, v] = fields.as_slice() else {
            return Err(bad(format!("expected 8 fields ({CSV_HEADER}), got {}", fields.len())));
        };
        let number = |what: &str, s: &str| -> Result<f64> {
            s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| bad(format!("{what} '{s}' is not a number")))
        };
        if name.is_empty() {
            return Err(bad("empty point name".into()));
        }
        let point_in_world = DVec3::new(number("x_m", x)?, number("y_m", y)?, number("z_m", z)?);
        let observation = match (camera.is_empty(), image.is_empty(), u.is_empty(), v.is_empty()) {
            (true, true, true, true) => None,
            (false, false, false, false) => Some(MeasuredPixel {
                camera: (*camera).into(),
                image: (*image).into(),
                pixel: DVec2::new(number("u_px", u)?, number("v_px", v)?),
                line: Some(line_no),
            }),
            _ => return Err(bad("camera, image, u_px and v_px must be all given or all empty".into())),
        };
        match points.iter_mut().find(|p| p.name == *name) {
            Some(p) if p.point_in_world != point_in_world => {
                return Err(bad(format!(
                    "point '{name}' has coordinates {point_in_world} here but {} on an earlier line",
                    p.point_in_world
                )))
            }
            Some(p) => p.observations.extend(observation),
            None => points.push(SurveyedPoint {
                name: (*name).into(),
                point_in_world,
                observations: observation.into_iter().collect(),
            }),
        }
    }
    if !header_seen {
        return Err(Error::format(path, None, format!("empty file: expected the header {CSV_HEADER}")));
    }
    Ok(CheckPointFile { path: path.to_path_buf(), points, has_observations: true })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn csv_rows_group_into_points() {
        let text = format!(
            "# survey 2026\n{CSV_HEADER}\nA,1,2,3,cam,0001.png,10.5,20\nA,1,2,3,cam,0002.png,11,21\nB,4,5,6,,,,\n"
        );
        let (_d, path) = write("cp.csv", &text);
        let f = read_check_point_file(&path).unwrap();
        assert!(f.has_observations);
        assert_eq!(f.points.len(), 2);
        assert_eq!(f.points[0].observations.len(), 2);
        assert_eq!(f.points[0].observations[1].line, Some(4));
        assert_eq!(f.points[1].observations.len(), 0);
    }

    #[test]
    fn csv_errors_name_the_line() {
        let (_d, path) = write("cp.csv", &format!("{CSV_HEADER}\nA,1,2,3,cam,x.png,1,1\nA,1,2,9,cam,y.png,1,1\n"));
        let e = read_check_point_file(&path).unwrap_err().to_string();
        assert!(e.contains("cp.csv") && e.contains("line 3"), "{e}");
        let (_d, path) = write("cp.csv", &format!("{CSV_HEADER}\nA,1,two,3,cam,x.png,1,1\n"));
        let e = read_check_point_file(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("y_m 'two'"), "{e}");
    }

    #[test]
    fn json_mode_follows_the_observations_key() {
        let (_d, path) = write("cp.json", r#"[{"name": "a", "point_in_world": [1, 2, 3]}]"#);
        assert!(!read_check_point_file(&path).unwrap().has_observations);
        let (_d, path) = write(
            "cp.json",
            r#"{"check_points": [{"name": "a", "point_in_world": [1, 2, 3],
                "observations": [{"camera": "c", "image": "i.png", "pixel": [1, 2]}]}]}"#,
        );
        let f = read_check_point_file(&path).unwrap();
        assert!(f.has_observations && f.points[0].observations[0].pixel == DVec2::new(1.0, 2.0));
        let (_d, path) = write("cp.json", r#"{"check_points": [{"name": "a", "point": [1, 2, 3]}]}"#);
        assert!(read_check_point_file(&path).unwrap_err().to_string().contains("cp.json"));
    }
}
