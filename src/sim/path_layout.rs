//! Street furniture laid along any path, deterministic from a seed: road and kerbed sidewalks,
//! facades with gaps, setbacks and varied heights, poles, trees, parked cars, and degraded
//! stretches (a featureless tunnel, an open field). Objects are kept clear of every pass of the
//! path (crossings, loops) and of each other.

use std::collections::{HashMap, HashSet};

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::materials::{self as mat, Material, Pattern};
use super::noise::uniform;
use super::path_index::PathIndex;
use super::path_scene::{PathScene, PlacedObject, RoadPaint};
use super::primitives::Shape;
use super::scene::ObjectKind;

/// What a degraded stretch is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum DegradeKind {
    /// Smooth walls and ceiling, nothing along the axis: ICP is unconstrained along the road.
    Tunnel,
    /// Ground only (no object within the stretch).
    Field,
}

/// A degraded stretch of the drive, stations in metres from the drive's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DegradedStretch {
    pub kind: DegradeKind,
    pub station_m: [f64; 2],
}

/// Street cross-section and layout switches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathLayoutConfig {
    pub seed: u64,
    /// Half width of the asphalt (the path is its centre), metres.
    pub road_half_width_m: f64,
    pub sidewalk_width_m: f64,
    pub kerb_height_m: f64,
    /// Tunnel inner height, metres.
    pub tunnel_height_m: f64,
    pub degraded: Vec<DegradedStretch>,
}

impl Default for PathLayoutConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            road_half_width_m: 4.5,
            sidewalk_width_m: 2.5,
            kerb_height_m: 0.15,
            tunnel_height_m: 6.0,
            degraded: Vec::new(),
        }
    }
}

/// Objects placed so far with the checks that keep them apart.
struct Placer<'a> {
    road: &'a PathIndex,
    objects: Vec<PlacedObject>,
    /// 1 m cells covered by footprints.
    occupied: HashSet<(i64, i64)>,
    /// Sidewalk segment centres (2 m cells) and stations: a later pass of the same street skips them.
    walks: HashMap<(i64, i64), Vec<(DVec2, f64)>>,
}

impl Placer<'_> {
    fn push(&mut self, kind: ObjectKind, shape: Shape, yaw_rad: f64, origin_m: DVec3, material: Material) {
        let id = self.objects.len() as u32 + 1;
        self.objects.push(PlacedObject::new(id, kind, shape, yaw_rad, origin_m, material));
    }

    /// Points along the footprint edges (local rectangle [x0, x1] x [y0, y1] placed at origin, yaw).
    fn footprint(origin: DVec2, yaw: f64, x: [f64; 2], y: [f64; 2], step_m: f64) -> Vec<DVec2> {
        let (c, s) = (yaw.cos(), yaw.sin());
        let nx = ((x[1] - x[0]) / step_m).ceil().max(1.0) as usize;
        let ny = ((y[1] - y[0]) / step_m).ceil().max(1.0) as usize;
        let mut out = Vec::new();
        for i in 0..=nx {
            for j in 0..=ny {
                let l = DVec2::new(
                    x[0] + (x[1] - x[0]) * i as f64 / nx as f64,
                    y[0] + (y[1] - y[0]) * j as f64 / ny as f64,
                );
                out.push(origin + DVec2::new(c * l.x - s * l.y, s * l.x + c * l.y));
            }
        }
        out
    }

    /// True (and the footprint marked) when every footprint point is at least `clearance_m` from
    /// the path and no 1 m cell of it is taken.
    fn claim(&mut self, points: &[DVec2], clearance_m: f64) -> bool {
        if points.iter().any(|p| self.road.distance_m(*p) < clearance_m) {
            return false;
        }
        let cells: HashSet<(i64, i64)> = points.iter().map(|p| (p.x.floor() as i64, p.y.floor() as i64)).collect();
        if cells.iter().any(|c| self.occupied.contains(c)) {
            return false;
        }
        self.occupied.extend(cells);
        true
    }
}

fn degraded_at(cfg: &PathLayoutConfig, station_m: f64, margin_m: f64) -> Option<DegradeKind> {
    cfg.degraded
        .iter()
        .find(|d| station_m >= d.station_m[0] - margin_m && station_m <= d.station_m[1] + margin_m)
        .map(|d| d.kind)
}

/// Lay the street along `road` (stations as the index holds them; the drive starts at 0).
pub fn lay_path_scene(road: PathIndex, cfg: &PathLayoutConfig) -> PathScene {
    let (s_first, s_last) = (road.stations_m[0], road.stations_m[road.stations_m.len() - 1]);
    let mut placer = Placer { road: &road, objects: Vec::new(), occupied: HashSet::new(), walks: HashMap::new() };
    let (half, walk) = (cfg.road_half_width_m, cfg.sidewalk_width_m);
    let rnd = |stream: u64, k: u64| uniform(cfg.seed, stream, k);
    let frame = |s: f64| {
        let (p, t) = road.at_station(s);
        (p, t, t.y.atan2(t.x), t.perp())
    };
    for (side_index, side) in [(0u64, 1.0f64), (1, -1.0)] {
        let stream = |k: u64| 16 * side_index + k;
        // Sidewalk slabs (their road-facing face is the kerb), 4 m segments.
        let mut s = s_first;
        while s + 4.0 <= s_last {
            let (p, _, yaw, n) = frame(s + 2.0);
            let centre = p + n * side * (half + 0.5 * walk);
            let cell = ((centre.x / 2.0).floor() as i64, (centre.y / 2.0).floor() as i64);
            let revisit = (-1..=1).flat_map(|dx| (-1..=1).map(move |dy| (cell.0 + dx, cell.1 + dy))).any(|c| {
                placer
                    .walks
                    .get(&c)
                    .is_some_and(|v| v.iter().any(|(q, st)| (*q - centre).length() < 2.0 && (st - s).abs() > 10.0))
            });
            let points = Placer::footprint(centre, yaw, [-2.0, 2.0], [-0.5 * walk, 0.5 * walk], 2.0);
            if degraded_at(cfg, s + 2.0, 2.0).is_none()
                && !revisit
                && points.iter().all(|q| placer.road.distance_m(*q) >= half - 0.3)
            {
                placer.walks.entry(cell).or_default().push((centre, s));
                let shape = Shape::Box {
                    min: DVec3::new(-2.0, -0.5 * walk, -0.5),
                    max: DVec3::new(2.0, 0.5 * walk, cfg.kerb_height_m),
                };
                placer.push(ObjectKind::Sidewalk, shape, yaw, centre.extend(0.0), mat::CONCRETE);
            }
            s += 4.0;
        }
        // Facades: buildings and vacant lots by hash.
        let (mut s, mut k) = (s_first, 0u64);
        while s < s_last {
            let h = |j: u64| rnd(stream(j), k);
            if h(0) < 0.15 {
                s += 15.0 + 25.0 * h(1);
                k += 1;
                continue;
            }
            let (width, height, depth) = (8.0 + 17.0 * h(2), 5.0 + 15.0 * h(3), 8.0 + 6.0 * h(4));
            let setback = half + walk + 0.5 + 3.5 * h(5);
            let (p, _, yaw, n) = frame(s + 0.5 * width);
            let origin = p + n * side * setback;
            let yaw = if side > 0.0 { yaw } else { yaw + std::f64::consts::PI };
            let points = Placer::footprint(origin, yaw, [-0.5 * width, 0.5 * width], [0.25, depth - 0.25], 2.0);
            if degraded_at(cfg, s + 0.5 * width, 0.5 * width + 5.0).is_none()
                && placer.claim(&points, half + walk + 0.2)
            {
                let color =
                    mat::FACADE_COLORS[(h(6) * mat::FACADE_COLORS.len() as f64) as usize % mat::FACADE_COLORS.len()];
                let material = Material { albedo_rgb: color, pattern: Pattern::Bricks, reflectivity: 0.35 };
                let shape =
                    Shape::Box { min: DVec3::new(-0.5 * width, 0.0, 0.0), max: DVec3::new(0.5 * width, depth, height) };
                placer.push(ObjectKind::Facade, shape, yaw, origin.extend(0.0), material);
            }
            s += width + 2.0 + 10.0 * h(7);
            k += 1;
        }
        lay_furniture(&mut placer, cfg, side, side_index, s_first, s_last);
    }
    let mut unpainted_m = Vec::new();
    for d in &cfg.degraded {
        unpainted_m.push(d.station_m);
        if d.kind == DegradeKind::Tunnel {
            lay_tunnel(&mut placer, cfg, d.station_m);
        }
    }
    let objects = placer.objects;
    let paint = RoadPaint {
        half_width_m: half,
        edge_line_inset_m: 0.3,
        line_width_m: 0.15,
        dash_period_m: 12.0,
        dash_length_m: 3.0,
        unpainted_m,
    };
    PathScene::new(road, paint, objects)
}

/// Poles and trees on the sidewalk, parked cars at the kerb.
fn lay_furniture(placer: &mut Placer, cfg: &PathLayoutConfig, side: f64, side_index: u64, s_first: f64, s_last: f64) {
    let half = cfg.road_half_width_m;
    let rnd = |j: u64, k: u64| uniform(cfg.seed, 100 + 16 * side_index + j, k);
    let frame = |s: f64| {
        let (p, t) = placer.road.at_station(s);
        (p, t.y.atan2(t.x), t.perp())
    };
    let on_degraded = |s: f64| degraded_at(cfg, s, 5.0).is_some();
    let (mut s, mut k) = (s_first + 10.0 * rnd(0, 0), 0u64);
    while s < s_last {
        let (p, _, n) = frame(s);
        let c = p + n * side * (half + 0.4);
        if !on_degraded(s) && placer.claim(&[c], half + 0.2) {
            let shape = Shape::Cylinder {
                base_center: c.extend(cfg.kerb_height_m),
                radius_m: 0.12,
                height_m: 6.5 + 1.5 * rnd(1, k),
            };
            placer.push(ObjectKind::Pole, shape, 0.0, DVec3::ZERO, mat::METAL_GREY);
        }
        s += 25.0 + 10.0 * rnd(2, k);
        k += 1;
    }
    let (mut s, mut k) = (s_first + 6.0 * rnd(3, 0), 0u64);
    while s < s_last {
        let (p, _, n) = frame(s);
        let c = p + n * side * (half + 1.7);
        let trunk_m = 2.5 + rnd(4, k);
        let crown_m = 1.3 + 0.9 * rnd(5, k);
        let ring: Vec<DVec2> = (0..8).map(|a| c + DVec2::from_angle(a as f64 * 0.785) * 0.3).chain([c]).collect();
        if !on_degraded(s) && rnd(6, k) > 0.2 && placer.claim(&ring, half + 0.2) {
            let base = c.extend(cfg.kerb_height_m);
            placer.push(
                ObjectKind::TreeTrunk,
                Shape::Cylinder { base_center: base, radius_m: 0.2, height_m: trunk_m },
                0.0,
                DVec3::ZERO,
                mat::BARK,
            );
            let centre = base + DVec3::new(0.0, 0.0, trunk_m + 0.8 * crown_m);
            placer.push(
                ObjectKind::TreeCrown,
                Shape::Sphere { center: centre, radius_m: crown_m },
                0.0,
                DVec3::ZERO,
                mat::FOLIAGE,
            );
        }
        s += 12.0 + 18.0 * rnd(7, k);
        k += 1;
    }
    let (mut s, mut k) = (s_first, 0u64);
    while s < s_last {
        if rnd(8, k) < 0.3 && !on_degraded(s + 2.2) {
            let (p, yaw, n) = frame(s + 2.2);
            let c = p + n * side * (half - 1.1);
            let points = Placer::footprint(c, yaw, [-2.2, 2.2], [-0.9, 0.9], 1.0);
            if placer.claim(&points, half - 2.1) {
                let colour = [(60.0 + 180.0 * rnd(9, k)) as u8, (60.0 + 150.0 * rnd(10, k)) as u8, 90];
                let shape = Shape::Box { min: DVec3::new(-2.2, -0.9, 0.25), max: DVec3::new(2.2, 0.9, 1.5) };
                placer.push(ObjectKind::Vehicle, shape, yaw, c.extend(0.0), Material::solid(colour, 0.6));
            }
        }
        s += 7.0;
        k += 1;
    }
}

/// Tunnel walls and ceiling in 4 m segments over `station_m` (smooth, nothing along the axis).
fn lay_tunnel(placer: &mut Placer, cfg: &PathLayoutConfig, station_m: [f64; 2]) {
    let half = cfg.road_half_width_m + 0.5;
    let material = Material::solid([150, 150, 150], 0.3);
    let mut s = station_m[0];
    while s < station_m[1] {
        let len = (station_m[1] - s).min(4.0);
        let (p, t) = placer.road.at_station(s + 0.5 * len);
        let yaw = t.y.atan2(t.x);
        // Segments overlap by 5 cm so a slight bend leaves no slit.
        let x = [-0.5 * len - 0.05, 0.5 * len + 0.05];
        for y in [[half, half + 0.5], [-half - 0.5, -half]] {
            let shape =
                Shape::Box { min: DVec3::new(x[0], y[0], 0.0), max: DVec3::new(x[1], y[1], cfg.tunnel_height_m) };
            placer.push(ObjectKind::Tunnel, shape, yaw, p.extend(0.0), material);
        }
        let top = cfg.tunnel_height_m;
        let shape =
            Shape::Box { min: DVec3::new(x[0], -half - 0.5, top), max: DVec3::new(x[1], half + 0.5, top + 0.5) };
        placer.push(ObjectKind::Tunnel, shape, yaw, p.extend(0.0), material);
        s += len;
    }
}
