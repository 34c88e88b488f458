//! The LAS Extra Bytes VLR (user id "LASF_Spec", record 4): 192-byte field descriptors, parsed and
//! written here because the las crate hands extra bytes over raw.

use super::chunk::{ExtraField, ExtraValues};

/// Size of one descriptor in the VLR.
pub const DESCRIPTOR_LEN: usize = 192;
/// VLR user id of the Extra Bytes record.
pub const USER_ID: &str = "LASF_Spec";
/// VLR record id of the Extra Bytes record.
pub const RECORD_ID: u16 = 4;

const OPTION_SCALE: u8 = 1 << 3;
const OPTION_OFFSET: u8 = 1 << 4;

/// One extra-bytes field as described in the VLR.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtraBytesDescriptor {
    /// Field name (up to 32 bytes).
    pub name: String,
    /// Description (up to 32 bytes).
    pub description: String,
    /// LAS data type: 0 = opaque bytes, 1..=10 scalar types, 11..=30 deprecated arrays.
    pub data_type: u8,
    /// Option bits (no_data, min, max, scale, offset valid).
    pub options: u8,
    /// Scale (1 unless the scale bit is set).
    pub scale: f64,
    /// Offset (0 unless the offset bit is set).
    pub offset: f64,
    /// Byte offset of the field within the extra bytes of a record.
    pub byte_offset: usize,
    /// Bytes the field occupies in each record.
    pub byte_len: usize,
}

fn scalar_size(data_type: u8) -> Option<usize> {
    match data_type {
        1 | 2 => Some(1),
        3 | 4 => Some(2),
        5 | 6 | 9 => Some(4),
        7 | 8 | 10 => Some(8),
        _ => None,
    }
}

fn fixed_str(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).trim().to_string()
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(a)
}

/// Parses the VLR payload; `Err` says what is wrong.
pub fn parse_descriptors(data: &[u8]) -> Result<Vec<ExtraBytesDescriptor>, String> {
    if data.len() % DESCRIPTOR_LEN != 0 {
        return Err(format!("Extra Bytes VLR of {} bytes is not a multiple of {DESCRIPTOR_LEN}", data.len()));
    }
    let mut byte_offset = 0;
    let mut out = Vec::with_capacity(data.len() / DESCRIPTOR_LEN);
    for d in data.chunks_exact(DESCRIPTOR_LEN) {
        let data_type = d[2];
        let options = d[3];
        let byte_len = match data_type {
            0 => usize::from(options),
            1..=10 => scalar_size(data_type).unwrap_or(0),
            11..=20 => 2 * scalar_size(data_type - 10).unwrap_or(0),
            21..=30 => 3 * scalar_size(data_type - 20).unwrap_or(0),
            t => return Err(format!("Extra Bytes descriptor has unknown data type {t}")),
        };
        out.push(ExtraBytesDescriptor {
            name: fixed_str(&d[4..36]),
            description: fixed_str(&d[160..192]),
            data_type,
            options,
            scale: if options & OPTION_SCALE != 0 { f64_at(d, 112) } else { 1.0 },
            offset: if options & OPTION_OFFSET != 0 { f64_at(d, 136) } else { 0.0 },
            byte_offset,
            byte_len,
        });
        byte_offset += byte_len;
    }
    Ok(out)
}

/// Builds one descriptor for a scalar field (no scale/offset).
pub fn descriptor_bytes(name: &str, description: &str, data_type: u8) -> [u8; DESCRIPTOR_LEN] {
    let mut d = [0u8; DESCRIPTOR_LEN];
    d[2] = data_type;
    let n = name.as_bytes();
    d[4..4 + n.len().min(32)].copy_from_slice(&n[..n.len().min(32)]);
    let s = description.as_bytes();
    d[160..160 + s.len().min(32)].copy_from_slice(&s[..s.len().min(32)]);
    d
}

/// Size in bytes of a scalar data type 1..=10.
pub fn data_type_size(data_type: u8) -> Option<usize> {
    scalar_size(data_type)
}

/// Decodes the fields of `records` (each `record_len` long, extra bytes starting at
/// `extra_start`): scalar types as one field, the deprecated 2- and 3-element array types as
/// fields named `name[0]`, `name[1]`...; opaque (type 0) fields are skipped.
pub fn decode_fields(
    descriptors: &[ExtraBytesDescriptor],
    records: &[u8],
    record_len: usize,
    extra_start: usize,
) -> Vec<ExtraField> {
    let mut out = Vec::new();
    for d in descriptors {
        let (scalar_type, count) = match d.data_type {
            1..=10 => (d.data_type, 1),
            11..=20 => (d.data_type - 10, 2),
            21..=30 => (d.data_type - 20, 3),
            _ => continue,
        };
        let Some(size) = scalar_size(scalar_type) else {
            continue;
        };
        if extra_start + d.byte_offset + d.byte_len > record_len {
            continue;
        }
        for j in 0..count {
            let at = extra_start + d.byte_offset + j * size;
            let name = if count == 1 { d.name.clone() } else { format!("{}[{j}]", d.name) };
            let values = decode_column(scalar_type, records.chunks_exact(record_len).map(|r| &r[at..at + size]));
            out.push(ExtraField { name, values, scale: d.scale, offset: d.offset });
        }
    }
    out
}

fn decode_column<'a>(data_type: u8, recs: impl Iterator<Item = &'a [u8]>) -> ExtraValues {
    macro_rules! col {
        ($variant:ident, $t:ty) => {
            ExtraValues::$variant(
                recs.map(|b| {
                    let mut a = [0u8; std::mem::size_of::<$t>()];
                    a.copy_from_slice(b);
                    <$t>::from_le_bytes(a)
                })
                .collect(),
            )
        };
    }
    match data_type {
        1 => col!(U8, u8),
        2 => col!(I8, i8),
        3 => col!(U16, u16),
        4 => col!(I16, i16),
        5 => col!(U32, u32),
        6 => col!(I32, i32),
        7 => col!(U64, u64),
        8 => col!(I64, i64),
        9 => col!(F32, f32),
        _ => col!(F64, f64),
    }
}

/// Appends value `i` of `values` to `out` in little-endian bytes.
pub fn push_value_bytes(values: &ExtraValues, i: usize, out: &mut Vec<u8>) {
    match values {
        ExtraValues::U8(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::I8(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::U16(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::I16(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::U32(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::I32(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::U64(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::I64(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::F32(v) => out.extend_from_slice(&v[i].to_le_bytes()),
        ExtraValues::F64(v) => out.extend_from_slice(&v[i].to_le_bytes()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptor_round_trip_and_decode() {
        let mut vlr = descriptor_bytes("image_id", "chosen image", 5).to_vec();
        vlr.extend_from_slice(&descriptor_bytes("n", "", 1));
        let d = parse_descriptors(&vlr).unwrap();
        assert_eq!((d[0].name.as_str(), d[0].description.as_str(), d[0].byte_len), ("image_id", "chosen image", 4));
        assert_eq!((d[1].byte_offset, d[1].byte_len, d[1].scale, d[1].offset), (4, 1, 1.0, 0.0));
        // Two records of 3 base bytes + 5 extra bytes.
        let recs = [0, 0, 0, 7, 0, 0, 1, 9, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF, 2];
        let f = decode_fields(&d, &recs, 8, 3);
        assert_eq!(f[0].values, ExtraValues::U32(vec![0x0100_0007, u32::MAX]));
        assert_eq!(f[1].values, ExtraValues::U8(vec![9, 2]));
        assert!(parse_descriptors(&vlr[..191]).is_err(), "not a multiple of 192 bytes");
    }
}
