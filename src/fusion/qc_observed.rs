//! QC on real data (no truth): surveyed check points against the pixels measured in the delivered
//! images. Per observation the reprojection residual, per image and camera mean / max / RMS, each
//! point's multi-ray intersection against its surveyed position, outliers, tolerances and a verdict.

use std::collections::BTreeMap;

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::check_point_file::{CheckPointFile, MeasuredPixel};
use super::image_catalog::ImageCatalog;
use super::intersect::{intersect, IntersectOptions, Observation};
use super::qc::QcPair;
pub use super::qc_residuals::{CameraResiduals, ImageResiduals, ObservationResidual, ResidualStats};
use crate::{Error, Result};

/// Tolerances of the checks (each a pass/fail line of the report) and the intersection settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservedQcOptions {
    /// Largest RMS reprojection residual a camera may have, pixels.
    pub max_camera_rms_px: f64,
    /// An observation whose residual exceeds this is an outlier, pixels.
    pub outlier_px: f64,
    /// Largest share of observations that may be outliers (0..1).
    pub max_outlier_fraction: f64,
    /// Largest distance between a point's intersection and its surveyed position, metres.
    pub max_point_error_m: f64,
    /// Intersection settings (pixel noise, degeneracy angle). The covariance uses the a-priori
    /// pixel noise (default 1 px): with two or three rays an a-posteriori estimate is too unsure.
    pub intersect: IntersectOptions,
}

impl Default for ObservedQcOptions {
    fn default() -> Self {
        Self {
            max_camera_rms_px: 2.0,
            outlier_px: 5.0,
            max_outlier_fraction: 0.05,
            max_point_error_m: 0.10,
            intersect: IntersectOptions { pixel_sigma_px: Some(1.0), ..IntersectOptions::default() },
        }
    }
}

/// One check point's multi-ray intersection against its surveyed position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointCheck {
    pub point: String,
    /// Surveyed position, mapping frame.
    pub surveyed_in_world: DVec3,
    /// Measured pixels given for it.
    pub observations: usize,
    /// The least-squares intersection of its rays; None with fewer than two observations.
    pub intersected_in_world: Option<DVec3>,
    /// Why it was not intersected (fewer than two observations).
    pub not_intersected: Option<String>,
    /// `intersected - surveyed`, metres.
    pub error_m: Option<DVec3>,
    /// Length of the error, metres.
    pub error_norm_m: Option<f64>,
    /// Horizontal (x, y) length of the error, metres.
    pub error_horizontal_m: Option<f64>,
    /// Covariance of the intersection, m^2 (rows); None when singular.
    pub covariance_m2: Option<[[f64; 3]; 3]>,
    /// Standard deviations of the intersection (x, y, z), metres.
    pub std_dev_m: Option<DVec3>,
    /// Largest angle between two of its rays, degrees.
    pub intersection_angle_deg: Option<f64>,
    /// RMS reprojection residual of the intersected point in its images, pixels.
    pub rms_ray_residual_px: Option<f64>,
    /// Near-parallel rays: the intersection is unreliable.
    pub degenerate: bool,
    /// Degenerate, or the intersection's largest standard deviation exceeds half the tolerance:
    /// the rays cannot tell a good point from a bad one, so it is reported, not held to the tolerance.
    pub weak_geometry: bool,
    /// A well-determined intersection whose error exceeds the tolerance.
    pub outlier: bool,
}

/// One pass/fail line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QcCheck {
    /// What is checked.
    pub name: String,
    /// The measured value.
    pub value: f64,
    /// The tolerance: `value <= tolerance` passes.
    pub tolerance: f64,
    pub unit: String,
    pub passed: bool,
}

/// The report of QC on measured check points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservedQcReport {
    /// `"check_point_observations"` (truth-mode reports have no `mode`).
    pub mode: &'static str,
    /// The check-point file.
    pub check_point_file: std::path::PathBuf,
    pub check_points: usize,
    /// Measured pixels in the file.
    pub observations: usize,
    /// Of those, outliers (residual above the threshold, or the point does not project).
    pub outliers: usize,
    /// Points intersected (two or more observations).
    pub points_intersected: usize,
    /// Of those, well-determined (held to the tolerance).
    pub points_well_determined: usize,
    /// All projected observations.
    pub overall: ResidualStats,
    pub cameras: Vec<CameraResiduals>,
    pub images: Vec<ImageResiduals>,
    pub residuals: Vec<ObservationResidual>,
    pub points: Vec<PointCheck>,
    pub checks: Vec<QcCheck>,
    /// Every check passed.
    pub passed: bool,
    /// `"pass"` or `"fail"`.
    pub verdict: &'static str,
}

impl ObservedQcReport {
    /// The (measured, projected) pixel pairs, for the per-camera pictures.
    pub fn pixel_pairs(&self) -> Vec<QcPair> {
        self.residuals
            .iter()
            .filter_map(|r| {
                r.pixel_projected.map(|p| QcPair {
                    image_index: r.image_index,
                    true_px: r.pixel_measured,
                    backprojected_px: p,
                })
            })
            .collect()
    }
}

/// Every observation's image index in `catalog`; an unknown image or a pixel outside its image is
/// an error naming the file, the line (CSV) and the point.
pub fn locate_observations(file: &CheckPointFile, catalog: &ImageCatalog) -> Result<Vec<Vec<usize>>> {
    let mut out = Vec::with_capacity(file.points.len());
    for point in &file.points {
        let mut indices = Vec::with_capacity(point.observations.len());
        for o in &point.observations {
            let where_ = |m: String| {
                let line = o.line.map(|n| format!("line {n}: ")).unwrap_or_default();
                let what = format!("{line}check point '{}', image {}/{}: {m}", point.name, o.camera, o.image);
                Error::format(&file.path, o.line, what)
            };
            let index = catalog.find(&o.camera, &o.image).ok_or_else(|| {
                where_(
                    "no such image in the project (unknown camera or image, or its time is outside the trajectory)"
                        .into(),
                )
            })?;
            let camera = &catalog.cameras[catalog.images[index].camera_index].camera;
            if !camera.contains_pixel(o.pixel) {
                return Err(where_(format!(
                    "pixel ({}, {}) is outside the {}x{} image",
                    o.pixel.x, o.pixel.y, camera.width_px, camera.height_px
                )));
            }
            indices.push(index);
        }
        out.push(indices);
    }
    Ok(out)
}

fn residual_of(
    catalog: &ImageCatalog,
    point: &str,
    at: DVec3,
    o: &MeasuredPixel,
    index: usize,
    outlier_px: f64,
) -> ObservationResidual {
    let image = &catalog.images[index];
    let camera = &catalog.cameras[image.camera_index].camera;
    let projection = camera.project(image.camera_from_world.transform_point(at));
    let (pixel_projected, reject) = match projection {
        Ok(p) => (Some(p.pixel), None),
        Err(reason) => (None, Some(reason)),
    };
    let residual_px = pixel_projected.map(|p| o.pixel - p);
    let residual_norm_px = residual_px.map(DVec2::length);
    ObservationResidual {
        point: point.into(),
        camera: o.camera.clone(),
        image: o.image.clone(),
        image_index: index,
        pixel_measured: o.pixel,
        pixel_projected,
        reject,
        residual_px,
        residual_norm_px,
        outlier: residual_norm_px.is_none_or(|r| r > outlier_px),
    }
}

fn point_check(
    catalog: &ImageCatalog,
    file: &CheckPointFile,
    k: usize,
    options: &ObservedQcOptions,
) -> Result<PointCheck> {
    let p = &file.points[k];
    let mut check = PointCheck {
        point: p.name.clone(),
        surveyed_in_world: p.point_in_world,
        observations: p.observations.len(),
        intersected_in_world: None,
        not_intersected: None,
        error_m: None,
        error_norm_m: None,
        error_horizontal_m: None,
        covariance_m2: None,
        std_dev_m: None,
        intersection_angle_deg: None,
        rms_ray_residual_px: None,
        degenerate: false,
        weak_geometry: true,
        outlier: false,
    };
    if p.observations.len() < 2 {
        check.not_intersected = Some(format!("{} observation(s): an intersection needs two", p.observations.len()));
        return Ok(check);
    }
    let obs: Vec<Observation> = p
        .observations
        .iter()
        .map(|o| Observation { camera: o.camera.clone(), image: o.image.clone(), pixel: o.pixel })
        .collect();
    let fit = intersect(catalog, &obs, &options.intersect)
        .map_err(|e| Error::format(&file.path, None, format!("check point '{}': {e}", p.name)))?;
    let error = fit.point_in_world - p.point_in_world;
    check.intersected_in_world = Some(fit.point_in_world);
    check.error_m = Some(error);
    check.error_norm_m = Some(error.length());
    check.error_horizontal_m = Some(error.truncate().length());
    check.covariance_m2 = fit.covariance_m2;
    check.std_dev_m = fit.std_dev_m;
    check.intersection_angle_deg = Some(fit.intersection_angle_rad.to_degrees());
    check.rms_ray_residual_px = Some(fit.rms_residual_px);
    check.degenerate = fit.degenerate;
    let largest_std_m = fit.std_dev_m.map_or(f64::INFINITY, |s| s.max_element());
    check.weak_geometry = fit.degenerate || largest_std_m > 0.5 * options.max_point_error_m;
    check.outlier = !check.weak_geometry && error.length() > options.max_point_error_m;
    Ok(check)
}

/// QC of `file`'s measured pixels against the delivered `catalog` (never a truth).
pub fn observed_qc(
    file: &CheckPointFile,
    catalog: &ImageCatalog,
    options: &ObservedQcOptions,
) -> Result<ObservedQcReport> {
    let located = locate_observations(file, catalog)?;
    let mut residuals = Vec::new();
    for (p, indices) in file.points.iter().zip(&located) {
        for (o, &index) in p.observations.iter().zip(indices) {
            residuals.push(residual_of(catalog, &p.name, p.point_in_world, o, index, options.outlier_px));
        }
    }
    let points = (0..file.points.len()).map(|k| point_check(catalog, file, k, options)).collect::<Result<Vec<_>>>()?;
    let norms = |f: &dyn Fn(&ObservationResidual) -> bool| -> ResidualStats {
        ResidualStats::of(residuals.iter().filter(|r| f(r)).filter_map(|r| r.residual_norm_px))
    };
    let mut by_image: BTreeMap<usize, ()> = BTreeMap::new();
    for r in &residuals {
        by_image.insert(r.image_index, ());
    }
    let images: Vec<ImageResiduals> = by_image
        .keys()
        .map(|&i| ImageResiduals {
            camera: catalog.cameras[catalog.images[i].camera_index].name.clone(),
            image: catalog.images[i].image.clone(),
            stats: norms(&|r| r.image_index == i),
        })
        .collect();
    let mut cameras = Vec::new();
    for (ci, camera) in catalog.cameras.iter().enumerate() {
        let mine = |r: &ObservationResidual| catalog.images[r.image_index].camera_index == ci;
        let n_images = by_image.keys().filter(|&&i| catalog.images[i].camera_index == ci).count();
        if n_images > 0 {
            cameras.push(CameraResiduals { camera: camera.name.clone(), images: n_images, stats: norms(&mine) });
        }
    }
    let outliers = residuals.iter().filter(|r| r.outlier).count();
    let overall = norms(&|_| true);
    let checks = checks(&cameras, &points, residuals.len(), outliers, overall, options);
    let passed = checks.iter().all(|c| c.passed);
    Ok(ObservedQcReport {
        mode: "check_point_observations",
        check_point_file: file.path.clone(),
        check_points: file.points.len(),
        observations: residuals.len(),
        outliers,
        points_intersected: points.iter().filter(|p| p.intersected_in_world.is_some()).count(),
        points_well_determined: points.iter().filter(|p| !p.weak_geometry).count(),
        overall,
        cameras,
        images,
        residuals,
        points,
        passed,
        verdict: if passed { "pass" } else { "fail" },
        checks,
    })
}

fn checks(
    cameras: &[CameraResiduals],
    points: &[PointCheck],
    observations: usize,
    outliers: usize,
    overall: ResidualStats,
    o: &ObservedQcOptions,
) -> Vec<QcCheck> {
    let check = |name: String, value: f64, tolerance: f64, unit: &str| QcCheck {
        name,
        value,
        tolerance,
        unit: unit.into(),
        passed: value <= tolerance,
    };
    // No projected observation at all is a failure, never a vacuous pass.
    let mut out = vec![QcCheck {
        name: "observations whose check point projects into its image".into(),
        value: overall.observations as f64,
        tolerance: 1.0,
        unit: "count (at least)".into(),
        passed: overall.observations >= 1,
    }];
    for c in cameras {
        out.push(check(
            format!("camera {} RMS reprojection residual", c.camera),
            c.stats.rms_px,
            o.max_camera_rms_px,
            "px",
        ));
    }
    let fraction = if observations == 0 { 0.0 } else { outliers as f64 / observations as f64 };
    out.push(check(
        format!("outlier fraction (residual > {} px or not projected)", o.outlier_px),
        fraction,
        o.max_outlier_fraction,
        "fraction",
    ));
    let reliable: Vec<f64> = points.iter().filter(|p| !p.weak_geometry).filter_map(|p| p.error_norm_m).collect();
    if !reliable.is_empty() {
        let worst = reliable.iter().copied().fold(0.0, f64::max);
        let name = format!("largest intersection error vs survey ({} well-determined points)", reliable.len());
        out.push(check(name, worst, o.max_point_error_m, "m"));
    }
    out
}
