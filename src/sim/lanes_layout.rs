//! The lanes scenario: a curved four-lane road with dashed and solid lines, worn paint, a work zone
//! whose lanes taper from 3.5 m to 3.0 m with the old paint left beside the temporary lines, cones,
//! barrels and parked vehicles over the markings.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::lanes_road::{Curve, PaintLine, RoadAlignment, RoadPaint, Wear};
use super::materials::{self as mat, Material};
use super::primitives::Shape;
use super::scene::{Ground, ObjectKind, Scene, SceneObject};

/// Layout of the lanes scenario (stations along the road's centre line, offsets left positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LanesConfig {
    /// Road length, metres.
    pub length_m: f64,
    /// Inner lane width outside the work zone, metres.
    pub inner_lane_width_m: f64,
    /// Outer lane width outside the work zone, metres (at least 11 ft).
    pub outer_lane_width_m: f64,
    /// Inner lane width inside the work zone, metres.
    pub work_zone_inner_width_m: f64,
    /// Outer lane width inside the work zone, metres.
    pub work_zone_outer_width_m: f64,
    /// Length of the tapers into and out of the work zone, metres.
    pub taper_length_m: f64,
    /// Work zone as a fraction of the length: [start, end].
    pub work_zone_fraction: [f64; 2],
    /// Radius of the curves, metres.
    pub curve_radius_m: f64,
}

impl LanesConfig {
    /// The default layout for a road of `length_m`.
    pub fn with_length(length_m: f64) -> Self {
        Self {
            length_m,
            inner_lane_width_m: 3.5,
            outer_lane_width_m: 3.6,
            work_zone_inner_width_m: 3.0,
            work_zone_outer_width_m: 3.1,
            taper_length_m: 30.0,
            work_zone_fraction: [0.5, 0.75],
            curve_radius_m: 300.0,
        }
    }

    /// Work zone station range, metres.
    pub fn work_zone_m(&self) -> [f64; 2] {
        self.work_zone_fraction.map(|f| f * self.length_m)
    }

    /// Station of a fraction of the length.
    fn at(&self, fraction: f64) -> f64 {
        fraction * self.length_m
    }

    /// Two S-curves (left then right, back to the original heading), so straights run along x.
    pub fn alignment(&self) -> RoadAlignment {
        let k = 1.0 / self.curve_radius_m;
        let c = |a: f64, b: f64, k: f64| Curve { s_start_m: self.at(a), s_end_m: self.at(b), curvature_per_m: k };
        RoadAlignment::new(&[c(0.12, 0.22, k), c(0.22, 0.32, -k), c(0.80, 0.87, -k), c(0.87, 0.94, k)])
    }

    /// Station range of the right edge line worn away completely (a missing stretch).
    pub fn missing_edge_m(&self) -> [f64; 2] {
        [self.at(0.2), self.at(0.2) + 14.0]
    }

    /// Station range of the worn right lane line (faint paint, gaps, one dash gone).
    pub fn worn_lane_line_m(&self) -> [f64; 2] {
        [self.at(0.36), self.at(0.44)]
    }
}

/// Vehicle lane: the car drives the inner right lane, this far right of the centre line.
pub const DRIVE_OFFSET_M: f64 = -1.75;
const STRIPE_M: f64 = 0.15;
const DASH_M: [f64; 2] = [12.0, 3.0];

fn line(id: u32, role: &'static str, s: [f64; 2], knots: Vec<[f64; 2]>, dash: bool, material: Material) -> PaintLine {
    PaintLine {
        id,
        role,
        is_boundary: true,
        s_range_m: s,
        offset_knots_m: knots,
        stripe_width_m: STRIPE_M,
        double_spacing_m: 0.0,
        dash_m: if dash { DASH_M } else { [0.0, 0.0] },
        material,
        wear: Vec::new(),
    }
}

/// The paint lines of the layout, boundaries and old paint.
pub fn paint_lines(cfg: &LanesConfig) -> Vec<PaintLine> {
    let l = cfg.length_m;
    let [wz0, wz1] = cfg.work_zone_m();
    let t = cfg.taper_length_m;
    let mut lines = Vec::new();
    let mut centre = line(0, "center_double_yellow", [0.0, l], vec![[0.0, 0.0]], false, mat::YELLOW_PAINT);
    centre.double_spacing_m = 0.24;
    lines.push(centre);
    for side in [-1.0, 1.0] {
        let lane = cfg.inner_lane_width_m;
        let edge = cfg.inner_lane_width_m + cfg.outer_lane_width_m;
        let wz_lane = cfg.work_zone_inner_width_m;
        let wz_edge = cfg.work_zone_inner_width_m + cfg.work_zone_outer_width_m;
        let taper = |normal: f64, narrow: f64| {
            vec![[wz0, side * normal], [wz0 + t, side * narrow], [wz1 - t, side * narrow], [wz1, side * normal]]
        };
        let id = || lines.len() as u32;
        let mut lane_a = line(id(), "lane_dashed", [0.0, wz0], vec![[0.0, side * lane]], true, mat::WHITE_PAINT);
        let worn = cfg.worn_lane_line_m();
        if side < 0.0 {
            // Faint paint with gaps, and one whole dash gone (a 21 m missing stretch).
            lane_a.wear.push(Wear { s_range_m: worn, reflectivity_factor: 0.35, gap_fraction: 0.2, missing: false });
            let k = (0.5 * (worn[0] + worn[1]) / DASH_M[0]).floor() * DASH_M[0];
            lane_a.wear.push(Wear {
                s_range_m: [k, k + DASH_M[1]],
                reflectivity_factor: 1.0,
                gap_fraction: 0.0,
                missing: true,
            });
        } else {
            let s = [cfg.at(0.05), cfg.at(0.15)];
            lane_a.wear.push(Wear { s_range_m: s, reflectivity_factor: 0.5, gap_fraction: 0.15, missing: false });
        }
        lines.push(lane_a);
        let mut edge_a =
            line(lines.len() as u32, "edge_solid", [0.0, wz0], vec![[0.0, side * edge]], false, mat::WHITE_PAINT);
        if side < 0.0 {
            let m = cfg.missing_edge_m();
            edge_a.wear.push(Wear { s_range_m: m, reflectivity_factor: 1.0, gap_fraction: 0.0, missing: true });
        }
        lines.push(edge_a);
        lines.push(line(lines.len() as u32, "lane_dashed", [wz1, l], vec![[0.0, side * lane]], true, mat::WHITE_PAINT));
        lines.push(line(lines.len() as u32, "edge_solid", [wz1, l], vec![[0.0, side * edge]], false, mat::WHITE_PAINT));
        let id = lines.len() as u32;
        lines.push(line(id, "work_zone_temporary", [wz0, wz1], taper(lane, wz_lane), false, mat::ORANGE_PAINT));
        let id = lines.len() as u32;
        lines.push(line(id, "work_zone_temporary", [wz0, wz1], taper(edge, wz_edge), false, mat::ORANGE_PAINT));
        for (normal, dash, role) in [(lane, true, "work_zone_old_dashed"), (edge, false, "work_zone_old_edge")] {
            let mut old =
                line(lines.len() as u32, role, [wz0, wz1], vec![[0.0, side * normal]], dash, mat::FADED_PAINT);
            old.is_boundary = false;
            lines.push(old);
        }
    }
    lines
}

/// The road paint of the layout.
pub fn road_paint(cfg: &LanesConfig) -> RoadPaint {
    RoadPaint {
        alignment: cfg.alignment(),
        lines: paint_lines(cfg),
        surface: mat::ASPHALT,
        surface_half_width_m: cfg.inner_lane_width_m + cfg.outer_lane_width_m + 1.2,
        s_range_m: [-60.0, cfg.length_m + 60.0],
    }
}

/// An upright cylinder standing on the road at (s, d).
fn standing(road: &RoadAlignment, s: f64, d: f64, radius_m: f64, height_m: f64) -> Shape {
    Shape::Cylinder { base_center: road.world_from_road(s, d), radius_m, height_m }
}

/// Build the lanes scene (objects placed along the curved road).
pub fn build_lanes_scene(cfg: &LanesConfig) -> Scene {
    let road = cfg.alignment();
    let ground = Ground { base: mat::GRASS, patches: Vec::new(), strips: Vec::new(), road: Some(road_paint(cfg)) };
    let mut objects = Vec::new();
    let mut add = |kind, shape, material| {
        let id = objects.len() as u32 + 1;
        objects.push(SceneObject { id, kind, shape, material });
    };
    let cone = Material::solid([240, 110, 20], 0.8);
    let barrel = Material::solid([245, 120, 30], 0.7);
    let [wz0, wz1] = cfg.work_zone_m();
    let shoulder = cfg.work_zone_inner_width_m + cfg.work_zone_outer_width_m + 0.5;
    for side in [-1.0, 1.0] {
        // Cones on the closed strip between the temporary and the old edge line.
        let mut s = wz0 + cfg.taper_length_m;
        while s < wz1 - cfg.taper_length_m {
            add(ObjectKind::Cone, standing(&road, s, side * shoulder, 0.15, 0.7), cone);
            s += 6.0;
        }
        for k in 0..3 {
            let s = wz0 + 4.0 + 10.0 * f64::from(k);
            add(ObjectKind::Barrel, standing(&road, s, side * (shoulder + 0.4 + 0.2 * f64::from(k)), 0.3, 1.0), barrel);
        }
        // Poles and trees beyond the shoulders.
        let mut s = 10.0 + if side > 0.0 { 20.0 } else { 0.0 };
        while s < cfg.length_m {
            add(ObjectKind::Pole, standing(&road, s, side * 9.5, 0.12, 7.0), mat::METAL_GREY);
            s += 40.0;
        }
        let mut s = 18.0 + if side > 0.0 { 7.0 } else { 0.0 };
        while s < cfg.length_m {
            let base = road.world_from_road(s, side * 11.5);
            add(ObjectKind::TreeTrunk, Shape::Cylinder { base_center: base, radius_m: 0.2, height_m: 3.2 }, mat::BARK);
            let crown = Shape::Sphere { center: base + DVec3::new(0.0, 0.0, 4.4), radius_m: 1.6 };
            add(ObjectKind::TreeCrown, crown, mat::FOLIAGE);
            s += 25.0;
        }
    }
    // Parked vehicles over the edge lines on straight stretches (heading 0 there, so the boxes are
    // aligned with the road): they hide the paint under and behind them.
    let edge = cfg.inner_lane_width_m + cfg.outer_lane_width_m;
    for (fraction, side, rgb) in [(0.40, -1.0, [235, 235, 240]), (0.46, 1.0, [60, 70, 150])] {
        let s = cfg.at(fraction);
        let (a, b) = (road.world_from_road(s, side * (edge - 0.3)), road.world_from_road(s + 5.0, side * (edge + 1.7)));
        let (min, max) = (a.min(b) + DVec3::new(0.0, 0.0, 0.3), a.max(b) + DVec3::new(0.0, 0.0, 2.2));
        add(ObjectKind::Vehicle, Shape::Box { min, max }, Material::solid(rgb, 0.6));
    }
    Scene::new(ground, objects)
}
