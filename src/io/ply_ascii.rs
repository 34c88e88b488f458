//! ASCII PLY vertex payloads parsed line by line into typed columns (nan and inf read as floats).

use std::path::Path;

use ply_rs_bw::ply::{ElementDef, Header, PropertyType, ScalarType};

use super::chunk::ExtraValues;
use super::ply_binary::empty_column;
use crate::{Error, Result};

/// The vertex columns (header order) of an ASCII PLY `payload` (the bytes after the header). The
/// records of elements before the vertices are skipped (one line each). Float properties accept
/// `nan`, `inf` and `-inf` (the caller skips such vertices, as for binary files); a bad token is an
/// error naming the vertex and the line.
pub(super) fn ascii_vertex_columns(
    path: &Path,
    header: &Header,
    payload: &[u8],
    header_lines: usize,
) -> Result<Vec<ExtraValues>> {
    let text = std::str::from_utf8(payload).map_err(|e| Error::format(path, None, format!("ASCII PLY: {e}")))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    for (name, el) in &header.elements {
        if name != "vertex" {
            for _ in 0..el.count {
                lines.next().ok_or_else(|| Error::format(path, None, format!("PLY element {name:?} ends early")))?;
            }
            continue;
        }
        return vertex_columns(path, el, &mut lines, header_lines);
    }
    Err(Error::format(path, None, "PLY has no 'vertex' element"))
}

fn vertex_columns<'a>(
    path: &Path,
    vertex: &ElementDef,
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    header_lines: usize,
) -> Result<Vec<ExtraValues>> {
    let mut types = Vec::with_capacity(vertex.properties.len());
    for p in vertex.properties.values() {
        match &p.data_type {
            PropertyType::Scalar(t) => types.push(t.clone()),
            PropertyType::List(..) => {
                return Err(Error::format(path, None, format!("vertex property {:?} is a list", p.name)))
            }
        }
    }
    let mut columns: Vec<ExtraValues> = types.iter().map(|t| empty_column(t, vertex.count)).collect();
    for record in 0..vertex.count {
        let Some((line_index, line)) = lines.next() else {
            let message = format!("PLY promises {} vertices, the file ends after {record}", vertex.count);
            return Err(Error::format(path, Some(record as u64), message));
        };
        let line_no = header_lines + line_index + 1;
        let mut tokens = line.split_ascii_whitespace();
        for ((col, t), name) in columns.iter_mut().zip(&types).zip(vertex.properties.keys()) {
            let token = tokens.next().unwrap_or("");
            if !push_token(col, t, token) {
                let message = format!("line {line_no}: vertex {record} property {name:?} ({t:?}) cannot be '{token}'");
                return Err(Error::format(path, Some(record as u64), message));
            }
        }
        if let Some(token) = tokens.next() {
            let message = format!(
                "line {line_no}: vertex {record} has more values than its {} properties ('{token}')",
                types.len()
            );
            return Err(Error::format(path, Some(record as u64), message));
        }
    }
    Ok(columns)
}

fn push_token(col: &mut ExtraValues, t: &ScalarType, token: &str) -> bool {
    fn push<T: std::str::FromStr>(c: &mut Vec<T>, token: &str) -> bool {
        token.parse().map(|v| c.push(v)).is_ok()
    }
    match (col, t) {
        (ExtraValues::I8(c), ScalarType::Char) => push(c, token),
        (ExtraValues::U8(c), ScalarType::UChar) => push(c, token),
        (ExtraValues::I16(c), ScalarType::Short) => push(c, token),
        (ExtraValues::U16(c), ScalarType::UShort) => push(c, token),
        (ExtraValues::I32(c), ScalarType::Int) => push(c, token),
        (ExtraValues::U32(c), ScalarType::UInt) => push(c, token),
        (ExtraValues::F32(c), ScalarType::Float) => push(c, token),
        (ExtraValues::F64(c), ScalarType::Double) => push(c, token),
        _ => false,
    }
}
