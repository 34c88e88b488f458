//! The object map's files: observations.csv (every detection), objects.csv (the map), objects.geojson
//! (WGS84 lon/lat through the project's geodesy), summary.json.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::object_map::MapObject;
use super::observe::{Frames, Observation};
use crate::geometry::geodesy::{geodetic_from_ecef, Geodetic, LocalEnu, MappingFrame, Utm};
use crate::io::write_bytes_atomically;
use crate::Result;

/// World (mapping-frame) positions to WGS84, as the frame defines them.
pub enum GeodeticFromWorld {
    LocalEnu(LocalEnu),
    Ecef,
    Utm(Box<Utm>),
}

impl GeodeticFromWorld {
    /// Prepare the conversion of `frame`.
    pub fn new(frame: MappingFrame) -> Result<Self> {
        Ok(match frame {
            MappingFrame::LocalEnu { origin } => Self::LocalEnu(LocalEnu::new(origin)),
            MappingFrame::Ecef => Self::Ecef,
            MappingFrame::Utm { zone, north } => Self::Utm(Box::new(Utm::new(zone, north)?)),
        })
    }

    /// The geodetic position of a mapping-frame point.
    pub fn geodetic(&self, world: DVec3) -> Result<Geodetic> {
        match self {
            Self::LocalEnu(enu) => Ok(enu.geodetic_from_enu(world)),
            Self::Ecef => Ok(geodetic_from_ecef(world)),
            Self::Utm(utm) => utm.to_geodetic(world),
        }
    }
}

fn xyz(p: Option<DVec3>) -> String {
    p.map_or(",,".into(), |p| format!("{:.4},{:.4},{:.4}", p.x, p.y, p.z))
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// observations.csv: one line per detection (empty position fields = no LiDAR support).
pub fn observations_csv(observations: &[Observation]) -> String {
    let mut s = String::from(
        "camera,image,frame,time_s,class,confidence,x1,y1,x2,y2,status,points_in_region,points_kept,depth_m,\
         lidar_x,lidar_y,lidar_z,camera_x,camera_y,camera_z,world_x,world_y,world_z,\
         corrected_lidar_x,corrected_lidar_y,corrected_lidar_z,corrected_camera_x,corrected_camera_y,\
         corrected_camera_z,corrected_world_x,corrected_world_y,corrected_world_z,reason,support_window_s\n",
    );
    for o in observations {
        let b = o.box_px;
        let f = |frames: Option<Frames>, pick: fn(&Frames) -> DVec3| xyz(frames.as_ref().map(pick));
        let _ = writeln!(
            s,
            "{},{},{},{:.6},{},{:.4},{:.2},{:.2},{:.2},{:.2},{},{},{},{},{},{},{},{},{},{},{},{}",
            quote(&o.camera),
            quote(&o.image),
            quote(&o.frame),
            o.time_s,
            quote(&o.class),
            o.confidence,
            b[0],
            b[1],
            b[2],
            b[3],
            if o.raw.is_some() { "ok" } else { "no_lidar_support" },
            o.points_in_region,
            o.points_kept,
            o.depth_m.map_or(String::new(), |d| format!("{d:.4}")),
            f(o.raw, |f| f.lidar),
            f(o.raw, |f| f.camera),
            f(o.raw, |f| f.world),
            f(o.corrected, |f| f.lidar),
            f(o.corrected, |f| f.camera),
            f(o.corrected, |f| f.world),
            quote(o.no_support.as_deref().unwrap_or("")),
            o.support_window_s.map_or(String::new(), |w| format!("{w}")),
        );
    }
    s
}

/// objects.csv: one line per merged object (confirmed or not).
pub fn objects_csv(objects: &[MapObject], geo: Option<&GeodeticFromWorld>) -> Result<String> {
    let mut s = String::from(
        "id,class,x,y,z,lon_deg,lat_deg,height_m,observations,spread_m,first_time_s,last_time_s,mean_confidence,confirmed\n",
    );
    for o in objects {
        let p = o.position_world;
        let g = geo.map(|g| g.geodetic(p)).transpose()?;
        let ll = g.map_or(",,".into(), |g| {
            format!("{:.9},{:.9},{:.4}", g.longitude_rad.to_degrees(), g.latitude_rad.to_degrees(), g.height_m)
        });
        let _ = writeln!(
            s,
            "{},{},{:.4},{:.4},{:.4},{ll},{},{:.4},{:.6},{:.6},{:.4},{}",
            o.id,
            quote(&o.class),
            p.x,
            p.y,
            p.z,
            o.observations,
            o.spread_m,
            o.first_time_s,
            o.last_time_s,
            o.mean_confidence,
            o.confirmed
        );
    }
    Ok(s)
}

/// objects.geojson: the confirmed objects as RFC 7946 Points (WGS84 lon, lat, ellipsoidal height).
pub fn objects_geojson(objects: &[MapObject], geo: &GeodeticFromWorld) -> Result<String> {
    let mut features = Vec::new();
    for o in objects.iter().filter(|o| o.confirmed) {
        let g = geo.geodetic(o.position_world)?;
        features.push(serde_json::json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [
                (g.longitude_rad.to_degrees() * 1e9).round() / 1e9,
                (g.latitude_rad.to_degrees() * 1e9).round() / 1e9,
                (g.height_m * 1e4).round() / 1e4]},
            "properties": {
                "id": o.id, "class": o.class, "observations": o.observations,
                "spread_m": (o.spread_m * 1e4).round() / 1e4,
                "first_time_s": o.first_time_s, "last_time_s": o.last_time_s,
                "mapping_frame_xyz": [o.position_world.x, o.position_world.y, o.position_world.z],
            }
        }));
    }
    let value = serde_json::json!({"type": "FeatureCollection", "features": features});
    serde_json::to_string_pretty(&value)
        .map_err(|e| crate::Error::InvalidInput(format!("cannot serialise the GeoJSON: {e}")))
}

/// Write `text` to `dir/name` atomically.
pub fn write_text(dir: &Path, name: &str, text: &str) -> Result<std::path::PathBuf> {
    let path = dir.join(name);
    write_bytes_atomically(&path, text.as_bytes())?;
    Ok(path)
}
