//! Object classes: the typical half depth (for the class-size correction), the part of the box the
//! LiDAR is read from, the merge radius and how a class's position is anchored.

use serde::Serialize;

/// How an object's true position is defined (and how errors are measured).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Anchor {
    /// The object's centre (traffic-light housing, a car's 3D box centre): errors in 3D.
    Centre,
    /// A vertical axis (trunk, pole, hydrant) at ground level: errors horizontal.
    VerticalAxis,
}

/// One class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassSpec {
    /// Names that mean this class (case-insensitive; the first is the canonical name).
    pub names: &'static [&'static str],
    /// Typical half depth along the viewing ray, metres: the visible-surface median lies about this
    /// much in front of the centre (a car's near face, a trunk's radius).
    pub half_depth_m: f64,
    /// The box part read, as fractions `[x0, x1, y0, y1]` of its width and height from its top-left
    /// corner; None = the centred region of the configured fraction.
    pub region: Option<[f64; 4]>,
    /// Observations of this class closer than this (metres, horizontal) are one object.
    pub merge_radius_m: f64,
    pub anchor: Anchor,
}

impl ClassSpec {
    /// The canonical name.
    pub fn name(&self) -> &'static str {
        self.names[0]
    }
}

/// Built-in classes: the simulator's street furniture, KITTI's object classes, COCO's names.
/// Trees are read in the lower middle of their box (the trunk, below the crown), where the axis the
/// map holds is; the crown's surface would pull the median a metre towards the camera. Hydrants
/// are read over most of their box: they are small and a 2-degree beam pattern crosses few.
pub const BUILTIN_CLASSES: &[ClassSpec] = &[
    ClassSpec {
        names: &["tree"],
        half_depth_m: 0.2,
        region: Some([0.45, 0.55, 0.55, 0.95]),
        merge_radius_m: 2.0,
        anchor: Anchor::VerticalAxis,
    },
    ClassSpec { names: &["pole"], half_depth_m: 0.12, region: None, merge_radius_m: 1.0, anchor: Anchor::VerticalAxis },
    ClassSpec {
        names: &["traffic_light", "traffic light"],
        half_depth_m: 0.2,
        region: None,
        merge_radius_m: 1.0,
        anchor: Anchor::Centre,
    },
    ClassSpec {
        names: &["hydrant", "fire hydrant", "fire_hydrant"],
        half_depth_m: 0.15,
        region: Some([0.25, 0.75, 0.1, 0.9]),
        merge_radius_m: 1.0,
        anchor: Anchor::VerticalAxis,
    },
    ClassSpec { names: &["Car", "car"], half_depth_m: 1.9, region: None, merge_radius_m: 3.0, anchor: Anchor::Centre },
    ClassSpec { names: &["Van"], half_depth_m: 2.4, region: None, merge_radius_m: 3.5, anchor: Anchor::Centre },
    ClassSpec {
        names: &["Truck", "truck", "bus"],
        half_depth_m: 4.0,
        region: None,
        merge_radius_m: 6.0,
        anchor: Anchor::Centre,
    },
    ClassSpec {
        names: &["Tram", "train"],
        half_depth_m: 7.0,
        region: None,
        merge_radius_m: 10.0,
        anchor: Anchor::Centre,
    },
    ClassSpec {
        names: &["Pedestrian", "person", "Person_sitting"],
        half_depth_m: 0.3,
        region: None,
        merge_radius_m: 1.0,
        anchor: Anchor::Centre,
    },
    ClassSpec {
        names: &["Cyclist", "bicycle", "motorcycle"],
        half_depth_m: 0.8,
        region: None,
        merge_radius_m: 1.5,
        anchor: Anchor::Centre,
    },
    ClassSpec { names: &["Misc"], half_depth_m: 0.5, region: None, merge_radius_m: 1.5, anchor: Anchor::Centre },
];

/// The built-in class called `name` (case-insensitive), or None (an unknown class).
pub fn builtin_class(name: &str) -> Option<&'static ClassSpec> {
    BUILTIN_CLASSES.iter().find(|c| c.names.iter().any(|n| n.eq_ignore_ascii_case(name)))
}

/// The box part to read, `[x0, x1, y0, y1]` fractions: the class's own region, else the centred
/// `central_fraction`.
pub fn region_fractions(spec: Option<&ClassSpec>, central_fraction: f64) -> [f64; 4] {
    match spec.and_then(|s| s.region) {
        Some(r) => r,
        None => {
            let (a, b) = (0.5 - 0.5 * central_fraction, 0.5 + 0.5 * central_fraction);
            [a, b, a, b]
        }
    }
}
