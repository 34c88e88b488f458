//! LAS/LAZ reading against laspy's facts about the shared PDAL samples (round trips: io_formats).

use std::path::Path;

use georay::io::{open_point_cloud, GpsTimeType, LasReader, PointChunk};
use glam::DVec3;

use crate::common::{fixture, shared_data};

/// laspy prints coordinates as scaled f64; both sides compute raw * scale + offset, and
/// serde_json's default float parsing may be off by an ulp.
const COORD_TOL_M: f64 = 1e-9;
/// GPS times go through JSON too (an ulp at 8e7 s is 1.5e-8 s).
const GPS_TOL_S: f64 = 1e-7;

fn close3(a: DVec3, b: DVec3) -> bool {
    (a - b).abs().max_element() < COORD_TOL_M
}

fn facts() -> serde_json::Value {
    let text = std::fs::read_to_string(fixture("io/laspy_facts.json")).expect("laspy_facts.json");
    serde_json::from_str(&text).expect("valid JSON")
}

fn read_all(path: &Path, chunk_points: usize) -> (LasReader, PointChunk) {
    let mut r = LasReader::open(path).unwrap_or_else(|e| panic!("{e}"));
    let mut all = PointChunk::default();
    while let Some(c) = r.next_chunk(chunk_points).unwrap_or_else(|e| panic!("{e}")) {
        assert!(c.len() <= chunk_points, "chunk of {} > {chunk_points}", c.len());
        all.append(c).unwrap();
    }
    (r, all)
}

fn raw_sum(values: impl Iterator<Item = f64>, scale: f64, offset: f64) -> i64 {
    values.map(|v| ((v - offset) / scale).round() as i64).sum()
}

#[test]
fn io_las_every_shared_file_matches_laspy() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else {
        return;
    };
    let facts = facts();
    let files = facts["files"].as_object().unwrap();
    assert_eq!(files.len(), 8, "laspy facts cover the 8 shared files");
    for (name, f) in files {
        let path = dir.join("las").join(name);
        // 997 points per chunk: not a divisor of any count, so the last chunk is partial.
        let (reader, all) = read_all(&path, 997);
        let info = reader.info();
        let ctx = name;
        assert_eq!(f["point_count"].as_u64().unwrap(), info.point_count, "{ctx}: count");
        assert_eq!(all.len() as u64, info.point_count, "{ctx}: points read");
        assert_eq!(f["point_format"].as_u64().unwrap(), u64::from(info.point_format_id), "{ctx}");
        assert_eq!(f["version"].as_str().unwrap(), format!("{}.{}", info.version.0, info.version.1), "{ctx}");
        let v3 = |k: &str| {
            let a = f[k].as_array().unwrap();
            DVec3::new(a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap())
        };
        assert_eq!(v3("scale"), info.scale_m, "{ctx}: scale");
        assert_eq!(v3("offset"), info.offset_m, "{ctx}: offset");
        assert!(close3(v3("header_min"), info.bounds_min_m), "{ctx}: header min {}", info.bounds_min_m);
        assert!(close3(v3("header_max"), info.bounds_max_m), "{ctx}: header max {}", info.bounds_max_m);
        let min = all.positions_m.iter().fold(DVec3::splat(f64::INFINITY), |m, p| m.min(*p));
        let max = all.positions_m.iter().fold(DVec3::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
        assert!((min - v3("min")).abs().max_element() < COORD_TOL_M, "{ctx}: min {min} vs laspy");
        assert!((max - v3("max")).abs().max_element() < COORD_TOL_M, "{ctx}: max {max} vs laspy");
        let (s, o) = (info.scale_m, info.offset_m);
        assert_eq!(
            raw_sum(all.positions_m.iter().map(|p| p.x), s.x, o.x),
            f["sum_raw_x"].as_i64().unwrap(),
            "{ctx}: X"
        );
        assert_eq!(
            raw_sum(all.positions_m.iter().map(|p| p.y), s.y, o.y),
            f["sum_raw_y"].as_i64().unwrap(),
            "{ctx}: Y"
        );
        assert_eq!(
            raw_sum(all.positions_m.iter().map(|p| p.z), s.z, o.z),
            f["sum_raw_z"].as_i64().unwrap(),
            "{ctx}: Z"
        );
        let sum = |v: &Option<Vec<_>>| v.as_ref().unwrap().iter().map(|&x: &u8| i64::from(x)).sum::<i64>();
        let isum: i64 = all.intensity.as_ref().unwrap().iter().map(|&x| i64::from(x)).sum();
        assert_eq!(isum, f["sum_intensity"].as_i64().unwrap(), "{ctx}: intensity");
        assert_eq!(sum(&all.classification), f["sum_classification"].as_i64().unwrap(), "{ctx}: class");
        assert_eq!(sum(&all.return_number), f["sum_return_number"].as_i64().unwrap(), "{ctx}: returns");
        assert_eq!(
            f["gps_time_standard"].as_bool().unwrap(),
            info.gps_time_type == GpsTimeType::AdjustedStandard,
            "{ctx}: global encoding"
        );
        if let Some(tmin) = f.get("gps_time_min") {
            let g = all.gps_time_s.as_ref().unwrap();
            let lo = g.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!((lo - tmin.as_f64().unwrap()).abs() < GPS_TOL_S, "{ctx}: gps min {lo}");
            assert!((hi - f["gps_time_max"].as_f64().unwrap()).abs() < GPS_TOL_S, "{ctx}: gps max {hi}");
        }
        if let Some(rgb) = f.get("sum_rgb") {
            let s: i64 = all.rgb_u16.as_ref().unwrap().iter().flatten().map(|&c| i64::from(c)).sum();
            assert_eq!(s, rgb.as_i64().unwrap(), "{ctx}: rgb sum");
        }
        let vlrs: Vec<(String, u64)> =
            info.vlrs.iter().filter(|v| !v.extended).map(|v| (v.user_id.clone(), u64::from(v.record_id))).collect();
        let expected: Vec<(String, u64)> = f["vlrs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v[0].as_str().unwrap().to_string(), v[1].as_u64().unwrap()))
            .filter(|(u, r)| !(u == "laszip encoded" && *r == 22204))
            .collect();
        let ours: Vec<_> = vlrs.into_iter().filter(|(u, r)| !(u == "laszip encoded" && *r == 22204)).collect();
        assert_eq!(ours, expected, "{ctx}: VLRs");
        for (i, rec) in f["first_records"].as_array().unwrap().iter().enumerate() {
            let p = all.positions_m[i];
            let want = DVec3::new(rec["x"].as_f64().unwrap(), rec["y"].as_f64().unwrap(), rec["z"].as_f64().unwrap());
            assert!((p - want).abs().max_element() < COORD_TOL_M, "{ctx} record {i}: {p} vs {want}");
            assert_eq!(u64::from(all.intensity.as_ref().unwrap()[i]), rec["intensity"].as_u64().unwrap(), "{ctx} {i}");
            assert_eq!(u64::from(all.classification.as_ref().unwrap()[i]), rec["classification"].as_u64().unwrap());
            assert_eq!(u64::from(all.return_number.as_ref().unwrap()[i]), rec["return_number"].as_u64().unwrap());
            if let Some(g) = rec.get("gps_time") {
                let t = all.gps_time_s.as_ref().unwrap()[i];
                assert!((t - g.as_f64().unwrap()).abs() < GPS_TOL_S, "{ctx} {i}: gps {t}");
            }
            if let Some(c) = rec.get("rgb") {
                let c: Vec<u16> = c.as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u16).collect();
                assert_eq!(all.rgb_u16.as_ref().unwrap()[i].to_vec(), c, "{ctx} {i}: rgb");
            }
        }
    }
}

#[test]
fn io_las_extra_bytes_of_shared_file_match_laspy() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else {
        return;
    };
    let facts = facts();
    let f = &facts["files"]["extrabytes.las"];
    let mut r = open_point_cloud(&dir.join("las/extrabytes.las")).unwrap();
    let chunk = r.next_chunk(10).unwrap().unwrap();
    let names: Vec<String> = r.las_info().unwrap().extra_bytes.iter().map(|d| d.name.clone()).collect();
    let want: Vec<String> = f["extra_dims"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().into()).collect();
    assert_eq!(names, want);
    for (i, rec) in f["first_records"].as_array().unwrap().iter().enumerate() {
        for (name, v) in rec["extra_raw"].as_object().unwrap() {
            let values: Vec<f64> = match v.as_array() {
                Some(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
                None => vec![v.as_f64().unwrap()],
            };
            if values.len() == 1 {
                let field = chunk.extra_field(name).unwrap_or_else(|| panic!("field {name}"));
                assert_eq!(field.values.get_f64(i), Some(values[0]), "{name} record {i}");
            } else if let Some(first) = chunk.extra_field(&format!("{name}[0]")) {
                for (j, want) in values.iter().enumerate() {
                    let field = chunk.extra_field(&format!("{name}[{j}]")).unwrap();
                    assert_eq!(field.values.get_f64(i), Some(*want), "{name}[{j}] record {i}");
                }
                let _ = first;
            } // type-0 opaque fields (laspy shows them as byte arrays) are not decoded
        }
    }
}

#[test]
fn io_las_and_laz_of_autzen_read_identically() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else {
        return;
    };
    for stem in ["autzen_trim", "simple"] {
        let (_, las) = read_all(&dir.join(format!("las/{stem}.las")), 50_000);
        let (lr, laz) = read_all(&dir.join(format!("las/{stem}.laz")), 33_333);
        assert!(lr.info().compressed);
        assert_eq!(las.positions_m, laz.positions_m, "{stem}: positions");
        assert_eq!(las.intensity, laz.intensity, "{stem}: intensity");
        assert_eq!(las.gps_time_s, laz.gps_time_s, "{stem}: gps");
        assert_eq!(las.rgb_u16, laz.rgb_u16, "{stem}: rgb");
        assert_eq!(las.classification, laz.classification, "{stem}: class");
        assert_eq!(las.return_number, laz.return_number, "{stem}: returns");
        assert_eq!(las.extra, laz.extra, "{stem}: extra");
    }
}
