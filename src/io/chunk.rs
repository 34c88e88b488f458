//! The in-memory point chunk every reader yields and every writer takes.

use std::ops::Range;

use glam::DVec3;

/// A run of points with the fields the source file had; every present column has one value per
/// point, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointChunk {
    /// Positions in the file's CRS (LAS: scaled and offset; PLY/PCD/KITTI: sensor frame), metres.
    pub positions_m: Vec<DVec3>,
    /// Integer intensity (LAS, PLY `ushort intensity`). Float intensities stay exact in `extra`.
    pub intensity: Option<Vec<u16>>,
    /// GPS time as stored: week seconds or adjusted standard GPS time (see `LasInfo::gps_time_type`).
    pub gps_time_s: Option<Vec<f64>>,
    /// Colour, 16 bits per channel (8-bit sources are scaled by 257).
    pub rgb_u16: Option<Vec<[u16; 3]>>,
    /// LAS classification (the raw class number, 5 bits in PF0-5, 8 bits in PF6-10).
    pub classification: Option<Vec<u8>>,
    /// LAS return number (1-based).
    pub return_number: Option<Vec<u8>>,
    /// LAS number of returns of the pulse.
    pub number_of_returns: Option<Vec<u8>>,
    /// Further named per-point fields: LAS extra bytes, PLY/PCD scalar properties, KITTI reflectance.
    pub extra: Vec<ExtraField>,
}

/// One named per-point field beyond the standard ones.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtraField {
    /// Field name as in the file (LAS extra-bytes name, PLY property, PCD field).
    pub name: String,
    /// Raw values; the physical value is `raw * scale + offset`.
    pub values: ExtraValues,
    /// Scale of the stored value (1 when the file gives none).
    pub scale: f64,
    /// Offset of the stored value (0 when the file gives none).
    pub offset: f64,
}

impl ExtraField {
    /// An unscaled field.
    pub fn new(name: impl Into<String>, values: ExtraValues) -> Self {
        Self { name: name.into(), values, scale: 1.0, offset: 0.0 }
    }
}

/// Typed columns of an extra field; the type numbering follows the LAS Extra Bytes VLR (1..=10).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExtraValues {
    U8(Vec<u8>),
    I8(Vec<i8>),
    U16(Vec<u16>),
    I16(Vec<i16>),
    U32(Vec<u32>),
    I32(Vec<i32>),
    U64(Vec<u64>),
    I64(Vec<i64>),
    F32(Vec<f32>),
    F64(Vec<f64>),
}

impl ExtraValues {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Self::U8(v) => v.len(),
            Self::I8(v) => v.len(),
            Self::U16(v) => v.len(),
            Self::I16(v) => v.len(),
            Self::U32(v) => v.len(),
            Self::I32(v) => v.len(),
            Self::U64(v) => v.len(),
            Self::I64(v) => v.len(),
            Self::F32(v) => v.len(),
            Self::F64(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values at the positions where `keep` is true (positions past `keep`'s end are dropped).
    pub fn filtered(self, keep: &[bool]) -> Self {
        fn pick<T>(v: Vec<T>, keep: &[bool]) -> Vec<T> {
            v.into_iter().zip(keep).filter(|(_, &k)| k).map(|(x, _)| x).collect()
        }
        match self {
            Self::U8(v) => Self::U8(pick(v, keep)),
            Self::I8(v) => Self::I8(pick(v, keep)),
            Self::U16(v) => Self::U16(pick(v, keep)),
            Self::I16(v) => Self::I16(pick(v, keep)),
            Self::U32(v) => Self::U32(pick(v, keep)),
            Self::I32(v) => Self::I32(pick(v, keep)),
            Self::U64(v) => Self::U64(pick(v, keep)),
            Self::I64(v) => Self::I64(pick(v, keep)),
            Self::F32(v) => Self::F32(pick(v, keep)),
            Self::F64(v) => Self::F64(pick(v, keep)),
        }
    }

    /// Value `i` as f64 (raw, before scale/offset); None when out of range.
    pub fn get_f64(&self, i: usize) -> Option<f64> {
        Some(match self {
            Self::U8(v) => f64::from(*v.get(i)?),
            Self::I8(v) => f64::from(*v.get(i)?),
            Self::U16(v) => f64::from(*v.get(i)?),
            Self::I16(v) => f64::from(*v.get(i)?),
            Self::U32(v) => f64::from(*v.get(i)?),
            Self::I32(v) => f64::from(*v.get(i)?),
            Self::U64(v) => *v.get(i)? as f64,
            Self::I64(v) => *v.get(i)? as f64,
            Self::F32(v) => f64::from(*v.get(i)?),
            Self::F64(v) => *v.get(i)?,
        })
    }

    /// The LAS Extra Bytes data type number (1..=10).
    pub fn las_data_type(&self) -> u8 {
        match self {
            Self::U8(_) => 1,
            Self::I8(_) => 2,
            Self::U16(_) => 3,
            Self::I16(_) => 4,
            Self::U32(_) => 5,
            Self::I32(_) => 6,
            Self::U64(_) => 7,
            Self::I64(_) => 8,
            Self::F32(_) => 9,
            Self::F64(_) => 10,
        }
    }
}

/// Which standard fields a source has (for summaries and for choosing a LAS point format).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FieldSet {
    pub intensity: bool,
    pub gps_time: bool,
    pub rgb: bool,
    pub classification: bool,
    pub returns: bool,
}

impl PointChunk {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions_m.len()
    }

    /// True when the chunk holds no point.
    pub fn is_empty(&self) -> bool {
        self.positions_m.is_empty()
    }

    /// The standard fields present.
    pub fn fields(&self) -> FieldSet {
        FieldSet {
            intensity: self.intensity.is_some(),
            gps_time: self.gps_time_s.is_some(),
            rgb: self.rgb_u16.is_some(),
            classification: self.classification.is_some(),
            returns: self.return_number.is_some(),
        }
    }

    /// The extra field called `name`, if any.
    pub fn extra_field(&self, name: &str) -> Option<&ExtraField> {
        self.extra.iter().find(|f| f.name == name)
    }

    /// Checks that every present column has one value per point.
    pub fn check_lengths(&self) -> Result<(), String> {
        let n = self.len();
        let cols = [
            ("intensity", self.intensity.as_ref().map(Vec::len)),
            ("gps_time_s", self.gps_time_s.as_ref().map(Vec::len)),
            ("rgb_u16", self.rgb_u16.as_ref().map(Vec::len)),
            ("classification", self.classification.as_ref().map(Vec::len)),
            ("return_number", self.return_number.as_ref().map(Vec::len)),
            ("number_of_returns", self.number_of_returns.as_ref().map(Vec::len)),
        ];
        for (name, len) in cols {
            if let Some(len) = len {
                if len != n {
                    return Err(format!("column {name} has {len} values for {n} points"));
                }
            }
        }
        for f in &self.extra {
            if f.values.len() != n {
                return Err(format!("extra field {} has {} values for {n} points", f.name, f.values.len()));
            }
        }
        Ok(())
    }
}

macro_rules! each_extra {
    ($values:expr, $v:ident => $body:expr) => {
        match $values {
            ExtraValues::U8($v) => ExtraValues::U8($body),
            ExtraValues::I8($v) => ExtraValues::I8($body),
            ExtraValues::U16($v) => ExtraValues::U16($body),
            ExtraValues::I16($v) => ExtraValues::I16($body),
            ExtraValues::U32($v) => ExtraValues::U32($body),
            ExtraValues::I32($v) => ExtraValues::I32($body),
            ExtraValues::U64($v) => ExtraValues::U64($body),
            ExtraValues::I64($v) => ExtraValues::I64($body),
            ExtraValues::F32($v) => ExtraValues::F32($body),
            ExtraValues::F64($v) => ExtraValues::F64($body),
        }
    };
}

impl PointChunk {
    /// A copy of the points in `range` (panics, like slice indexing, when out of bounds).
    pub fn slice(&self, range: Range<usize>) -> PointChunk {
        fn sl<T: Clone>(v: &Option<Vec<T>>, r: &Range<usize>) -> Option<Vec<T>> {
            v.as_ref().map(|v| v[r.clone()].to_vec())
        }
        PointChunk {
            positions_m: self.positions_m[range.clone()].to_vec(),
            intensity: sl(&self.intensity, &range),
            gps_time_s: sl(&self.gps_time_s, &range),
            rgb_u16: sl(&self.rgb_u16, &range),
            classification: sl(&self.classification, &range),
            return_number: sl(&self.return_number, &range),
            number_of_returns: sl(&self.number_of_returns, &range),
            extra: self
                .extra
                .iter()
                .map(|f| ExtraField {
                    name: f.name.clone(),
                    values: each_extra!(&f.values, v => v[range.clone()].to_vec()),
                    scale: f.scale,
                    offset: f.offset,
                })
                .collect(),
        }
    }

    /// Appends `more`, which must have the same fields (as the chunks of one file have); an
    /// empty chunk without fields takes `more` as it is.
    pub fn append(&mut self, more: PointChunk) -> Result<(), String> {
        if self.is_empty() && self.fields() == FieldSet::default() && self.extra.is_empty() {
            *self = more;
            return Ok(());
        }
        let names = |c: &PointChunk| c.extra.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
        if self.fields() != more.fields() || names(self) != names(&more) {
            return Err("cannot append a chunk with different fields".into());
        }
        fn cat<T>(a: &mut Option<Vec<T>>, b: Option<Vec<T>>) {
            if let (Some(a), Some(b)) = (a.as_mut(), b) {
                a.extend(b);
            }
        }
        self.positions_m.extend(more.positions_m);
        cat(&mut self.intensity, more.intensity);
        cat(&mut self.gps_time_s, more.gps_time_s);
        cat(&mut self.rgb_u16, more.rgb_u16);
        cat(&mut self.classification, more.classification);
        cat(&mut self.return_number, more.return_number);
        cat(&mut self.number_of_returns, more.number_of_returns);
        for (a, b) in self.extra.iter_mut().zip(more.extra) {
            macro_rules! ext {
                ($($v:ident),*) => {
                    match (&mut a.values, b.values) {
                        $((ExtraValues::$v(x), ExtraValues::$v(y)) => x.extend(y),)*
                        _ => return Err(format!("extra field {} changes type", a.name)),
                    }
                };
            }
            ext!(U8, I8, U16, I16, U32, I32, U64, I64, F32, F64);
        }
        Ok(())
    }
}
