//! The LAS/LAZ output of colorization: its extra-bytes fields and write options, shared by
//! `georay colorize` and the shard merge so both write the same header bytes.

use super::colorize_blend::{rgb_u16_of, NearestViews, PointColor, UNCOLORED_IMAGE_ID};
use crate::io::{ExtraField, ExtraFieldSpec, ExtraType, ExtraValues, LasInfo, LasWriteOptions, PointChunk};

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

/// `cur` with its colours, image ids and view counts: `colors` (and `views`, empty unless the
/// policy is the medoid) are in binned order, `order[j]` being the chunk index of entry j.
/// Uncoloured points keep the input's RGB where it has one, else `uncolored_rgb`. Also returns
/// how many points were coloured.
pub(super) fn colored_chunk(
    mut cur: PointChunk,
    order: &[u32],
    colors: &[PointColor],
    views: &[NearestViews],
    uncolored_rgb: [u8; 3],
) -> (PointChunk, u64) {
    let n = cur.len();
    let fallback = uncolored_rgb.map(|c| u16::from(c) * 257);
    let mut rgb: Vec<[u16; 3]> = cur.rgb_u16.take().unwrap_or_else(|| vec![fallback; n]);
    let (mut image_id, mut view_count) = (vec![UNCOLORED_IMAGE_ID; n], vec![0u16; n]);
    for (j, (&i, c)) in order.iter().zip(colors).enumerate() {
        let i = i as usize;
        view_count[i] = c.view_count;
        let chosen = match views.get(j).and_then(NearestViews::medoid) {
            Some((id, medoid_rgb)) => Some((id, rgb_u16_of(medoid_rgb))),
            None => c.is_colored().then(|| (c.image_id, c.rgb_u16())),
        };
        if let Some((id, color)) = chosen {
            (image_id[i], rgb[i]) = (id, color);
        }
    }
    let colored = image_id.iter().filter(|&&id| id != UNCOLORED_IMAGE_ID).count() as u64;
    cur.rgb_u16 = Some(rgb);
    cur.extra.retain(|f| f.name != IMAGE_ID_FIELD && f.name != VIEW_COUNT_FIELD);
    cur.extra.push(ExtraField::new(IMAGE_ID_FIELD, ExtraValues::U32(image_id)));
    cur.extra.push(ExtraField::new(VIEW_COUNT_FIELD, ExtraValues::U16(view_count)));
    (cur, colored)
}
