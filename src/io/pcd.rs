//! PCD v0.7 (ascii, binary, binary_compressed) read through pcd-rs, sizes checked first.

use std::io::Cursor;
use std::path::Path;

use glam::DVec3;
use pcd_rs::{DataKind, DynReader, DynRecord, Field, PcdMeta, ValueKind};

use super::chunk::{ExtraField, ExtraValues, PointChunk};
use crate::{Error, Result};

fn check_sizes(path: &Path, meta: &PcdMeta, data: &[u8]) -> Result<()> {
    let bad = |m: String| Error::format(path, None, m);
    let mut record: u64 = 0;
    for f in meta.field_defs.iter() {
        record = f
            .count
            .checked_mul(f.kind.byte_size() as u64)
            .and_then(|b| record.checked_add(b))
            .ok_or_else(|| bad(format!("PCD field {:?} COUNT {} overflows", f.name, f.count)))?;
    }
    if meta.width.checked_mul(meta.height) != Some(meta.num_points) {
        return Err(bad(format!(
            "PCD header: WIDTH {} x HEIGHT {} differs from POINTS {}",
            meta.width, meta.height, meta.num_points
        )));
    }
    let values_per_point: u64 = meta.field_defs.iter().map(|f| f.count).sum();
    let n = meta.num_points;
    let needed = match meta.data {
        DataKind::Ascii => n.checked_mul(values_per_point.saturating_mul(2)),
        DataKind::Binary => n.checked_mul(record),
        DataKind::BinaryCompressed => {
            if data.len() < 8 {
                return Err(bad("PCD binary_compressed data lacks its size words".into()));
            }
            let word = |at: usize| u64::from(u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]));
            let (compressed, uncompressed) = (word(0), word(4));
            if Some(uncompressed) != n.checked_mul(record) {
                return Err(bad(format!(
                    "PCD binary_compressed: uncompressed size {uncompressed} differs from POINTS {n} x {record} bytes"
                )));
            }
            compressed.checked_add(8)
        }
    }
    .ok_or_else(|| bad(format!("PCD POINTS {n} overflows")))?;
    if needed > data.len() as u64 {
        return Err(bad(format!(
            "PCD header promises {n} points ({needed} bytes at least), the data section has {} bytes",
            data.len()
        )));
    }
    Ok(())
}

fn field_f64(f: &Field) -> Option<f64> {
    Some(match f {
        Field::F32(v) => f64::from(*v.first()?),
        Field::F64(v) => *v.first()?,
        Field::U8(v) => f64::from(*v.first()?),
        Field::U16(v) => f64::from(*v.first()?),
        Field::U32(v) => f64::from(*v.first()?),
        Field::I8(v) => f64::from(*v.first()?),
        Field::I16(v) => f64::from(*v.first()?),
        Field::I32(v) => f64::from(*v.first()?),
        Field::U64(v) => *v.first()? as f64,
        Field::I64(v) => *v.first()? as f64,
    })
}

fn empty_column(kind: ValueKind, n: usize) -> ExtraValues {
    match kind {
        ValueKind::U8 => ExtraValues::U8(Vec::with_capacity(n)),
        ValueKind::U16 => ExtraValues::U16(Vec::with_capacity(n)),
        ValueKind::U32 => ExtraValues::U32(Vec::with_capacity(n)),
        ValueKind::U64 => ExtraValues::U64(Vec::with_capacity(n)),
        ValueKind::I8 => ExtraValues::I8(Vec::with_capacity(n)),
        ValueKind::I16 => ExtraValues::I16(Vec::with_capacity(n)),
        ValueKind::I32 => ExtraValues::I32(Vec::with_capacity(n)),
        ValueKind::I64 => ExtraValues::I64(Vec::with_capacity(n)),
        ValueKind::F32 => ExtraValues::F32(Vec::with_capacity(n)),
        ValueKind::F64 => ExtraValues::F64(Vec::with_capacity(n)),
    }
}

fn push_field(col: &mut ExtraValues, f: &Field) -> Option<()> {
    match (col, f) {
        (ExtraValues::U8(c), Field::U8(v)) => c.push(*v.first()?),
        (ExtraValues::U16(c), Field::U16(v)) => c.push(*v.first()?),
        (ExtraValues::U32(c), Field::U32(v)) => c.push(*v.first()?),
        (ExtraValues::U64(c), Field::U64(v)) => c.push(*v.first()?),
        (ExtraValues::I8(c), Field::I8(v)) => c.push(*v.first()?),
        (ExtraValues::I16(c), Field::I16(v)) => c.push(*v.first()?),
        (ExtraValues::I32(c), Field::I32(v)) => c.push(*v.first()?),
        (ExtraValues::I64(c), Field::I64(v)) => c.push(*v.first()?),
        (ExtraValues::F32(c), Field::F32(v)) => c.push(*v.first()?),
        (ExtraValues::F64(c), Field::F64(v)) => c.push(*v.first()?),
        _ => return None,
    }
    Some(())
}

/// The PCD header of `path`.
pub fn read_pcd_meta(path: &Path) -> Result<PcdMeta> {
    PcdMeta::from_path(path).map_err(|e| Error::format(path, None, format!("PCD header: {e}")))
}

/// Reads a PCD file: x y z required; integer `intensity` goes to `PointChunk::intensity`, PCL's
/// packed `rgb`/`rgba` to `rgb_u16`, other single-valued fields to `extra` (float intensity
/// included). Points with a non-finite coordinate (PCL's "not dense" clouds) are skipped; the
/// second value is how many were.
pub fn read_pcd(path: &Path) -> Result<(PointChunk, u64)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let mut cursor = Cursor::new(bytes.as_slice());
    let meta = PcdMeta::from_reader(&mut cursor).map_err(|e| Error::format(path, None, format!("PCD header: {e}")))?;
    let data_at = cursor.position() as usize;
    check_sizes(path, &meta, bytes.get(data_at..).unwrap_or(&[]))?;
    let names: Vec<&str> = meta.field_defs.iter().map(|f| f.name.as_str()).collect();
    let index = |n: &str| names.iter().position(|&x| x == n);
    let (Some(ix), Some(iy), Some(iz)) = (index("x"), index("y"), index("z")) else {
        return Err(Error::format(path, None, format!("PCD needs fields x y z, has {names:?}")));
    };
    let n = meta.num_points as usize;
    let int_intensity =
        index("intensity").filter(|&i| matches!(meta.field_defs.fields[i].kind, ValueKind::U8 | ValueKind::U16));
    let rgb = index("rgb").or_else(|| index("rgba"));
    let mut extra_cols: Vec<(usize, ExtraField)> = meta
        .field_defs
        .iter()
        .enumerate()
        .filter(|(i, f)| {
            ![Some(ix), Some(iy), Some(iz), int_intensity, rgb].contains(&Some(*i)) && f.count == 1 && !f.is_padding()
        })
        .map(|(i, f)| (i, ExtraField::new(f.name.clone(), empty_column(f.kind, n))))
        .collect();
    let mut chunk = PointChunk {
        positions_m: Vec::with_capacity(n),
        intensity: int_intensity.map(|_| Vec::with_capacity(n)),
        rgb_u16: rgb.map(|_| Vec::with_capacity(n)),
        ..PointChunk::default()
    };
    let header_lines = bytes[..data_at].iter().filter(|&&b| b == b'\n').count();
    let reader = DynReader::from_bytes(&bytes).map_err(|e| Error::format(path, None, format!("PCD: {e}")))?;
    let mut skipped = 0u64;
    let mut count = 0usize;
    for (i, rec) in reader.enumerate() {
        let DynRecord(fields) = rec.map_err(|e| {
            // ASCII data: one point per line after the header's lines.
            let line = match meta.data {
                DataKind::Ascii => format!("line {}: ", header_lines + i + 1),
                _ => String::new(),
            };
            Error::format(path, Some(i as u64), format!("{line}PCD point {i}: {e}"))
        })?;
        count += 1;
        let get = |k: usize| fields.get(k).and_then(field_f64);
        let (Some(x), Some(y), Some(z)) = (get(ix), get(iy), get(iz)) else {
            return Err(Error::format(path, Some(i as u64), "PCD record lacks x y z values"));
        };
        let p = DVec3::new(x, y, z);
        if !p.is_finite() {
            skipped += 1;
            continue;
        }
        chunk.positions_m.push(p);
        if let (Some(col), Some(k)) = (chunk.intensity.as_mut(), int_intensity) {
            col.push(get(k).unwrap_or(0.0) as u16);
        }
        if let (Some(col), Some(k)) = (chunk.rgb_u16.as_mut(), rgb) {
            let packed = match fields.get(k) {
                Some(Field::F32(v)) => v.first().map_or(0, |f| f.to_bits()),
                Some(Field::U32(v)) => v.first().copied().unwrap_or(0),
                _ => 0,
            };
            let c = |shift: u32| ((packed >> shift) & 0xFF) as u16 * 257;
            col.push([c(16), c(8), c(0)]);
        }
        for (k, f) in &mut extra_cols {
            fields.get(*k).and_then(|v| push_field(&mut f.values, v)).ok_or_else(|| {
                Error::format(path, Some(i as u64), format!("PCD field {:?} has an unexpected type", f.name))
            })?;
        }
    }
    if count != n {
        return Err(Error::format(
            path,
            Some(count as u64),
            format!("PCD header says {n} points, the data holds {count}"),
        ));
    }
    if skipped > 0 {
        tracing::warn!("{}: skipped {skipped} points with non-finite coordinates", path.display());
    }
    chunk.extra = extra_cols.into_iter().map(|(_, f)| f).collect();
    Ok((chunk, skipped))
}
