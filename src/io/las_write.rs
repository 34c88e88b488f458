//! LAS/LAZ writing: point format from the data, 0.001 m scale, extra-bytes fields, atomic output.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::atomic::AtomicFile;
use super::chunk::PointChunk;
use super::extra_bytes;
use super::las_encode::{encode_records, ExtraFieldSpec};
use super::las_read::{las_error, CrsVlr, GpsTimeType};

/// The `LASF_Projection` record of an OGC WKT CRS.
const WKT_RECORD_ID: u16 = 2112;
use crate::{Error, Result};

/// Options of [`LasWriter`].
#[derive(Debug, Clone, PartialEq)]
pub struct LasWriteOptions {
    /// Point format (0-3, 6-8); None picks 0/1/2/3 from the first chunk's GPS time and RGB.
    pub point_format: Option<u8>,
    /// Coordinate resolution per axis, metres.
    pub scale_m: DVec3,
    /// Coordinate offset; None uses the first chunk's minimum, floored to whole metres.
    pub offset_m: Option<DVec3>,
    /// What the GPS times written count (sets the global-encoding bit; times are not converted).
    pub gps_time_type: GpsTimeType,
    /// Extra-bytes fields to add.
    pub extra_fields: Vec<ExtraFieldSpec>,
    /// WKT CRS to record (forces LAS 1.4).
    pub wkt_crs: Option<String>,
    /// CRS records to carry over from an input ([`super::LasInfo::crs_vlrs`]); a WKT one forces
    /// LAS 1.4 and gives way to `wkt_crs` when both are set.
    pub crs_vlrs: Vec<CrsVlr>,
}

impl Default for LasWriteOptions {
    fn default() -> Self {
        Self {
            point_format: None,
            scale_m: DVec3::splat(0.001),
            offset_m: None,
            gps_time_type: GpsTimeType::WeekSeconds,
            extra_fields: Vec::new(),
            wkt_crs: None,
            crs_vlrs: Vec::new(),
        }
    }
}

/// Streams chunks into a LAS or LAZ file (by extension); the file appears at `path` on
/// [`LasWriter::finish`] and not before. Dropping the writer unfinished leaves nothing behind.
pub struct LasWriter {
    path: PathBuf,
    options: LasWriteOptions,
    compressed: bool,
    out: Option<AtomicFile>,
    writer: Option<las::Writer<BufWriter<File>>>,
    format_id: u8,
    transforms: las::Vector<las::Transform>,
    points_written: u64,
    /// LAZ: encoded records not yet handed to the compressor, fewer than one LAZ chunk
    /// ([`Self::laz_chunk_bytes`]), so every hand-over is whole chunks, which the parallel
    /// compressor compresses on all threads (a chunk straddling two hand-overs is compressed
    /// alone on the calling thread). Same bytes either way: each LAZ chunk is compressed on its own.
    pending: Vec<u8>,
    /// Bytes of one LAZ chunk of records; 0 = hand every chunk over as it comes (LAS, or LAZ
    /// with variable-size chunks).
    laz_chunk_bytes: usize,
}

impl std::fmt::Debug for LasWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LasWriter").field("path", &self.path).field("points_written", &self.points_written).finish()
    }
}

impl LasWriter {
    /// Prepares to write `path` (.las or .laz); the temporary file is made now, in its folder.
    pub fn create(path: &Path, options: LasWriteOptions) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let compressed = match ext.as_deref() {
            Some("laz") => true,
            Some("las") => false,
            _ => return Err(Error::Unsupported { path: path.into(), message: "LAS output needs .las or .laz".into() }),
        };
        if let Some(f) = options.point_format {
            if !super::SUPPORTED_POINT_FORMATS.contains(&f) {
                return Err(Error::Unsupported { path: path.into(), message: format!("writing LAS point format {f}") });
            }
        }
        if !(options.scale_m.min_element() > 0.0 && options.scale_m.is_finite()) {
            return Err(Error::InvalidInput(format!("LAS scale {:?} must be positive", options.scale_m)));
        }
        for spec in &options.extra_fields {
            if spec.name.is_empty() || spec.name.len() > 32 || spec.description.len() > 32 {
                return Err(Error::InvalidInput(format!("extra field name {:?}: 1-32 bytes expected", spec.name)));
            }
        }
        let out = AtomicFile::create(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            options,
            compressed,
            out: Some(out),
            writer: None,
            format_id: 0,
            transforms: las::Vector::default(),
            points_written: 0,
            pending: Vec::new(),
            laz_chunk_bytes: 0,
        })
    }

    /// Points written so far.
    pub fn points_written(&self) -> u64 {
        self.points_written
    }

    fn start(&mut self, first: &PointChunk) -> Result<()> {
        let opts = &self.options;
        let format_id = opts.point_format.unwrap_or(match (first.gps_time_s.is_some(), first.rgb_u16.is_some()) {
            (false, false) => 0,
            (true, false) => 1,
            (false, true) => 2,
            (true, true) => 3,
        });
        let offset_m = opts.offset_m.unwrap_or_else(|| {
            let min = first.positions_m.iter().fold(DVec3::splat(f64::INFINITY), |m, p| m.min(*p));
            if min.is_finite() {
                min.floor()
            } else {
                DVec3::ZERO
            }
        });
        let t = |s: f64, o: f64| las::Transform { scale: s, offset: o };
        self.transforms = las::Vector {
            x: t(opts.scale_m.x, offset_m.x),
            y: t(opts.scale_m.y, offset_m.y),
            z: t(opts.scale_m.z, offset_m.z),
        };
        let mut builder = las::Builder::default();
        // The creation day/year stay 0 ("unknown"): same input, same bytes, whatever the day.
        builder.date = None;
        let carried: Vec<&CrsVlr> =
            opts.crs_vlrs.iter().filter(|v| !(v.record_id == WKT_RECORD_ID && opts.wkt_crs.is_some())).collect();
        let carried_wkt = carried.iter().any(|v| v.record_id == WKT_RECORD_ID);
        let extended = format_id >= 6 || !opts.extra_fields.is_empty() || opts.wkt_crs.is_some() || carried_wkt;
        builder.version = las::Version::new(1, if extended { 4 } else { 2 });
        let mut format = las::point::Format::new(format_id).map_err(|e| las_error(&self.path, None, e))?;
        format.is_compressed = self.compressed;
        let mut descriptors = Vec::new();
        for spec in &opts.extra_fields {
            descriptors.extend_from_slice(&extra_bytes::descriptor_bytes(
                &spec.name,
                &spec.description,
                spec.data_type.las_data_type(),
            ));
            format.extra_bytes += extra_bytes::data_type_size(spec.data_type.las_data_type()).unwrap_or(0) as u16;
        }
        builder.point_format = format;
        builder.transforms = self.transforms;
        builder.gps_time_type = match opts.gps_time_type {
            GpsTimeType::WeekSeconds => las::GpsTimeType::Week,
            GpsTimeType::AdjustedStandard => las::GpsTimeType::Standard,
        };
        builder.generating_software = "georay".into();
        if !descriptors.is_empty() {
            builder.vlrs.push(las::Vlr {
                user_id: extra_bytes::USER_ID.into(),
                record_id: extra_bytes::RECORD_ID,
                description: "Extra Bytes Record".into(),
                data: descriptors,
            });
        }
        for v in carried {
            builder.has_wkt_crs |= v.record_id == WKT_RECORD_ID;
            builder.vlrs.push(las::Vlr {
                user_id: "LASF_Projection".into(),
                record_id: v.record_id,
                description: v.description.clone(),
                data: v.data.clone(),
            });
        }
        if let Some(wkt) = &opts.wkt_crs {
            let mut data = wkt.as_bytes().to_vec();
            data.push(0);
            builder.has_wkt_crs = true;
            builder.vlrs.push(las::Vlr {
                user_id: "LASF_Projection".into(),
                record_id: WKT_RECORD_ID,
                description: "OGC WKT".into(),
                data,
            });
        }
        let header = builder.into_header().map_err(|e| las_error(&self.path, None, e))?;
        let out = self.out.as_ref().ok_or_else(|| Error::InvalidInput("LAS writer already finished".into()))?;
        let file = out.try_clone_file()?;
        let writer = las::Writer::new(BufWriter::new(file), header).map_err(|e| las_error(&self.path, None, e))?;
        self.laz_chunk_bytes = match writer.header().laz_vlr() {
            Ok(vlr) if self.compressed && vlr.chunk_size() != u32::MAX => {
                vlr.chunk_size() as usize * usize::from(writer.header().point_format().len())
            }
            _ => 0,
        };
        self.writer = Some(writer);
        self.format_id = format_id;
        Ok(())
    }

    /// Appends a chunk. Fields the point format has but the chunk lacks are an error unless the
    /// format was given explicitly (then they are written as 0).
    pub fn write_chunk(&mut self, chunk: &PointChunk) -> Result<()> {
        chunk.check_lengths().map_err(Error::InvalidInput)?;
        if self.writer.is_none() {
            self.start(chunk)?;
        }
        let bytes = encode_records(
            chunk,
            self.format_id,
            &self.transforms,
            &self.options.extra_fields,
            self.options.point_format.is_some(),
            self.points_written,
        )
        .map_err(|(record, m)| Error::format(&self.path, record, m))?;
        let first = self.points_written;
        self.points_written += chunk.len() as u64;
        if self.laz_chunk_bytes == 0 {
            return self.hand_over(bytes, first);
        }
        let mut bytes = if self.pending.is_empty() {
            bytes
        } else {
            let mut joined = std::mem::take(&mut self.pending);
            joined.extend_from_slice(&bytes);
            joined
        };
        let whole = bytes.len() / self.laz_chunk_bytes * self.laz_chunk_bytes;
        self.pending = bytes.split_off(whole);
        let record_len = self.writer.as_ref().map_or(1, |w| usize::from(w.header().point_format().len()).max(1));
        let pending_records = (self.pending.len() / record_len) as u64;
        self.hand_over(bytes, self.points_written - pending_records - (whole / record_len) as u64)
    }

    /// Hands raw records (the first is record `first`) to the las writer.
    fn hand_over(&mut self, bytes: Vec<u8>, first: u64) -> Result<()> {
        let Some(writer) = self.writer.as_mut() else {
            return Ok(());
        };
        if bytes.is_empty() {
            return Ok(());
        }
        let mut pd_format = *writer.header().point_format();
        pd_format.is_compressed = false;
        let data = las::PointDataBuilder::new()
            .with_format(pd_format)
            .with_transforms(self.transforms)
            .build_from_bytes(bytes)
            .map_err(|e| las_error(&self.path, None, e))?;
        writer.write_points(&data).map_err(|e| las_error(&self.path, Some(first), e))?;
        Ok(())
    }

    /// Completes the header, closes the writer explicitly and renames the file onto `path`.
    pub fn finish(mut self) -> Result<u64> {
        if self.writer.is_none() {
            self.start(&PointChunk::default())?;
        }
        let pending = std::mem::take(&mut self.pending);
        let pending_records =
            pending.len() / self.writer.as_ref().map_or(1, |w| usize::from(w.header().point_format().len()).max(1));
        self.hand_over(pending, self.points_written - pending_records as u64)?;
        let Some(mut writer) = self.writer.take() else {
            return Ok(0);
        };
        let closed = writer.close();
        if let Err(e) = closed {
            std::mem::forget(writer); // its Drop would retry close() and panic on failure
            return Err(las_error(&self.path, None, e));
        }
        let mut inner = writer.into_inner().map_err(|e| las_error(&self.path, None, e))?;
        inner.flush().map_err(|e| Error::io(&self.path, e))?;
        drop(inner);
        if let Some(out) = self.out.take() {
            out.commit()?;
        }
        Ok(self.points_written)
    }
}

impl Drop for LasWriter {
    fn drop(&mut self) {
        if let Some(mut writer) = self.writer.take() {
            // Dropped without finish(): the output is abandoned (never renamed into place), so a
            // failed close has nothing left to spoil; finish() is where a close error is returned.
            if writer.close().is_err() {
                std::mem::forget(writer); // its Drop would retry close() and panic
            }
        }
        // `out` drops here: the temporary file is deleted, `path` untouched.
    }
}
