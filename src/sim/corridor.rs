//! The road corridor scene: lanes with solid/dashed paint, a work zone with narrow lanes and
//! ambiguous double markings, curbs, sidewalks, facades, poles, trees, traffic lights, hydrants.

use glam::DVec3;
use serde::Serialize;

use super::materials::{self as mat, hash3, Material, Pattern};
use super::primitives::Shape;
use super::scene::{Ground, GroundPatch, GroundStrip, ObjectKind, Scene, SceneObject};

/// Corridor layout parameters (the road runs along +x from x = 0, centred on y = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CorridorConfig {
    /// Corridor length, metres.
    pub length_m: f64,
    /// Lane width outside the work zone, metres (2 lanes each way).
    pub lane_width_m: f64,
    /// Lane width inside the work zone, metres.
    pub work_zone_lane_width_m: f64,
    /// Work zone as a fraction of the length: [start, end].
    pub work_zone_fraction: [f64; 2],
    /// Sidewalk width beyond the curb, metres.
    pub sidewalk_width_m: f64,
    /// Spacing of street-light poles, metres.
    pub pole_spacing_m: f64,
    /// Spacing of trees, metres.
    pub tree_spacing_m: f64,
    /// Spacing of hydrants, metres.
    pub hydrant_spacing_m: f64,
    /// Spacing of traffic lights, metres.
    pub traffic_light_spacing_m: f64,
    /// Seed for building sizes and colours.
    pub seed: u64,
}

impl Default for CorridorConfig {
    fn default() -> Self {
        Self {
            length_m: 200.0,
            lane_width_m: 3.5,
            work_zone_lane_width_m: 3.0,
            work_zone_fraction: [0.55, 0.8],
            sidewalk_width_m: 3.0,
            pole_spacing_m: 30.0,
            tree_spacing_m: 22.0,
            hydrant_spacing_m: 70.0,
            traffic_light_spacing_m: 120.0,
            seed: 1,
        }
    }
}

impl CorridorConfig {
    /// Half width of the carriageway (edge of asphalt = curb line), metres.
    pub fn road_half_width_m(&self) -> f64 {
        2.0 * self.lane_width_m
    }

    /// Work zone x range, metres.
    pub fn work_zone_x_m(&self) -> [f64; 2] {
        self.work_zone_fraction.map(|f| f * self.length_m)
    }
}

const CURB_HEIGHT_M: f64 = 0.15;
const LINE_WIDTH_M: f64 = 0.15;

fn strip(x: [f64; 2], y: f64, dash: Option<(f64, f64)>, material: Material, role: &'static str) -> GroundStrip {
    let (dash_period_m, dash_length_m) = dash.unwrap_or((0.0, 0.0));
    GroundStrip {
        x_start_m: x[0],
        x_end_m: x[1],
        y_center_m: y,
        width_m: LINE_WIDTH_M,
        dash_period_m,
        dash_length_m,
        material,
        role,
    }
}

/// Lane markings: the lane lines users measure lane widths between.
fn markings(cfg: &CorridorConfig) -> Vec<GroundStrip> {
    let l = cfg.length_m;
    let [wz0, wz1] = cfg.work_zone_x_m();
    let half = cfg.road_half_width_m();
    let edge = half - 0.3;
    let mut s = vec![
        strip([0.0, l], edge, None, mat::WHITE_PAINT, "edge_solid"),
        strip([0.0, l], -edge, None, mat::WHITE_PAINT, "edge_solid"),
        strip([0.0, l], 0.12, None, mat::YELLOW_PAINT, "center_double_solid"),
        strip([0.0, l], -0.12, None, mat::YELLOW_PAINT, "center_double_solid"),
    ];
    for side in [1.0, -1.0] {
        let y = side * cfg.lane_width_m;
        s.push(strip([0.0, wz0], y, Some((12.0, 3.0)), mat::WHITE_PAINT, "lane_dashed"));
        s.push(strip([wz1, l], y, Some((12.0, 3.0)), mat::WHITE_PAINT, "lane_dashed"));
        // Work zone: the old dashed line stays (faded) beside the new temporary solid line.
        s.push(strip([wz0, wz1], y, Some((12.0, 3.0)), mat::FADED_PAINT, "work_zone_old_dashed"));
        let y_new = side * cfg.work_zone_lane_width_m;
        s.push(strip([wz0, wz1], y_new, None, mat::ORANGE_PAINT, "work_zone_temporary"));
    }
    s
}

/// Build the corridor scene.
pub fn build_corridor(cfg: &CorridorConfig) -> Scene {
    let l = cfg.length_m;
    let half = cfg.road_half_width_m();
    let walk_outer = half + cfg.sidewalk_width_m;
    let ground = Ground {
        base: mat::GRASS,
        patches: vec![GroundPatch { min_xy: [-50.0, -half], max_xy: [l + 50.0, half], material: mat::ASPHALT }],
        strips: markings(cfg),
        road: None,
    };
    let mut objects = Vec::new();
    let mut add = |kind, shape, material| {
        let id = objects.len() as u32 + 1;
        objects.push(SceneObject { id, kind, shape, material });
    };
    for side in [1.0f64, -1.0] {
        // Sidewalk slab: its road-facing side is the curb face.
        let (y0, y1) = if side > 0.0 { (half, walk_outer) } else { (-walk_outer, -half) };
        add(
            ObjectKind::Sidewalk,
            Shape::Box { min: DVec3::new(-20.0, y0, -0.5), max: DVec3::new(l + 20.0, y1, CURB_HEIGHT_M) },
            mat::CONCRETE,
        );
        // Facades: a row of buildings with gaps, sizes and colours by hash.
        let mut x = -10.0;
        let mut k = 0i64;
        while x < l + 10.0 {
            let h = |salt| hash3(k, side as i64, salt + cfg.seed as i64);
            let width = 12.0 + 18.0 * h(1);
            let height = 6.0 + 14.0 * h(2);
            let depth = 8.0;
            let setback = walk_outer + 0.5 + 2.0 * h(3);
            let (fy0, fy1) = if side > 0.0 { (setback, setback + depth) } else { (-setback - depth, -setback) };
            let color =
                mat::FACADE_COLORS[(h(4) * mat::FACADE_COLORS.len() as f64) as usize % mat::FACADE_COLORS.len()];
            let material = Material { albedo_rgb: color, pattern: Pattern::Bricks, reflectivity: 0.35 };
            add(
                ObjectKind::Facade,
                Shape::Box { min: DVec3::new(x, fy0, 0.0), max: DVec3::new(x + width, fy1, height) },
                material,
            );
            x += width + 3.0 + 6.0 * h(5);
            k += 1;
        }
        let curb_offset = |d: f64| side * (half + d);
        let mut xp = 8.0 + if side > 0.0 { 0.0 } else { cfg.pole_spacing_m * 0.5 };
        while xp < l {
            let base = DVec3::new(xp, curb_offset(0.6), CURB_HEIGHT_M);
            add(
                ObjectKind::Pole,
                Shape::Cylinder { base_center: base, radius_m: 0.12, height_m: 7.0 },
                mat::METAL_GREY,
            );
            xp += cfg.pole_spacing_m;
        }
        let mut xt = 15.0 + if side > 0.0 { 3.0 } else { 0.0 };
        while xt < l {
            let base = DVec3::new(xt, curb_offset(1.8), CURB_HEIGHT_M);
            add(ObjectKind::TreeTrunk, Shape::Cylinder { base_center: base, radius_m: 0.2, height_m: 3.2 }, mat::BARK);
            add(
                ObjectKind::TreeCrown,
                Shape::Sphere { center: base + DVec3::new(0.0, 0.0, 4.4), radius_m: 1.6 },
                mat::FOLIAGE,
            );
            xt += cfg.tree_spacing_m;
        }
        let mut xh = 30.0 + if side > 0.0 { 0.0 } else { 20.0 };
        while xh < l {
            let base = DVec3::new(xh, curb_offset(0.5), CURB_HEIGHT_M);
            add(
                ObjectKind::Hydrant,
                Shape::Cylinder { base_center: base, radius_m: 0.15, height_m: 0.7 },
                mat::HYDRANT_RED,
            );
            xh += cfg.hydrant_spacing_m;
        }
    }
    // Traffic lights: a pole on the right sidewalk and a signal head above the nearest lane.
    let mut xs = 60.0;
    while xs < l {
        let base = DVec3::new(xs, -(half + 0.8), CURB_HEIGHT_M);
        add(ObjectKind::Pole, Shape::Cylinder { base_center: base, radius_m: 0.15, height_m: 6.0 }, mat::METAL_GREY);
        let head_min = DVec3::new(xs - 0.2, -(half + 0.6), 4.6);
        add(
            ObjectKind::TrafficLight,
            Shape::Box { min: head_min, max: head_min + DVec3::new(0.4, 0.4, 1.1) },
            mat::SIGNAL_BLACK,
        );
        xs += cfg.traffic_light_spacing_m;
    }
    // A parked van beside the right curb: an occluder of the sidewalk and facades.
    let van_x = 0.35 * l;
    add(
        ObjectKind::Vehicle,
        Shape::Box { min: DVec3::new(van_x, -(half - 0.2), 0.3), max: DVec3::new(van_x + 5.0, -(half - 2.2), 2.5) },
        Material::solid([240, 240, 245], 0.6),
    );
    Scene::new(ground, objects)
}
