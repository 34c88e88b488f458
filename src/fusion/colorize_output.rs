//! The LAS/LAZ output of colorization: its extra-bytes fields and write options, shared by
//! `georay colorize` and the shard merge so both write the same header bytes.

use crate::io::{ExtraFieldSpec, ExtraType, LasInfo, LasWriteOptions};

/// Name of the per-point extra-bytes field holding the chosen image id (u32::MAX = uncoloured).
pub const IMAGE_ID_FIELD: &str = "image_id";
/// Name of the per-point extra-bytes field holding how many images saw the point (u16).
pub const VIEW_COUNT_FIELD: &str = "view_count";

/// The write options of a colorized copy of an input with header `info` (None: not LAS/LAZ).
/// LAS input keeps its scale and offset: coordinates round-trip exactly and the header does not
/// depend on the first chunk (other inputs take the first chunk's minimum).
pub fn colorize_write_options(info: Option<&LasInfo>) -> LasWriteOptions {
    let (scale_m, offset_m) = match info {
        Some(info) => (info.scale_m, Some(info.offset_m)),
        None => (LasWriteOptions::default().scale_m, None),
    };
    LasWriteOptions {
        scale_m,
        offset_m,
        gps_time_type: info.map(|i| i.gps_time_type).unwrap_or(LasWriteOptions::default().gps_time_type),
        // The input's coordinate reference system carries over (none for non-LAS input).
        crs_vlrs: info.map(|i| i.crs_vlrs.clone()).unwrap_or_default(),
        extra_fields: vec![
            ExtraFieldSpec {
                name: IMAGE_ID_FIELD.into(),
                data_type: ExtraType::U32,
                description: "colour image (u32::MAX = none)".into(),
            },
            ExtraFieldSpec {
                name: VIEW_COUNT_FIELD.into(),
                data_type: ExtraType::U16,
                description: "images seeing the point".into(),
            },
        ],
        ..LasWriteOptions::default()
    }
}
