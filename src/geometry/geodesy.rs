//! WGS84 geodesy in f64: geodetic <-> ECEF (closed form), local ENU, UTM (proj4rs) and mapping frames.

use glam::{DMat3, DQuat, DVec3};
use proj4rs::proj::Proj;

use crate::{Error, Result};

/// WGS84 semi-major axis, metres.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS84 first eccentricity squared, `f (2 - f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// A WGS84 geodetic position: latitude and longitude in radians, ellipsoidal height in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Geodetic latitude, radians, positive north.
    pub latitude_rad: f64,
    /// Longitude, radians, positive east.
    pub longitude_rad: f64,
    /// Height above the WGS84 ellipsoid, metres.
    pub height_m: f64,
}

impl Geodetic {
    /// From radians and metres.
    pub fn new(latitude_rad: f64, longitude_rad: f64, height_m: f64) -> Self {
        Self { latitude_rad, longitude_rad, height_m }
    }

    /// From degrees and metres.
    pub fn from_degrees(latitude_deg: f64, longitude_deg: f64, height_m: f64) -> Self {
        Self::new(latitude_deg.to_radians(), longitude_deg.to_radians(), height_m)
    }
}

/// ECEF position (metres) of a geodetic position.
pub fn ecef_from_geodetic(g: Geodetic) -> DVec3 {
    let (sin_lat, cos_lat) = g.latitude_rad.sin_cos();
    let (sin_lon, cos_lon) = g.longitude_rad.sin_cos();
    let prime_vertical_m = WGS84_A_M / (1.0 - WGS84_E2 * sin_lat * sin_lat).sqrt();
    DVec3::new(
        (prime_vertical_m + g.height_m) * cos_lat * cos_lon,
        (prime_vertical_m + g.height_m) * cos_lat * sin_lon,
        (prime_vertical_m * (1.0 - WGS84_E2) + g.height_m) * sin_lat,
    )
}

/// Geodetic position of an ECEF point, closed form (Heikkinen 1982, as given by Zhu 1993), no
/// iteration; sub-millimetre from the Earth's centre region out to orbit. Undefined at the centre.
pub fn geodetic_from_ecef(ecef_m: DVec3) -> Geodetic {
    let a = WGS84_A_M;
    let b = a * (1.0 - WGS84_F);
    let e2 = WGS84_E2;
    let ep2 = (a * a - b * b) / (b * b);
    let (x, y, z) = (ecef_m.x, ecef_m.y, ecef_m.z);
    let p = x.hypot(y);
    let f = 54.0 * b * b * z * z;
    let g = p * p + (1.0 - e2) * z * z - e2 * (a * a - b * b);
    let c = e2 * e2 * f * p * p / (g * g * g);
    let s = (1.0 + c + (c * c + 2.0 * c).sqrt()).cbrt();
    let k = s + 1.0 + 1.0 / s;
    let big_p = f / (3.0 * k * k * g * g);
    let q = (1.0 + 2.0 * e2 * e2 * big_p).sqrt();
    let r0 = -(big_p * e2 * p) / (1.0 + q)
        + (0.5 * a * a * (1.0 + 1.0 / q) - big_p * (1.0 - e2) * z * z / (q * (1.0 + q)) - 0.5 * big_p * p * p)
            .max(0.0)
            .sqrt();
    let u = ((p - e2 * r0).powi(2) + z * z).sqrt();
    let v = ((p - e2 * r0).powi(2) + (1.0 - e2) * z * z).sqrt();
    let z0 = b * b * z / (a * v);
    Geodetic { latitude_rad: (z + ep2 * z0).atan2(p), longitude_rad: y.atan2(x), height_m: u * (1.0 - b * b / (a * v)) }
}

/// `ecef_from_enu` rotation at a geodetic position: its columns are east, north and up in ECEF.
pub fn ecef_from_enu_rotation(at: Geodetic) -> DMat3 {
    let (sin_lat, cos_lat) = at.latitude_rad.sin_cos();
    let (sin_lon, cos_lon) = at.longitude_rad.sin_cos();
    DMat3::from_cols(
        DVec3::new(-sin_lon, cos_lon, 0.0),
        DVec3::new(-sin_lat * cos_lon, -sin_lat * sin_lon, cos_lat),
        DVec3::new(cos_lat * cos_lon, cos_lat * sin_lon, sin_lat),
    )
}

/// A local east-north-up frame: origin at a geodetic position, axes east, north, up there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalEnu {
    /// The frame's origin.
    pub origin: Geodetic,
    origin_ecef_m: DVec3,
    ecef_from_enu: DMat3,
}

impl LocalEnu {
    /// The ENU frame about `origin`.
    pub fn new(origin: Geodetic) -> Self {
        Self { origin, origin_ecef_m: ecef_from_geodetic(origin), ecef_from_enu: ecef_from_enu_rotation(origin) }
    }

    /// ENU coordinates (metres) of an ECEF point.
    pub fn enu_from_ecef(&self, ecef_m: DVec3) -> DVec3 {
        self.ecef_from_enu.transpose() * (ecef_m - self.origin_ecef_m)
    }

    /// ECEF point of ENU coordinates.
    pub fn ecef_from_enu(&self, enu_m: DVec3) -> DVec3 {
        self.ecef_from_enu * enu_m + self.origin_ecef_m
    }

    /// ENU coordinates of a geodetic position.
    pub fn enu_from_geodetic(&self, g: Geodetic) -> DVec3 {
        self.enu_from_ecef(ecef_from_geodetic(g))
    }

    /// Geodetic position of ENU coordinates.
    pub fn geodetic_from_enu(&self, enu_m: DVec3) -> Geodetic {
        geodetic_from_ecef(self.ecef_from_enu(enu_m))
    }

    /// Rotation `this_enu_from_local_enu(at)`: the local level frame at `at` expressed in this frame
    /// (differs from identity by the angle between the two verticals, ~1 mrad per 6.4 km).
    pub fn enu_from_local_enu_rotation(&self, at: Geodetic) -> DMat3 {
        self.ecef_from_enu.transpose() * ecef_from_enu_rotation(at)
    }
}

/// A UTM zone on WGS84 through proj4rs: (easting, northing, ellipsoidal height) in metres.
#[derive(Clone)]
pub struct Utm {
    /// Zone number 1..=60.
    pub zone: u8,
    /// Northern hemisphere (false: `+south`, false northing 10 000 km).
    pub north: bool,
    geographic: Proj,
    projected: Proj,
}

impl std::fmt::Debug for Utm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Utm").field("zone", &self.zone).field("north", &self.north).finish()
    }
}

fn proj_error(what: &str, e: proj4rs::errors::Error) -> Error {
    Error::InvalidInput(format!("{what}: {e}"))
}

impl Utm {
    /// UTM zone `zone` (1..=60), northern or southern hemisphere.
    pub fn new(zone: u8, north: bool) -> Result<Self> {
        if !(1..=60).contains(&zone) {
            return Err(Error::InvalidInput(format!("UTM zone {zone} is not in 1..=60")));
        }
        let south = if north { "" } else { " +south" };
        let projected =
            Proj::from_proj_string(&format!("+proj=utm +zone={zone}{south} +datum=WGS84 +units=m +no_defs"))
                .map_err(|e| proj_error("UTM definition", e))?;
        let geographic = Proj::from_proj_string("+proj=longlat +datum=WGS84 +no_defs")
            .map_err(|e| proj_error("WGS84 definition", e))?;
        Ok(Self { zone, north, geographic, projected })
    }

    /// The standard zone of a position (with the Norway and Svalbard exceptions).
    pub fn zone_of(g: Geodetic) -> (u8, bool) {
        let lat = g.latitude_rad.to_degrees();
        let lon = (g.longitude_rad.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        let mut zone = (((lon + 180.0) / 6.0).floor() as i32 + 1).clamp(1, 60);
        if (56.0..64.0).contains(&lat) && (3.0..12.0).contains(&lon) {
            zone = 32;
        }
        if (72.0..84.0).contains(&lat) && (0.0..42.0).contains(&lon) {
            zone = if lon < 9.0 {
                31
            } else if lon < 21.0 {
                33
            } else if lon < 33.0 {
                35
            } else {
                37
            };
        }
        (zone as u8, lat >= 0.0)
    }

    /// (easting, northing, height) in metres of a geodetic position.
    pub fn from_geodetic(&self, g: Geodetic) -> Result<DVec3> {
        let mut p = (g.longitude_rad, g.latitude_rad, g.height_m);
        proj4rs::transform::transform(&self.geographic, &self.projected, &mut p)
            .map_err(|e| proj_error("UTM forward projection", e))?;
        Ok(DVec3::new(p.0, p.1, p.2))
    }

    /// Geodetic position of (easting, northing, height).
    pub fn to_geodetic(&self, utm_m: DVec3) -> Result<Geodetic> {
        let mut p = (utm_m.x, utm_m.y, utm_m.z);
        proj4rs::transform::transform(&self.projected, &self.geographic, &mut p)
            .map_err(|e| proj_error("UTM inverse projection", e))?;
        Ok(Geodetic::new(p.1, p.0, p.2))
    }

    /// Meridian convergence at `g`, radians: the grid azimuth of true north, clockwise from grid
    /// north (`true_north_in_grid = (sin c, cos c)`), so `grid_azimuth = true_azimuth + c`; negative
    /// east of the central meridian in the northern hemisphere (grid north lies east of true north). Measured on the projection itself
    /// (central difference over 2e-7 rad of latitude, ~1.3 m), so it carries the full ellipsoidal
    /// formula; UTM is conformal, so this one angle is the whole horizontal rotation.
    pub fn convergence_rad(&self, g: Geodetic) -> Result<f64> {
        let step_rad = 1e-7;
        let south = self.from_geodetic(Geodetic { latitude_rad: g.latitude_rad - step_rad, ..g })?;
        let north = self.from_geodetic(Geodetic { latitude_rad: g.latitude_rad + step_rad, ..g })?;
        let d = north - south;
        Ok(d.x.atan2(d.y))
    }

    /// Rotation `grid_from_enu` at `g`: a rotation about up taking local ENU axes to the grid's
    /// (easting, northing, up) axes.
    pub fn grid_from_enu_rotation(&self, g: Geodetic) -> Result<DQuat> {
        // True north (ENU y) appears at azimuth c in the grid: a rotation of -c about up.
        Ok(DQuat::from_rotation_z(-self.convergence_rad(g)?))
    }
}

/// The mapping frame a georeferenced trajectory is expressed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MappingFrame {
    /// Local ENU about a geodetic origin (metres; axes east, north, up at the origin).
    LocalEnu { origin: Geodetic },
    /// Earth-centred, Earth-fixed WGS84 (metres).
    Ecef,
    /// UTM (easting, northing, ellipsoidal height), WGS84.
    Utm { zone: u8, north: bool },
}

/// A [`MappingFrame`] made ready to convert many positions (proj definitions parsed once).
#[derive(Debug, Clone)]
pub enum MappingFrameConverter {
    /// See [`MappingFrame::LocalEnu`].
    LocalEnu(LocalEnu),
    /// See [`MappingFrame::Ecef`].
    Ecef,
    /// See [`MappingFrame::Utm`].
    Utm(Box<Utm>),
}

impl MappingFrameConverter {
    /// Prepare `frame`.
    pub fn new(frame: MappingFrame) -> Result<Self> {
        Ok(match frame {
            MappingFrame::LocalEnu { origin } => Self::LocalEnu(LocalEnu::new(origin)),
            MappingFrame::Ecef => Self::Ecef,
            MappingFrame::Utm { zone, north } => Self::Utm(Box::new(Utm::new(zone, north)?)),
        })
    }

    /// Mapping-frame coordinates of a geodetic position.
    pub fn world_from_geodetic(&self, g: Geodetic) -> Result<DVec3> {
        match self {
            Self::LocalEnu(enu) => Ok(enu.enu_from_geodetic(g)),
            Self::Ecef => Ok(ecef_from_geodetic(g)),
            Self::Utm(utm) => utm.from_geodetic(g),
        }
    }

    /// Rotation `world_from_enu(g)`: the local level ENU frame at `g` expressed in the mapping frame.
    pub fn world_from_enu_rotation(&self, g: Geodetic) -> Result<DQuat> {
        match self {
            Self::LocalEnu(enu) => Ok(DQuat::from_mat3(&enu.enu_from_local_enu_rotation(g))),
            Self::Ecef => Ok(DQuat::from_mat3(&ecef_from_enu_rotation(g))),
            Self::Utm(utm) => utm.grid_from_enu_rotation(g),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// pyproj 3.7.2 / PROJ 9.5.1 values; regenerate with tests/data/geodesy/make_fixtures.py.
    const FIXTURE: &str = include_str!("../../tests/data/geodesy/geodesy.json");
    /// The design asks for 1 mm; measured here at most 2.1e-9 m (ENU), so a micrometre bound.
    const MM: f64 = 1e-6;

    fn points() -> Vec<serde_json::Value> {
        let v: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
        v["points"].as_array().unwrap().clone()
    }

    fn vec3(v: &serde_json::Value) -> DVec3 {
        DVec3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap_or(0.0))
    }

    fn geodetic(p: &serde_json::Value) -> Geodetic {
        Geodetic::from_degrees(
            p["lat_deg"].as_f64().unwrap(),
            p["lon_deg"].as_f64().unwrap(),
            p["h_m"].as_f64().unwrap(),
        )
    }

    #[test]
    fn ecef_matches_pyproj_to_the_millimetre_both_ways() {
        for p in points() {
            let g = geodetic(&p);
            let expected = vec3(&p["ecef_m"]);
            let ecef = ecef_from_geodetic(g);
            assert!((ecef - expected).length() < MM, "{}: forward off by {} m", p["name"], (ecef - expected).length());
            let back = geodetic_from_ecef(expected);
            let back_ecef = ecef_from_geodetic(back);
            assert!(
                (back_ecef - expected).length() < MM,
                "{}: inverse off by {} m",
                p["name"],
                (back_ecef - expected).length()
            );
            assert!(
                (back.height_m - g.height_m).abs() < MM,
                "{}: height {} vs {}",
                p["name"],
                back.height_m,
                g.height_m
            );
        }
    }

    #[test]
    fn utm_matches_pyproj_to_the_millimetre() {
        for p in points() {
            let g = geodetic(&p);
            let zone = p["utm_zone"].as_u64().unwrap() as u8;
            let north = p["utm_north"].as_bool().unwrap();
            assert_eq!(Utm::zone_of(g), (zone, north), "{}", p["name"]);
            let utm = Utm::new(zone, north).unwrap();
            let en = utm.from_geodetic(g).unwrap();
            let expected = vec3(&p["utm_m"]);
            let d = (en.truncate() - expected.truncate()).length();
            assert!(d < MM, "{}: UTM off by {d} m", p["name"]);
            assert_eq!(en.z, g.height_m);
            let back = utm.to_geodetic(en).unwrap();
            let d_back = (ecef_from_geodetic(back) - ecef_from_geodetic(g)).length();
            assert!(d_back < MM, "{}: UTM inverse off by {d_back} m", p["name"]);
            // PROJ's meridian convergence is the angle from true north to grid north: ours with
            // the opposite sign (grid azimuth of true north).
            let proj_deg = p["meridian_convergence_deg"].as_f64().unwrap();
            let ours = utm.convergence_rad(g).unwrap();
            assert!(
                (ours + proj_deg.to_radians()).abs() < 1e-8,
                "{}: convergence {ours} vs -{proj_deg} deg",
                p["name"]
            );
        }
    }

    #[test]
    fn enu_matches_pyproj_topocentric_to_the_millimetre() {
        let v: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
        let o = &v["enu_origin_lat_lon_h"];
        let enu = LocalEnu::new(Geodetic::from_degrees(
            o[0].as_f64().unwrap(),
            o[1].as_f64().unwrap(),
            o[2].as_f64().unwrap(),
        ));
        for p in points() {
            let got = enu.enu_from_geodetic(geodetic(&p));
            let d = (got - vec3(&p["enu_m"])).length();
            assert!(d < MM, "{}: ENU off by {d} m", p["name"]);
            let back = enu.ecef_from_enu(got);
            assert!((back - vec3(&p["ecef_m"])).length() < MM);
        }
    }

    #[test]
    fn world_from_enu_rotations_are_consistent() {
        let g = Geodetic::from_degrees(44.05, -123.07, 130.0);
        // ECEF: ENU up is the ellipsoid normal.
        let ecef = MappingFrameConverter::new(MappingFrame::Ecef).unwrap();
        let up = ecef.world_from_enu_rotation(g).unwrap() * DVec3::Z;
        let step = ecef_from_geodetic(Geodetic { height_m: g.height_m + 1.0, ..g }) - ecef_from_geodetic(g);
        assert!((up - step).length() < 1e-9);
        // UTM: a 1 m step east on the ground maps to the rotated grid direction.
        let utm = MappingFrameConverter::new(MappingFrame::Utm { zone: 10, north: true }).unwrap();
        let r = utm.world_from_enu_rotation(g).unwrap();
        let north_step = utm.world_from_geodetic(Geodetic { latitude_rad: g.latitude_rad + 1e-6, ..g }).unwrap()
            - utm.world_from_geodetic(g).unwrap();
        let predicted = r * DVec3::Y;
        assert!(predicted.truncate().normalize().dot(north_step.truncate().normalize()) > 1.0 - 1e-12);
    }
}
