//! Multi-ray intersection: pixel measurements in two or more images to the least-squares 3D point,
//! with per-ray residuals, covariance and a degeneracy flag for near-parallel rays.

use glam::{DMat3, DVec2, DVec3};
use serde::Serialize;

use super::image_catalog::ImageCatalog;
use crate::camera::{Camera, CameraModel, RejectReason};
use crate::{Error, Result};

/// Below this ratio of smallest to largest eigenvalue the normal matrix is treated as singular:
/// the solve is regularised toward the rays' origins and no covariance is given.
pub const SINGULAR_EIGENVALUE_RATIO: f64 = 1e-12;

/// Intersection settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntersectOptions {
    /// 1-sigma pixel noise of the measurements, pixels; None = estimate from the residuals
    /// (a posteriori, redundancy 2n - 3).
    pub pixel_sigma_px: Option<f64>,
    /// Rays whose largest pairwise angle is below this are flagged degenerate, radians (default 2 deg).
    pub min_intersection_angle_rad: f64,
}

impl Default for IntersectOptions {
    fn default() -> Self {
        Self { pixel_sigma_px: None, min_intersection_angle_rad: 2f64.to_radians() }
    }
}

/// A pixel measurement in one image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// Camera name.
    pub camera: String,
    /// Image file name.
    pub image: String,
    /// Measured pixel, OpenCV convention.
    pub pixel: DVec2,
}

impl Observation {
    /// Parse `CAMERA/IMAGE:U,V` (the image name may contain '/', the camera name may not).
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || Error::InvalidInput(format!("observation '{text}': expected CAMERA/IMAGE:U,V"));
        let (id, uv) = text.rsplit_once(':').ok_or_else(bad)?;
        let (camera, image) = id.split_once('/').ok_or_else(bad)?;
        let (u, v) = uv.split_once(',').ok_or_else(bad)?;
        let u: f64 = u.trim().parse().map_err(|_| bad())?;
        let v: f64 = v.trim().parse().map_err(|_| bad())?;
        if camera.is_empty() || image.is_empty() || !u.is_finite() || !v.is_finite() {
            return Err(bad());
        }
        Ok(Self { camera: camera.into(), image: image.into(), pixel: DVec2::new(u, v) })
    }
}

/// A ray in the mapping frame: `origin + t * direction`, direction unit length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorldRay {
    pub origin: DVec3,
    pub direction: DVec3,
}

/// The least-squares point of a bundle of rays and the conditioning of its normal equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayIntersection {
    /// The point minimising the sum of squared perpendicular distances to the rays.
    pub point: DVec3,
    /// `A = sum(I - d d^T)`, the normal matrix.
    pub normal_matrix: DMat3,
    /// Eigenvalues of A, ascending.
    pub eigenvalues: [f64; 3],
    /// Largest angle between two rays, radians.
    pub intersection_angle_rad: f64,
    /// A is (numerically) singular: the point is a regularised guess.
    pub singular: bool,
}

/// One ray's fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayResidual {
    /// Camera name.
    pub camera: String,
    /// Image file name.
    pub image: String,
    /// Measured pixel.
    pub pixel_measured: DVec2,
    /// The intersected point projected into this image; None when it does not project.
    pub pixel_reprojected: Option<DVec2>,
    /// Why it does not project, when it does not.
    pub reproject_reject: Option<RejectReason>,
    /// Distance between measured and reprojected pixel, pixels (None when not reprojected).
    pub residual_px: Option<f64>,
    /// Perpendicular distance from the point to the ray, metres.
    pub ray_distance_m: f64,
    /// Distance along the ray from the projection centre to the foot of the perpendicular, metres.
    pub along_ray_m: f64,
}

/// The result of [`intersect`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Intersection {
    /// Intersected point, mapping frame.
    pub point_in_world: DVec3,
    /// Per-ray residuals, in observation order.
    pub rays: Vec<RayResidual>,
    /// RMS of the reprojection residuals, pixels (0 when none reprojected).
    pub rms_residual_px: f64,
    /// Largest reprojection residual, pixels.
    pub max_residual_px: f64,
    /// 1-sigma perpendicular ray noise used for the covariance, metres.
    pub ray_sigma_m: f64,
    /// `ray_sigma_m^2 * A^-1`, m^2 (rows); None when A is singular.
    pub covariance_m2: Option<[[f64; 3]; 3]>,
    /// Square roots of the covariance diagonal (x, y, z), metres.
    pub std_dev_m: Option<DVec3>,
    /// Largest angle between two rays, radians.
    pub intersection_angle_rad: f64,
    /// Smallest eigenvalue of A (for two rays at angle a: 1 - cos a).
    pub smallest_eigenvalue: f64,
    /// Largest over smallest eigenvalue of A (f64::MAX when singular).
    pub condition_number: f64,
    /// Near-parallel rays: the angle is below the threshold or A is singular; the point is unreliable.
    pub degenerate: bool,
}

/// Intersect pixel measurements of images in `catalog`. Errors: fewer than two observations, an
/// image the catalogue does not have, a pixel outside its image or without a ray.
pub fn intersect(
    catalog: &ImageCatalog,
    observations: &[Observation],
    options: &IntersectOptions,
) -> Result<Intersection> {
    if observations.len() < 2 {
        return Err(Error::InvalidInput(format!(
            "intersection needs at least two observations, got {}",
            observations.len()
        )));
    }
    let mut rays = Vec::with_capacity(observations.len());
    let mut posed = Vec::with_capacity(observations.len());
    for obs in observations {
        let index = catalog.find(&obs.camera, &obs.image).ok_or_else(|| {
            Error::InvalidInput(format!("observation {}/{}: no such image in the project", obs.camera, obs.image))
        })?;
        let image = &catalog.images[index];
        let camera = &catalog.cameras[image.camera_index].camera;
        if !camera.contains_pixel(obs.pixel) {
            return Err(Error::InvalidInput(format!(
                "observation {}/{}: pixel ({}, {}) is outside the {}x{} image",
                obs.camera, obs.image, obs.pixel.x, obs.pixel.y, camera.width_px, camera.height_px
            )));
        }
        let ray_in_camera = camera
            .pixel_to_ray(obs.pixel)
            .map_err(|e| Error::InvalidInput(format!("observation {}/{}: {e}", obs.camera, obs.image)))?;
        let world_from_camera = image.camera_from_world.inverse();
        rays.push(WorldRay {
            origin: world_from_camera.translation,
            direction: world_from_camera.transform_vector(ray_in_camera).normalize(),
        });
        posed.push((camera, image.camera_from_world));
    }
    let fit = intersect_rays(&rays)?;
    let mut residuals = Vec::with_capacity(rays.len());
    let (mut sum_sq_px, mut max_px, mut reprojected) = (0.0, 0.0f64, 0usize);
    let (mut sum_sq_m, mut sum_depth_per_f) = (0.0, 0.0);
    for ((obs, ray), (camera, camera_from_world)) in observations.iter().zip(&rays).zip(&posed) {
        let offset = fit.point - ray.origin;
        let along_ray_m = offset.dot(ray.direction);
        let ray_distance_m = (offset - along_ray_m * ray.direction).length();
        sum_sq_m += ray_distance_m * ray_distance_m;
        sum_depth_per_f += along_ray_m.abs() / pixels_per_radian(camera);
        let projection = camera.project(camera_from_world.transform_point(fit.point));
        let (pixel_reprojected, reproject_reject, residual_px) = match projection {
            Ok(p) => {
                let r = p.pixel.distance(obs.pixel);
                sum_sq_px += r * r;
                max_px = max_px.max(r);
                reprojected += 1;
                (Some(p.pixel), None, Some(r))
            }
            Err(reason) => (None, Some(reason), None),
        };
        residuals.push(RayResidual {
            camera: obs.camera.clone(),
            image: obs.image.clone(),
            pixel_measured: obs.pixel,
            pixel_reprojected,
            reproject_reject,
            residual_px,
            ray_distance_m,
            along_ray_m,
        });
    }
    let n = rays.len() as f64;
    let ray_sigma_m = match options.pixel_sigma_px {
        // A pixel of noise at distance t moves the ray by about t / f metres.
        Some(sigma_px) => sigma_px.abs() * sum_depth_per_f / n,
        // Each ray gives two equations for three unknowns.
        None => (sum_sq_m / (2.0 * n - 3.0)).sqrt(),
    };
    let [lambda_min, _, lambda_max] = fit.eigenvalues;
    let covariance = (!fit.singular).then(|| fit.normal_matrix.inverse() * (ray_sigma_m * ray_sigma_m));
    let covariance_m2 = covariance.filter(|c| c.is_finite()).map(|c| c.transpose().to_cols_array_2d());
    let std_dev_m = covariance_m2.map(|c| DVec3::new(c[0][0], c[1][1], c[2][2]).max(DVec3::ZERO).map(f64::sqrt));
    Ok(Intersection {
        point_in_world: fit.point,
        rays: residuals,
        rms_residual_px: if reprojected > 0 { (sum_sq_px / reprojected as f64).sqrt() } else { 0.0 },
        max_residual_px: max_px,
        ray_sigma_m,
        covariance_m2,
        std_dev_m,
        intersection_angle_rad: fit.intersection_angle_rad,
        smallest_eigenvalue: lambda_min,
        condition_number: if fit.singular { f64::MAX } else { lambda_max / lambda_min },
        degenerate: fit.singular || fit.intersection_angle_rad < options.min_intersection_angle_rad,
    })
}

/// Least-squares intersection of rays: solves `sum(I - d d^T) x = sum(I - d d^T) o`. When the
/// rays are (numerically) parallel the system is regularised toward the mean origin and
/// `singular` is set; the point is always finite for finite rays.
pub fn intersect_rays(rays: &[WorldRay]) -> Result<RayIntersection> {
    if rays.len() < 2 {
        return Err(Error::InvalidInput(format!("intersection needs at least two rays, got {}", rays.len())));
    }
    if rays.iter().any(|r| !r.origin.is_finite() || !r.direction.is_finite() || r.direction.length_squared() == 0.0) {
        return Err(Error::InvalidInput("rays must have finite origins and non-zero finite directions".into()));
    }
    let mut a = DMat3::ZERO;
    let mut b = DVec3::ZERO;
    let mut mean_origin = DVec3::ZERO;
    for ray in rays {
        let d = ray.direction.normalize();
        let projector = DMat3::IDENTITY - outer(d, d);
        a += projector;
        b += projector * ray.origin;
        mean_origin += ray.origin / rays.len() as f64;
    }
    let eigenvalues = symmetric_eigenvalues(&a);
    let singular = eigenvalues[0].is_nan() || eigenvalues[0] <= SINGULAR_EIGENVALUE_RATIO * eigenvalues[2];
    let point = if singular {
        let eps = 1e-9 * eigenvalues[2].max(1.0);
        (a + DMat3::IDENTITY * eps).inverse() * (b + mean_origin * eps)
    } else {
        a.inverse() * b
    };
    if !point.is_finite() {
        return Err(Error::Degenerate("ray intersection has no finite solution".into()));
    }
    let mut max_angle_rad = 0.0f64;
    for (i, ri) in rays.iter().enumerate() {
        for rj in &rays[i + 1..] {
            let cos = ri.direction.normalize().dot(rj.direction.normalize()).clamp(-1.0, 1.0);
            max_angle_rad = max_angle_rad.max(cos.acos());
        }
    }
    Ok(RayIntersection { point, normal_matrix: a, eigenvalues, intersection_angle_rad: max_angle_rad, singular })
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Angular resolution of a camera, pixels per radian at the image centre.
fn pixels_per_radian(camera: &Camera) -> f64 {
    match &camera.model {
        CameraModel::Pinhole { intrinsics, .. } | CameraModel::Fisheye { intrinsics, .. } => {
            0.5 * (intrinsics.fx + intrinsics.fy)
        }
        CameraModel::Equirectangular => f64::from(camera.width_px) / std::f64::consts::TAU,
    }
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (the registration Jacobi solver; rows as arrays).
fn symmetric_eigenvalues(m: &DMat3) -> [f64; 3] {
    crate::geometry::linalg::symmetric_eigen(&m.transpose().to_cols_array_2d()).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_eigenvalues_of_two_ray_normal_matrix() {
        let angle = 0.3f64;
        let d1 = DVec3::X;
        let d2 = DVec3::new(angle.cos(), angle.sin(), 0.0);
        let a = DMat3::IDENTITY * 2.0 - outer(d1, d1) - outer(d2, d2);
        let ev = symmetric_eigenvalues(&a);
        let expected = [1.0 - angle.cos(), 1.0 + angle.cos(), 2.0];
        for (got, want) in ev.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "eigenvalues {ev:?}, expected {expected:?}");
        }
    }

    #[test]
    fn parse_observation() {
        let o = Observation::parse("front_left/000003.png:12.5,40").unwrap();
        assert_eq!(
            (o.camera.as_str(), o.image.as_str(), o.pixel),
            ("front_left", "000003.png", DVec2::new(12.5, 40.0))
        );
        assert!(Observation::parse("front_left:1,2").is_err());
        assert!(Observation::parse("a/b:1").is_err());
        assert!(Observation::parse("a/b:nan,1").is_err());
    }
}
