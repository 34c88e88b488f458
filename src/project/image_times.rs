//! Camera timestamp lists: one `image name, time_s` per line (comma or whitespace), `#` comments.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use crate::trajectory::text::{data_lines, line_error, read_text};
use crate::{Error, Result};

/// Image names listed in messages before "and N more".
const NAMES_SHOWN: usize = 5;

/// Extensions counted as the camera folder's images.
const IMAGE_EXTENSIONS: [&str; 6] = ["png", "jpg", "jpeg", "tif", "tiff", "exr"];

/// One image and its capture time in the camera's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageTime {
    /// Image file name, relative to the camera's image folder.
    pub image: String,
    /// Capture time, seconds (camera clock; add the camera's clock offset for trajectory time).
    pub time_s: f64,
}

/// Read a timestamp list; names must be non-empty and unique, times finite and unique, and the
/// list not empty (each an error naming the file and the line).
pub fn read_image_times(path: &Path) -> Result<Vec<ImageTime>> {
    let text = read_text(path)?;
    let mut out = Vec::new();
    let (mut name_lines, mut time_lines) = (HashMap::new(), HashMap::new());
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
        if let Some(first) = name_lines.insert(image.to_string(), i) {
            return Err(line_error(path, i, format!("image '{image}' is listed twice (line {} too)", first + 1)));
        }
        if let Some((first, other)) = time_lines.insert(time_s.to_bits(), (i, image.to_string())) {
            return Err(line_error(
                path,
                i,
                format!("time {time_s} of '{image}' repeats line {} ('{other}'): one stamp per image", first + 1),
            ));
        }
        out.push(ImageTime { image: image.to_string(), time_s });
    }
    if out.is_empty() {
        return Err(Error::format(path, None, "no 'image name, time_s' line: the camera has no timestamped image"));
    }
    Ok(out)
}

/// How a timestamp list agrees with its image folder.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ImageFolderCheck {
    /// Images in the folder that no stamp names (left out: they cannot be posed), sorted.
    pub unstamped: Vec<String>,
}

/// Checks `times` (read from `timestamps`) against the images in `images_dir`: a stamp naming a
/// missing image is an error listing them (a wrong folder or list); images without a stamp are
/// returned (and warned about, counted and named) because leaving them out is safe.
pub fn check_image_folder(timestamps: &Path, images_dir: &Path, times: &[ImageTime]) -> Result<ImageFolderCheck> {
    let missing: Vec<&str> =
        times.iter().map(|t| t.image.as_str()).filter(|name| !images_dir.join(name).is_file()).collect();
    if !missing.is_empty() {
        return Err(Error::format(
            timestamps,
            None,
            format!(
                "{} of {} stamps name images not in {}: {}",
                missing.len(),
                times.len(),
                images_dir.display(),
                shown(missing.iter().copied())
            ),
        ));
    }
    let listed: BTreeSet<&str> = times.iter().map(|t| t.image.as_str()).collect();
    let entries = std::fs::read_dir(images_dir).map_err(|e| Error::io(images_dir, e))?;
    let mut unstamped: Vec<String> = entries
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|name| is_image_name(name) && !listed.contains(name.as_str()))
        .collect();
    unstamped.sort();
    if !unstamped.is_empty() {
        tracing::warn!(
            "{}: {} images in {} have no stamp and are left out: {}",
            timestamps.display(),
            unstamped.len(),
            images_dir.display(),
            shown(unstamped.iter().map(String::as_str))
        );
    }
    Ok(ImageFolderCheck { unstamped })
}

fn is_image_name(name: &str) -> bool {
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    !name.starts_with('.') && ext.is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.as_str()))
}

fn shown<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    let total = names.len();
    let mut text = names.take(NAMES_SHOWN).collect::<Vec<_>>().join(", ");
    if total > NAMES_SHOWN {
        text += &format!(" and {} more", total - NAMES_SHOWN);
    }
    text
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
