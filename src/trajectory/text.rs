//! Shared plumbing of the text readers and all writers: number parsing with line numbers, time
//! checks and atomic writes.

use std::io::Write;
use std::path::Path;

use crate::{Error, Result};

/// Read a whole text file, naming it on failure; bytes that are not UTF-8 are a format error
/// naming the line and byte offset (an I/O error would blame the disk for a binary file).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line_index = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
        line_error(path, line_index, format!("byte {at} is not UTF-8 text (expected a text file, not binary)"))
    })
}

/// A format error at a zero-based line index; the message names the one-based line number.
pub(crate) fn line_error(path: &Path, line_index: usize, message: impl std::fmt::Display) -> Error {
    Error::format(path, Some(line_index as u64), format!("line {}: {message}", line_index + 1))
}

/// Data lines of a text file: (zero-based line index, trimmed line), skipping blank lines and lines
/// starting with `#`.
pub(crate) fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().map(|(i, l)| (i, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

/// Parse exactly `expected` finite numbers separated by whitespace and/or commas.
pub(crate) fn parse_numbers(
    path: &Path,
    line_index: usize,
    line: &str,
    expected: usize,
    what: &str,
) -> Result<Vec<f64>> {
    let fields: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == ',').filter(|f| !f.is_empty()).collect();
    if fields.len() != expected {
        return Err(line_error(
            path,
            line_index,
            format!("expected {expected} numbers ({what}), found {}", fields.len()),
        ));
    }
    fields
        .iter()
        .enumerate()
        .map(|(column, field)| {
            let value: f64 = field.parse().map_err(|_| {
                line_error(path, line_index, format!("column {}: '{field}' is not a number ({what})", column + 1))
            })?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(line_error(path, line_index, format!("column {}: '{field}' is not finite ({what})", column + 1)))
            }
        })
        .collect()
}

/// [`parse_numbers`] into a fixed-size array, without allocating (the TUM and KITTI readers parse
/// millions of lines); the same checks and messages.
pub(crate) fn parse_array<const N: usize>(path: &Path, line_index: usize, line: &str, what: &str) -> Result<[f64; N]> {
    let mut out = [0.0; N];
    let mut count = 0;
    for field in line.split(|c: char| c.is_whitespace() || c == ',').filter(|f| !f.is_empty()) {
        if count < N {
            out[count] = match field.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                _ => return parse_numbers(path, line_index, line, N, what).map(|_| out),
            };
        }
        count += 1;
    }
    if count != N {
        return parse_numbers(path, line_index, line, N, what).map(|_| out);
    }
    Ok(out)
}

/// Error when `time_s` at `record` does not come strictly after `previous_s`.
pub(crate) fn check_increasing(
    path: &Path,
    record: u64,
    place: &str,
    previous_s: Option<f64>,
    time_s: f64,
) -> Result<()> {
    match previous_s {
        Some(previous) if time_s <= previous => Err(Error::format(
            path,
            Some(record),
            format!("{place}: time {time_s} s is not after the previous {previous} s (times must increase)"),
        )),
        _ => Ok(()),
    }
}

/// Error for a file with no poses.
pub(crate) fn empty_error(path: &Path, what: &str) -> Error {
    Error::format(path, None, format!("no poses: expected at least one {what}"))
}

/// Write `path` atomically: the content goes to a temporary file in the same folder, which is
/// renamed over `path` only once complete, so a failure leaves no partial output.
pub(crate) fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    crate::io::write_atomically(path, |out| write(out).map_err(|e| Error::io(path, e)))
}
