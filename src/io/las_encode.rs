//! Encoding of point chunks into raw LAS point records (formats 0-3 and 6-8, plus the extra-bytes
//! fields a writer is set up with).

use rayon::prelude::*;

use super::chunk::{ExtraValues, PointChunk};
use super::extra_bytes::push_value_bytes;

/// Type of an extra-bytes field to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExtraType {
    U8,
    U16,
    U32,
    F32,
    F64,
}

impl ExtraType {
    pub(crate) fn las_data_type(self) -> u8 {
        match self {
            Self::U8 => 1,
            Self::U16 => 3,
            Self::U32 => 5,
            Self::F32 => 9,
            Self::F64 => 10,
        }
    }
}

/// An extra-bytes field the writer adds to every record, taken from `PointChunk::extra` by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtraFieldSpec {
    /// Field name (at most 32 bytes), e.g. "image_id".
    pub name: String,
    /// Stored type; the chunk's field must have this type.
    pub data_type: ExtraType,
    /// Description (at most 32 bytes).
    pub description: String,
}

/// The values of extra field `name` in `chunk`, checked against its declared type.
pub(crate) fn extra_column<'a>(chunk: &'a PointChunk, spec: &ExtraFieldSpec) -> Result<&'a ExtraValues, String> {
    let field = chunk
        .extra_field(&spec.name)
        .ok_or_else(|| format!("chunk lacks the extra field {:?} the writer was set up with", spec.name))?;
    if field.values.las_data_type() != spec.data_type.las_data_type() {
        return Err(format!(
            "extra field {:?} has LAS data type {}, expected {:?}",
            spec.name,
            field.values.las_data_type(),
            spec.data_type
        ));
    }
    Ok(&field.values)
}

/// Quantizes one coordinate; Err when it is not finite or does not fit an i32.
fn quantize(v: f64, t: &las::Transform) -> Option<i32> {
    let q = ((v - t.offset) / t.scale).round();
    (q.is_finite() && q >= f64::from(i32::MIN) && q <= f64::from(i32::MAX)).then_some(q as i32)
}

/// Raw records of `chunk` in point format `format_id`; the error carries the record number
/// (counted from `first_record`) and what was wrong.
pub(crate) fn encode_records(
    chunk: &PointChunk,
    format_id: u8,
    transforms: &las::Vector<las::Transform>,
    extra_specs: &[ExtraFieldSpec],
    allow_missing: bool,
    first_record: u64,
) -> Result<Vec<u8>, (Option<u64>, String)> {
    let has_gps = matches!(format_id, 1 | 3 | 6 | 7 | 8);
    let has_rgb = matches!(format_id, 2 | 3 | 7 | 8);
    let missing = |what: &str| (None, format!("point format {format_id} needs {what}, the chunk has none"));
    if !allow_missing {
        if has_gps && chunk.gps_time_s.is_none() {
            return Err(missing("GPS time"));
        }
        if has_rgb && chunk.rgb_u16.is_none() {
            return Err(missing("RGB"));
        }
    }
    let extras = extra_specs.iter().map(|s| extra_column(chunk, s)).collect::<Result<Vec<_>, _>>();
    let extras = extras.map_err(|m| (None, m))?;
    // Blocks of records encoded in parallel, joined in order; the first bad record (lowest index)
    // is the one reported, whatever the thread count.
    let n = chunk.positions_m.len();
    let starts: Vec<usize> = (0..n).step_by(RECORDS_PER_TASK).collect();
    let blocks: Vec<_> = starts
        .into_par_iter()
        .map(|start| {
            let end = (start + RECORDS_PER_TASK).min(n);
            let mut out = Vec::with_capacity((end - start) * 48);
            encode_range(chunk, start..end, format_id, transforms, &extras, first_record, &mut out).map(|()| out)
        })
        .collect();
    let mut out = Vec::with_capacity(blocks.iter().map(|b| b.as_ref().map_or(0, Vec::len)).sum());
    for block in blocks {
        out.extend_from_slice(&block?);
    }
    Ok(out)
}

/// Records per parallel encoding task.
const RECORDS_PER_TASK: usize = 16 * 1024;

/// Appends the records of points `range` of `chunk` to `out` (see [`encode_records`]).
fn encode_range(
    chunk: &PointChunk,
    range: std::ops::Range<usize>,
    format_id: u8,
    transforms: &las::Vector<las::Transform>,
    extras: &[&ExtraValues],
    first_record: u64,
    out: &mut Vec<u8>,
) -> Result<(), (Option<u64>, String)> {
    let extended = format_id >= 6;
    let has_gps = matches!(format_id, 1 | 3 | 6 | 7 | 8);
    let has_rgb = matches!(format_id, 2 | 3 | 7 | 8);
    for i in range {
        let Some(p) = chunk.positions_m.get(i) else { break };
        let record = first_record + i as u64;
        let bad = |m: String| (Some(record), m);
        let (Some(x), Some(y), Some(z)) =
            (quantize(p.x, &transforms.x), quantize(p.y, &transforms.y), quantize(p.z, &transforms.z))
        else {
            return Err(bad(format!("position {p:?} is not finite or out of range of the LAS scale/offset")));
        };
        out.extend_from_slice(&x.to_le_bytes());
        out.extend_from_slice(&y.to_le_bytes());
        out.extend_from_slice(&z.to_le_bytes());
        let intensity = chunk.intensity.as_ref().map_or(0, |v| v[i]);
        out.extend_from_slice(&intensity.to_le_bytes());
        let ret = chunk.return_number.as_ref().map_or(1, |v| v[i]);
        let nret = chunk.number_of_returns.as_ref().map_or(1, |v| v[i]);
        let class = chunk.classification.as_ref().map_or(0, |v| v[i]);
        let gps = chunk.gps_time_s.as_ref().map_or(0.0, |v| v[i]);
        if extended {
            if ret > 15 || nret > 15 {
                return Err(bad(format!("return {ret} of {nret}: at most 15 in point format {format_id}")));
            }
            out.push(ret | (nret << 4));
            out.push(0); // classification flags, scanner channel, scan direction, edge
            out.push(class);
            out.push(0); // user data
            out.extend_from_slice(&0i16.to_le_bytes()); // scan angle
            out.extend_from_slice(&0u16.to_le_bytes()); // point source id
            out.extend_from_slice(&gps.to_le_bytes());
        } else {
            if ret > 7 || nret > 7 || class > 31 {
                return Err(bad(format!(
                    "return {ret} of {nret}, class {class}: point format {format_id} holds returns <= 7, classes <= 31"
                )));
            }
            out.push(ret | (nret << 3));
            out.push(class);
            out.push(0); // scan angle rank
            out.push(0); // user data
            out.extend_from_slice(&0u16.to_le_bytes()); // point source id
            if has_gps {
                out.extend_from_slice(&gps.to_le_bytes());
            }
        }
        if has_rgb {
            let c = chunk.rgb_u16.as_ref().map_or([0; 3], |v| v[i]);
            for ch in c {
                out.extend_from_slice(&ch.to_le_bytes());
            }
        }
        if format_id == 8 {
            out.extend_from_slice(&0u16.to_le_bytes()); // NIR
        }
        for values in extras {
            push_value_bytes(values, i, out);
        }
    }
    Ok(())
}
