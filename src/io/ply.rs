//! PLY (ascii and binary) vertex read and write through ply-rs-bw.

use std::io::Cursor;
use std::path::Path;

use glam::DVec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Header, Ply, Property, PropertyDef, PropertyType, ScalarType,
};

use super::chunk::{ExtraField, ExtraValues, PointChunk};
use super::ply_ascii::ascii_vertex_columns;
use super::ply_binary::{binary_vertex_columns, scalar_size};
use super::write_atomically;
use crate::{Error, Result};

/// PLY payload encodings georay writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    Ascii,
    #[default]
    BinaryLittleEndian,
}

/// Checks that the elements up to and including `vertex` fit in `payload_len` bytes.
fn check_sizes(path: &Path, header: &Header, payload_len: usize) -> Result<()> {
    let mut needed: u128 = 0;
    for (name, el) in &header.elements {
        let mut record: u128 = 0;
        for p in el.properties.values() {
            match &p.data_type {
                PropertyType::Scalar(t) => record += scalar_size(t) as u128,
                PropertyType::List(..) => {
                    return Err(Error::Unsupported {
                        path: path.into(),
                        message: format!("PLY list property {:?} in element {name:?} before/at the vertices", p.name),
                    })
                }
            }
        }
        if header.encoding == Encoding::Ascii {
            // At least one character and a newline per record; a short record is then found by the
            // line-by-line parse, which names its line.
            record = 2;
        }
        needed += record * el.count as u128;
        if name == "vertex" {
            break;
        }
    }
    if needed > payload_len as u128 {
        return Err(Error::format(
            path,
            None,
            format!(
                "PLY header promises {} (at least {needed} bytes), the file has {payload_len} bytes after the header",
                header
                    .elements
                    .iter()
                    .map(|(name, el)| format!("{} {name} elements", el.count))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    Ok(())
}

/// Reads the vertices of a PLY file. Vertices with a non-finite coordinate are skipped; the
/// second value is how many were.
pub fn read_ply(path: &Path) -> Result<(PointChunk, u64)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let parser = Parser::<DefaultElement>::new();
    let mut reader = Reader::new(Cursor::new(bytes.as_slice()));
    let header = parser.read_header(&mut reader).map_err(|e| super::ply_header::header_error(path, &e))?;
    let payload_at = reader.get_ref().position() as usize;
    super::ply_header::check_header(path, &header, &bytes[..payload_at])?;
    check_sizes(path, &header, bytes.len().saturating_sub(payload_at))?;
    let vertex_def =
        header.elements.get("vertex").ok_or_else(|| Error::format(path, None, "PLY has no 'vertex' element"))?.clone();
    for axis in ["x", "y", "z"] {
        if !vertex_def.properties.contains_key(axis) {
            return Err(Error::format(path, None, format!("PLY vertex element lacks property {axis:?}")));
        }
    }
    // Vertex properties as typed columns in header order: decoded straight from the bytes for
    // binary files, from ply-rs-bw's per-vertex maps for ASCII ones.
    let names: Vec<String> = vertex_def.properties.keys().cloned().collect();
    let columns = match binary_vertex_columns(path, &header, &bytes[payload_at..])? {
        Some(c) => c,
        None => {
            let header_lines = bytes[..payload_at].iter().filter(|&&b| b == b'\n').count();
            ascii_vertex_columns(path, &header, &bytes[payload_at..], header_lines)?
        }
    };
    chunk_from_columns(path, &vertex_def, &names, columns)
}

/// The point chunk of the vertex columns (`names` in header order): x, y, z as positions, integer
/// intensity and red/green/blue into their fields, every other scalar property as an extra field.
/// Vertices with a non-finite coordinate are skipped; the second value is how many were.
fn chunk_from_columns(
    path: &Path,
    vertex_def: &ElementDef,
    names: &[String],
    mut columns: Vec<ExtraValues>,
) -> Result<(PointChunk, u64)> {
    let column = |name: &str| names.iter().position(|n| n == name);
    let n = columns.first().map_or(0, ExtraValues::len);
    let scalar = |name: &str| match vertex_def.properties.get(name).map(|p| &p.data_type) {
        Some(PropertyType::Scalar(t)) => Some(t.clone()),
        _ => None,
    };
    let int_intensity = matches!(scalar("intensity"), Some(ScalarType::UShort | ScalarType::UChar));
    let has_rgb = ["red", "green", "blue"].iter().all(|c| scalar(c).is_some());
    let rgb_scale: u16 = if scalar("red") == Some(ScalarType::UChar) { 257 } else { 1 };
    let (Some(cx), Some(cy), Some(cz)) = (column("x"), column("y"), column("z")) else {
        return Err(Error::format(path, None, "PLY vertex element lacks x, y or z"));
    };
    let at = |c: usize, i: usize| columns[c].get_f64(i).unwrap_or(f64::NAN);
    let all: Vec<DVec3> = (0..n).map(|i| DVec3::new(at(cx, i), at(cy, i), at(cz, i))).collect();
    let keep: Vec<bool> = all.iter().map(|p| p.is_finite()).collect();
    let skipped = keep.iter().filter(|&&k| !k).count() as u64;
    let kept = |values: Vec<f64>| -> Vec<f64> {
        if skipped == 0 {
            values
        } else {
            values.into_iter().zip(&keep).filter(|(_, &k)| k).map(|(v, _)| v).collect()
        }
    };
    let column_f64 = |c: Option<usize>| -> Vec<f64> { (0..n).map(|i| c.map_or(0.0, |c| at(c, i))).collect() };
    let intensity =
        int_intensity.then(|| kept(column_f64(column("intensity"))).into_iter().map(|v| v as u16).collect());
    let rgb_u16 = has_rgb.then(|| {
        let [r, g, b] = ["red", "green", "blue"].map(|c| kept(column_f64(column(c))));
        let scale = |v: f64| (v as u16).saturating_mul(rgb_scale);
        r.iter().zip(&g).zip(&b).map(|((&r, &g), &b)| [scale(r), scale(g), scale(b)]).collect()
    });
    let special = |name: &str| {
        matches!(name, "x" | "y" | "z")
            || (int_intensity && name == "intensity")
            || (has_rgb && matches!(name, "red" | "green" | "blue"))
    };
    let mut extra = Vec::new();
    for (name, col) in names.iter().zip(columns.iter_mut()) {
        if special(name) {
            continue;
        }
        let values = std::mem::replace(col, ExtraValues::U8(Vec::new()));
        let values = if skipped == 0 { values } else { values.filtered(&keep) };
        extra.push(ExtraField::new(name.clone(), values));
    }
    let positions_m = if skipped == 0 { all } else { all.into_iter().filter(|p| p.is_finite()).collect() };
    if skipped > 0 {
        tracing::warn!("{}: skipped {skipped} vertices with non-finite coordinates", path.display());
    }
    Ok((PointChunk { positions_m, intensity, rgb_u16, extra, ..PointChunk::default() }, skipped))
}

fn extra_property(values: &ExtraValues, i: usize) -> (ScalarType, Property) {
    match values {
        ExtraValues::U8(v) => (ScalarType::UChar, Property::UChar(v[i])),
        ExtraValues::I8(v) => (ScalarType::Char, Property::Char(v[i])),
        ExtraValues::U16(v) => (ScalarType::UShort, Property::UShort(v[i])),
        ExtraValues::I16(v) => (ScalarType::Short, Property::Short(v[i])),
        ExtraValues::U32(v) => (ScalarType::UInt, Property::UInt(v[i])),
        ExtraValues::I32(v) => (ScalarType::Int, Property::Int(v[i])),
        ExtraValues::F32(v) => (ScalarType::Float, Property::Float(v[i])),
        ExtraValues::F64(v) => (ScalarType::Double, Property::Double(v[i])),
        ExtraValues::U64(v) => (ScalarType::Double, Property::Double(v[i] as f64)),
        ExtraValues::I64(v) => (ScalarType::Double, Property::Double(v[i] as f64)),
    }
}

/// Writes `chunk` as PLY vertices (x y z double, ushort intensity, uchar red green blue = rgb/257,
/// extra fields with their types; 64-bit integers become double), atomically. ASCII PLY cannot
/// hold NaN or infinity (readers reject them), so non-finite coordinates are an error there.
pub fn write_ply(path: &Path, chunk: &PointChunk, encoding: PlyEncoding) -> Result<()> {
    chunk.check_lengths().map_err(Error::InvalidInput)?;
    if encoding == PlyEncoding::Ascii {
        if let Some(i) = chunk.positions_m.iter().position(|p| !p.is_finite()) {
            return Err(Error::format(path, Some(i as u64), "ASCII PLY cannot hold a non-finite coordinate"));
        }
    }
    let mut ply = Ply::<DefaultElement>::new();
    ply.header.encoding = match encoding {
        PlyEncoding::Ascii => Encoding::Ascii,
        PlyEncoding::BinaryLittleEndian => Encoding::BinaryLittleEndian,
    };
    ply.header.comments.push("written by georay".into());
    let mut def = ElementDef::new("vertex".into());
    let mut add =
        |name: &str, t: ScalarType| def.properties.add(PropertyDef::new(name.into(), PropertyType::Scalar(t)));
    for axis in ["x", "y", "z"] {
        add(axis, ScalarType::Double);
    }
    if chunk.intensity.is_some() {
        add("intensity", ScalarType::UShort);
    }
    if chunk.rgb_u16.is_some() {
        for c in ["red", "green", "blue"] {
            add(c, ScalarType::UChar);
        }
    }
    for f in &chunk.extra {
        if !f.values.is_empty() || chunk.is_empty() {
            add(&f.name, extra_property_type(&f.values));
        }
    }
    ply.header.elements.add(def);
    let mut vertices = Vec::with_capacity(chunk.len());
    for (i, p) in chunk.positions_m.iter().enumerate() {
        let mut v = DefaultElement::new();
        v.insert("x".into(), Property::Double(p.x));
        v.insert("y".into(), Property::Double(p.y));
        v.insert("z".into(), Property::Double(p.z));
        if let Some(c) = &chunk.intensity {
            v.insert("intensity".into(), Property::UShort(c[i]));
        }
        if let Some(c) = &chunk.rgb_u16 {
            for (k, name) in ["red", "green", "blue"].into_iter().enumerate() {
                v.insert(name.into(), Property::UChar(((u32::from(c[i][k]) + 128) / 257) as u8));
            }
        }
        for f in &chunk.extra {
            v.insert(f.name.clone(), extra_property(&f.values, i).1);
        }
        vertices.push(v);
    }
    ply.payload.insert("vertex".into(), vertices);
    write_atomically(path, |out| {
        ply_rs_bw::writer::Writer::new()
            .write_ply(out, &mut ply)
            .map(|_| ())
            .map_err(|e| Error::io(path, std::io::Error::other(e.to_string())))
    })
}

fn extra_property_type(values: &ExtraValues) -> ScalarType {
    match values {
        ExtraValues::U8(_) => ScalarType::UChar,
        ExtraValues::I8(_) => ScalarType::Char,
        ExtraValues::U16(_) => ScalarType::UShort,
        ExtraValues::I16(_) => ScalarType::Short,
        ExtraValues::U32(_) => ScalarType::UInt,
        ExtraValues::I32(_) => ScalarType::Int,
        ExtraValues::F32(_) => ScalarType::Float,
        _ => ScalarType::Double,
    }
}
