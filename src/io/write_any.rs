//! One point cloud written to any format georay writes, chosen by the file's extension.

use std::path::Path;

use super::{
    write_kitti_bin, write_ply, CrsVlr, ExtraFieldSpec, ExtraType, ExtraValues, LasWriteOptions, LasWriter,
    PlyEncoding, PointChunk, PointFormat,
};
use crate::{Error, Result};

/// The LAS extra-bytes type that holds `values` unchanged, when the writer has one.
fn las_extra_type(values: &ExtraValues) -> Option<ExtraType> {
    Some(match values {
        ExtraValues::U8(_) => ExtraType::U8,
        ExtraValues::U16(_) => ExtraType::U16,
        ExtraValues::U32(_) => ExtraType::U32,
        ExtraValues::F32(_) => ExtraType::F32,
        ExtraValues::F64(_) => ExtraType::F64,
        _ => return None,
    })
}

/// The format [`write_point_cloud`] would write `path` in; an error naming the file when it writes
/// none (callers check before long work).
pub fn point_cloud_output_format(path: &Path) -> Result<PointFormat> {
    match PointFormat::from_path(path) {
        Some(PointFormat::Pcd) | None => Err(Error::Unsupported {
            path: path.into(),
            message: "point cloud output needs a .las, .laz, .ply or .bin name".into(),
        }),
        Some(f) => Ok(f),
    }
}

/// Writes `chunk` to `path` atomically, as LAS/LAZ (standard fields, the extra fields LAS extra bytes
/// can hold unchanged), binary PLY (every field) or KITTI .bin (positions and reflectance), by
/// extension. PCD is read-only here: an error names the file.
pub fn write_point_cloud(path: &Path, chunk: &PointChunk) -> Result<()> {
    write_point_cloud_with_crs(path, chunk, &[])
}

/// [`write_point_cloud`], carrying `crs_vlrs` (an input's [`super::LasInfo::crs_vlrs`]) into a
/// LAS/LAZ output; other formats have no place for them.
pub fn write_point_cloud_with_crs(path: &Path, chunk: &PointChunk, crs_vlrs: &[CrsVlr]) -> Result<()> {
    match PointFormat::from_path(path) {
        Some(PointFormat::Las | PointFormat::Laz) => {
            let mut extra_fields = Vec::new();
            for f in &chunk.extra {
                match las_extra_type(&f.values) {
                    Some(data_type) if (1..=32).contains(&f.name.len()) => extra_fields.push(ExtraFieldSpec {
                        name: f.name.clone(),
                        data_type,
                        description: String::new(),
                    }),
                    _ => tracing::warn!("{}: extra field {:?} not written (LAS type)", path.display(), f.name),
                }
            }
            let options = LasWriteOptions { extra_fields, crs_vlrs: crs_vlrs.to_vec(), ..LasWriteOptions::default() };
            let mut writer = LasWriter::create(path, options)?;
            writer.write_chunk(chunk)?;
            writer.finish().map(|_| ())
        }
        Some(PointFormat::Ply) => write_ply(path, chunk, PlyEncoding::BinaryLittleEndian),
        Some(PointFormat::KittiBin) => write_kitti_bin(path, chunk),
        Some(PointFormat::Pcd) | None => point_cloud_output_format(path).map(|_| ()),
    }
}
