//! Binary PLY vertex payloads decoded straight from the bytes into typed columns (ply-rs-bw's generic
//! reader builds a map per vertex, ~2 us per point; a table of its 32-byte `Property` values was
//! mostly page faults).

use std::path::Path;

use ply_rs_bw::ply::{ElementDef, Encoding, Header, PropertyType, ScalarType};

use super::chunk::ExtraValues;
use crate::{Error, Result};

/// Bytes of one scalar.
pub(super) fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Bytes of one record of `el`, None when it has a list property.
fn record_size(el: &ElementDef) -> Option<usize> {
    el.properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(t) => Some(scalar_size(t)),
            PropertyType::List(..) => None,
        })
        .sum()
}

/// An empty typed column for `n` values of `t`.
pub(super) fn empty_column(t: &ScalarType, n: usize) -> ExtraValues {
    match t {
        ScalarType::Char => ExtraValues::I8(Vec::with_capacity(n)),
        ScalarType::UChar => ExtraValues::U8(Vec::with_capacity(n)),
        ScalarType::Short => ExtraValues::I16(Vec::with_capacity(n)),
        ScalarType::UShort => ExtraValues::U16(Vec::with_capacity(n)),
        ScalarType::Int => ExtraValues::I32(Vec::with_capacity(n)),
        ScalarType::UInt => ExtraValues::U32(Vec::with_capacity(n)),
        ScalarType::Float => ExtraValues::F32(Vec::with_capacity(n)),
        ScalarType::Double => ExtraValues::F64(Vec::with_capacity(n)),
    }
}

/// Append the value at `at` of every record of `body` to `col` (whose type is the property's).
fn decode_column(col: &mut ExtraValues, body: &[u8], record: usize, at: usize, big_endian: bool) {
    macro_rules! fill {
        ($v:expr, $ty:ty, $n:literal) => {
            $v.extend(body.chunks_exact(record).map(|rec| {
                let mut a = [0u8; $n];
                a.copy_from_slice(&rec[at..at + $n]);
                if big_endian {
                    <$ty>::from_be_bytes(a)
                } else {
                    <$ty>::from_le_bytes(a)
                }
            }))
        };
    }
    match col {
        ExtraValues::I8(v) => fill!(v, i8, 1),
        ExtraValues::U8(v) => fill!(v, u8, 1),
        ExtraValues::I16(v) => fill!(v, i16, 2),
        ExtraValues::U16(v) => fill!(v, u16, 2),
        ExtraValues::I32(v) => fill!(v, i32, 4),
        ExtraValues::U32(v) => fill!(v, u32, 4),
        ExtraValues::F32(v) => fill!(v, f32, 4),
        ExtraValues::F64(v) => fill!(v, f64, 8),
        ExtraValues::U64(v) => fill!(v, u64, 8),
        ExtraValues::I64(v) => fill!(v, i64, 8),
    }
}

/// The vertex element of a binary PLY (`payload` = the bytes after the header) as typed columns,
/// one per property in header order. Elements before the vertices are skipped by size (they must be
/// list-free, which `check_sizes` already demands). None for an ASCII payload.
pub(super) fn binary_vertex_columns(path: &Path, header: &Header, payload: &[u8]) -> Result<Option<Vec<ExtraValues>>> {
    let big_endian = match header.encoding {
        Encoding::Ascii => return Ok(None),
        Encoding::BinaryBigEndian => true,
        Encoding::BinaryLittleEndian => false,
    };
    let list_error = |name: &str| Error::Unsupported {
        path: path.into(),
        message: format!("PLY list property in element {name:?} before/at the vertices"),
    };
    let mut offset = 0usize;
    for (name, el) in &header.elements {
        let record = record_size(el).ok_or_else(|| list_error(name))?;
        let bytes = record.checked_mul(el.count).ok_or_else(|| Error::format(path, None, "PLY element too large"))?;
        if name != "vertex" {
            offset = offset.saturating_add(bytes);
            continue;
        }
        let body = offset
            .checked_add(bytes)
            .and_then(|end| payload.get(offset..end))
            .ok_or_else(|| Error::format(path, None, format!("PLY vertex data ends after {} bytes", payload.len())))?;
        let mut at = 0usize;
        let mut columns = Vec::with_capacity(el.properties.len());
        for p in el.properties.values() {
            let PropertyType::Scalar(t) = &p.data_type else { return Err(list_error(name)) };
            let mut col = empty_column(t, el.count);
            if record > 0 {
                decode_column(&mut col, body, record, at, big_endian);
            }
            at += scalar_size(t);
            columns.push(col);
        }
        return Ok(Some(columns));
    }
    Err(Error::format(path, None, "PLY has no 'vertex' element"))
}

#[cfg(test)]
mod tests {
    use super::super::{read_ply, ExtraValues};

    /// A big-endian file with an element before the vertices and mixed scalar types decodes to the
    /// values written, as the ASCII form of the same file does through ply-rs-bw.
    #[test]
    fn big_endian_with_leading_element_matches_ascii() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let head = |enc: &str| {
            format!(
                "ply\nformat {enc} 1.0\nelement camera 1\nproperty float focal\nelement vertex 2\n\
                 property double x\nproperty float y\nproperty int z\nproperty uchar tag\nend_header\n"
            )
        };
        let mut big = head("binary_big_endian").into_bytes();
        big.extend(35.0f32.to_be_bytes());
        for (x, y, z, tag) in [(1.5f64, -2.25f32, 7i32, 9u8), (-1e6, 0.5, -3, 255)] {
            big.extend(x.to_be_bytes());
            big.extend(y.to_be_bytes());
            big.extend(z.to_be_bytes());
            big.push(tag);
        }
        let ascii = head("ascii") + "35\n1.5 -2.25 7 9\n-1000000 0.5 -3 255\n";
        let (p_big, p_ascii) = (dir.path().join("big.ply"), dir.path().join("ascii.ply"));
        std::fs::write(&p_big, big).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(&p_ascii, ascii).unwrap_or_else(|e| panic!("{e}"));
        let (a, _) = read_ply(&p_big).unwrap_or_else(|e| panic!("{e}"));
        let (b, _) = read_ply(&p_ascii).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a.positions_m, vec![glam::DVec3::new(1.5, -2.25, 7.0), glam::DVec3::new(-1e6, 0.5, -3.0)]);
        assert_eq!(a.positions_m, b.positions_m);
        assert_eq!(a.extra.len(), 1);
        assert!(matches!(&a.extra[0].values, ExtraValues::U8(v) if v == &vec![9, 255]));
        assert_eq!(a.extra[0].values, b.extra[0].values);
    }
}
