//! Camera timestamp lists: one `image name, time_s` per line (comma or whitespace), `#` comments.

use std::path::Path;

use crate::trajectory::text::{data_lines, line_error, read_text};
use crate::Result;

/// One image and its capture time in the camera's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageTime {
    /// Image file name, relative to the camera's image folder.
    pub image: String,
    /// Capture time, seconds (camera clock; add the camera's clock offset for trajectory time).
    pub time_s: f64,
}

/// Read a timestamp list; names must be non-empty and times finite.
pub fn read_image_times(path: &Path) -> Result<Vec<ImageTime>> {
    let text = read_text(path)?;
    let mut out = Vec::new();
    for (i, line) in data_lines(&text) {
        let (image, time) = match line.split_once(',') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => match line.rsplit_once(char::is_whitespace) {
                Some((a, b)) => (a.trim(), b.trim()),
                None => return Err(line_error(path, i, "expected 'image name, time_s'")),
            },
        };
        let time_s: f64 = time.parse().map_err(|_| line_error(path, i, format!("time '{time}' is not a number")))?;
        if image.is_empty() || !time_s.is_finite() {
            return Err(line_error(path, i, "expected a non-empty image name and a finite time_s"));
        }
        out.push(ImageTime { image: image.to_string(), time_s });
    }
    Ok(out)
}

/// Write a timestamp list (`image,time_s`, shortest round-trip times) atomically.
pub fn write_image_times(path: &Path, times: &[ImageTime]) -> Result<()> {
    use std::fmt::Write as _;
    let mut text = String::from("# image,time_s\n");
    for t in times {
        // fmt::Write into a String cannot fail.
        let _ = writeln!(text, "{},{}", t.image, t.time_s);
    }
    crate::trajectory::text::write_atomic(path, |w| w.write_all(text.as_bytes()))
}
