//! `inspect` of point clouds: counts, bounds, fields, GPS time span, LAS header facts and record checks.

use std::collections::BTreeMap;
use std::path::Path;

use glam::DVec3;
use serde_json::{json, Value};

use super::summary::Summary;
use crate::io::{self, GpsTimeType, LasInfo, PointReader, DEFAULT_CHUNK_POINTS};
use crate::Result;

/// Seconds in a GPS week: week-seconds times are below it.
const GPS_WEEK_S: f64 = 604_800.0;

fn v3(v: DVec3) -> Value {
    json!([v.x, v.y, v.z])
}

#[derive(Default)]
struct Stats {
    count: u64,
    min: Option<DVec3>,
    max: Option<DVec3>,
    gps: Option<(f64, f64)>,
    return_zero: u64,
    return_beyond_count: u64,
    outside_header_bounds: u64,
    classes: BTreeMap<u8, u64>,
}

pub(super) fn inspect_point_cloud(path: &Path) -> Result<Summary> {
    let mut reader = io::open_point_cloud(path)?;
    let las = reader.las_info().cloned();
    let stats = scan(&mut reader, las.as_ref())?;
    let mut facts = BTreeMap::new();
    facts.insert("point_count".into(), json!(stats.count));
    if let (Some(min), Some(max)) = (stats.min, stats.max) {
        facts.insert("bounds_min_m".into(), v3(min));
        facts.insert("bounds_max_m".into(), v3(max));
    }
    let f = reader.fields();
    let mut fields = vec!["x", "y", "z"];
    for (has, name) in [
        (f.intensity, "intensity"),
        (f.gps_time, "gps_time"),
        (f.rgb, "rgb"),
        (f.classification, "classification"),
        (f.returns, "returns"),
    ] {
        if has {
            fields.push(name);
        }
    }
    facts.insert("fields".into(), json!(fields));
    facts.insert("extra_fields".into(), json!(reader.extra_field_names()));
    if let Some((t0, t1)) = stats.gps {
        facts.insert("gps_time_span_s".into(), json!([t0, t1]));
    }
    let format = match (&las, reader.format()) {
        (Some(info), _) => {
            add_las_facts(&mut facts, info, &stats);
            format!(
                "{} {}.{} (point format {})",
                if info.compressed { "LAZ" } else { "LAS" },
                info.version.0,
                info.version.1,
                info.point_format_id
            )
        }
        (None, io::PointFormat::Ply) => "PLY".into(),
        (None, io::PointFormat::Pcd) => "PCD".into(),
        (None, _) => "KITTI Velodyne .bin".into(),
    };
    if las.is_none() {
        facts.insert("non_finite_points_skipped".into(), json!(reader.non_finite_skipped()));
    }
    Ok(Summary { path: path.to_path_buf(), format, facts })
}

fn scan(reader: &mut PointReader, las: Option<&LasInfo>) -> Result<Stats> {
    let mut s = Stats::default();
    // Header bounds are rounded to the scale: allow half a step.
    let slack = las.map_or(DVec3::ZERO, |i| i.scale_m * 0.5 + DVec3::splat(1e-9));
    while let Some(c) = reader.next_chunk(DEFAULT_CHUNK_POINTS)? {
        s.count += c.len() as u64;
        for p in &c.positions_m {
            s.min = Some(s.min.map_or(*p, |m| m.min(*p)));
            s.max = Some(s.max.map_or(*p, |m| m.max(*p)));
            if let Some(info) = las {
                if p.cmplt(info.bounds_min_m - slack).any() || p.cmpgt(info.bounds_max_m + slack).any() {
                    s.outside_header_bounds += 1;
                }
            }
        }
        if let Some(g) = &c.gps_time_s {
            for &t in g {
                s.gps = Some(s.gps.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
            }
        }
        if let (Some(r), Some(n)) = (&c.return_number, &c.number_of_returns) {
            for (&r, &n) in r.iter().zip(n) {
                s.return_zero += u64::from(r == 0);
                s.return_beyond_count += u64::from(r > n);
            }
        }
        if let Some(cl) = &c.classification {
            for &k in cl {
                *s.classes.entry(k).or_default() += 1;
            }
        }
    }
    Ok(s)
}

fn add_las_facts(facts: &mut BTreeMap<String, Value>, info: &LasInfo, s: &Stats) {
    facts.insert("las_version".into(), json!(format!("{}.{}", info.version.0, info.version.1)));
    facts.insert("las_point_format".into(), json!(info.point_format_id));
    facts.insert("las_record_length_bytes".into(), json!(info.record_len));
    facts.insert("las_scale_m".into(), v3(info.scale_m));
    facts.insert("las_offset_m".into(), v3(info.offset_m));
    facts.insert("las_header_bounds_min_m".into(), v3(info.bounds_min_m));
    facts.insert("las_header_bounds_max_m".into(), v3(info.bounds_max_m));
    facts.insert("las_generating_software".into(), json!(info.generating_software));
    let gps_type = match info.gps_time_type {
        GpsTimeType::WeekSeconds => "GPS week seconds",
        GpsTimeType::AdjustedStandard => "adjusted standard GPS time",
    };
    facts.insert("gps_time_type".into(), json!(gps_type));
    let vlrs: Vec<Value> = info
        .vlrs
        .iter()
        .map(|v| json!({"user_id": v.user_id, "record_id": v.record_id, "description": v.description, "bytes": v.data_len, "extended": v.extended}))
        .collect();
    facts.insert("las_vlrs".into(), Value::Array(vlrs));
    let crs = match (info.has_wkt_crs, info.has_geotiff_crs) {
        (true, true) => "WKT and GeoTIFF VLRs",
        (true, false) => "WKT VLR",
        (false, true) => "GeoTIFF VLRs",
        (false, false) => "none",
    };
    facts.insert("crs".into(), json!(crs));
    let classes: BTreeMap<String, u64> = s.classes.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    facts.insert("classification_counts".into(), json!(classes));
    let mut warnings = Vec::new();
    if s.count != info.point_count {
        warnings.push(format!("header count {} but {} points read", info.point_count, s.count));
    }
    if s.outside_header_bounds > 0 {
        warnings.push(format!("{} points outside the header bounds", s.outside_header_bounds));
    }
    if s.return_zero > 0 {
        warnings.push(format!("{} points with return number 0", s.return_zero));
    }
    if s.return_beyond_count > 0 {
        warnings.push(format!("{} points with return number > number of returns", s.return_beyond_count));
    }
    if let Some((t0, t1)) = s.gps {
        if info.gps_time_type == GpsTimeType::WeekSeconds && (t0 < 0.0 || t1 >= GPS_WEEK_S) {
            warnings.push(format!(
                "GPS times {t0:.3}..{t1:.3} s do not fit a week ({GPS_WEEK_S} s) though the global encoding says week seconds"
            ));
        }
    }
    facts.insert(
        "point_record_checks".into(),
        json!(if warnings.is_empty() { vec!["ok".to_string()] } else { warnings }),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inspect::inspect;
    use crate::io::{LasWriteOptions, LasWriter, PointChunk};

    #[test]
    fn inspect_las_reports_count_bounds_and_week_overflow() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.las");
        let chunk = PointChunk {
            positions_m: vec![DVec3::new(1.0, 2.0, 3.0), DVec3::new(4.0, 5.0, 6.5)],
            gps_time_s: Some(vec![10.0, GPS_WEEK_S + 1.0]),
            ..PointChunk::default()
        };
        let mut w = LasWriter::create(&path, LasWriteOptions::default()).unwrap();
        w.write_chunk(&chunk).unwrap();
        w.finish().unwrap();
        let s = inspect(&path).unwrap();
        assert_eq!(s.format, "LAS 1.2 (point format 1)");
        assert_eq!(s.facts["point_count"], json!(2));
        assert_eq!(s.facts["bounds_max_m"], json!([4.0, 5.0, 6.5]));
        assert!(s.facts["point_record_checks"][0].as_str().unwrap().contains("do not fit a week"));
        let text = s.to_text();
        assert!(text.lines().any(|l| l.starts_with("point_count") && l.ends_with("  2")), "{text}");
    }
}
