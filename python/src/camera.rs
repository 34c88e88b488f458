//! `georay.Camera`: the library's camera models (OpenCV pinhole + Brown-Conrady, OpenCV fisheye,
//! equirectangular) with `project(points) -> (uv, valid)` and `pixel_to_ray`.

use georay::camera::{BrownConrady, Camera as LibCamera, CameraModel, Intrinsics, KannalaBrandt, RejectReason};
use georay::fusion::project_batch::project_points_f64;
use georay::geometry::Pose;
use glam::{DVec2, DVec3};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{matrix_from_vec, points_arg_unchecked, points_to_array, pose_arg};
use crate::errors::{raise, IntoPy};

/// `project`'s `(uv, valid)`.
type Projected<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<bool>>);

/// A camera: model, image size, depth limits. Camera frame: x right, y down, z forward; pixels in
/// the OpenCV convention (the centre of the top-left pixel is (0, 0)).
///
/// Build with `Camera.pinhole`, `Camera.fisheye` or `Camera.equirectangular`.
#[pyclass(module = "georay", frozen, from_py_object)]
#[derive(Clone)]
pub struct Camera {
    pub inner: LibCamera,
}

fn intrinsics(fx: f64, fy: f64, cx: f64, cy: f64) -> PyResult<Intrinsics> {
    let i = Intrinsics { fx, fy, cx, cy };
    if i.is_valid() {
        Ok(i)
    } else {
        Err(raise("InvalidInputError", format!("intrinsics must be finite with positive focal lengths, got {i:?}")))
    }
}

fn size(width: i64, height: i64) -> PyResult<(u32, u32)> {
    match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => Ok((w, h)),
        _ => Err(raise("InvalidInputError", format!("image size must be positive, got {width} x {height}"))),
    }
}

fn limits(mut camera: LibCamera, min_depth_m: Option<f64>, max_range_m: Option<f64>) -> PyResult<LibCamera> {
    if let Some(d) = min_depth_m {
        if !(d.is_finite() && d >= 0.0) {
            return Err(raise("InvalidInputError", format!("min_depth_m must be finite and >= 0, got {d}")));
        }
        camera.min_depth_m = d;
    }
    if let Some(r) = max_range_m {
        if r.is_nan() || r <= 0.0 {
            return Err(raise("InvalidInputError", format!("max_range_m must be positive, got {r}")));
        }
        camera.max_range_m = r;
    }
    Ok(camera)
}

#[pymethods]
impl Camera {
    /// An OpenCV pinhole camera. `dist` is OpenCV's distortion vector `k1, k2, p1, p2[, k3[, k4, k5,
    /// k6]]` (4, 5 or 8 values; None = no distortion): the model of `cv2.projectPoints`.
    #[staticmethod]
    #[pyo3(signature = (width, height, fx, fy, cx, cy, dist = None, *, min_depth_m = None, max_range_m = None))]
    #[allow(clippy::too_many_arguments)]
    fn pinhole(
        width: i64,
        height: i64,
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        dist: Option<Vec<f64>>,
        min_depth_m: Option<f64>,
        max_range_m: Option<f64>,
    ) -> PyResult<Self> {
        let (w, h) = size(width, height)?;
        let distortion = match dist {
            Some(d) => BrownConrady::from_opencv(&d).py_err()?,
            None => BrownConrady::default(),
        };
        let camera = LibCamera::pinhole(w, h, intrinsics(fx, fy, cx, cy)?, distortion);
        Ok(Self { inner: limits(camera, min_depth_m, max_range_m)? })
    }

    /// An OpenCV fisheye (Kannala-Brandt) camera, `dist = (k1, k2, k3, k4)` as for
    /// `cv2.fisheye.projectPoints`.
    #[staticmethod]
    #[pyo3(signature = (width, height, fx, fy, cx, cy, dist = (0.0, 0.0, 0.0, 0.0), *, min_depth_m = None, max_range_m = None))]
    #[allow(clippy::too_many_arguments)]
    fn fisheye(
        width: i64,
        height: i64,
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        dist: (f64, f64, f64, f64),
        min_depth_m: Option<f64>,
        max_range_m: Option<f64>,
    ) -> PyResult<Self> {
        let (w, h) = size(width, height)?;
        let (k1, k2, k3, k4) = dist;
        if ![k1, k2, k3, k4].iter().all(|k| k.is_finite()) {
            return Err(raise("InvalidInputError", format!("fisheye coefficients must be finite, got {dist:?}")));
        }
        let camera = LibCamera::fisheye(w, h, intrinsics(fx, fy, cx, cy)?, KannalaBrandt { k1, k2, k3, k4 });
        Ok(Self { inner: limits(camera, min_depth_m, max_range_m)? })
    }

    /// A 360-degree equirectangular panorama of `width` x `height` pixels.
    #[staticmethod]
    #[pyo3(signature = (width, height, *, min_depth_m = None, max_range_m = None))]
    fn equirectangular(width: i64, height: i64, min_depth_m: Option<f64>, max_range_m: Option<f64>) -> PyResult<Self> {
        let (w, h) = size(width, height)?;
        Ok(Self { inner: limits(LibCamera::equirectangular(w, h), min_depth_m, max_range_m)? })
    }

    /// `"pinhole"`, `"fisheye"` or `"equirectangular"`.
    #[getter]
    fn model(&self) -> &'static str {
        match self.inner.model {
            CameraModel::Pinhole { .. } => "pinhole",
            CameraModel::Fisheye { .. } => "fisheye",
            CameraModel::Equirectangular => "equirectangular",
        }
    }

    /// Image width, pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width_px
    }

    /// Image height, pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height_px
    }

    /// Points nearer than this (z; range for equirectangular) are rejected, metres.
    #[getter]
    fn min_depth_m(&self) -> f64 {
        self.inner.min_depth_m
    }

    /// Points farther than this are rejected, metres (inf = no limit).
    #[getter]
    fn max_range_m(&self) -> f64 {
        self.inner.max_range_m
    }

    /// The 3x3 camera matrix K (None for equirectangular).
    #[getter]
    #[allow(non_snake_case)]
    fn K<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let i = match &self.inner.model {
            CameraModel::Pinhole { intrinsics, .. } | CameraModel::Fisheye { intrinsics, .. } => intrinsics,
            CameraModel::Equirectangular => return Ok(None),
        };
        matrix_from_vec(py, vec![i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0], 3).map(Some)
    }

    /// Projects (N, 3) points: camera-frame points, or world points when `camera_from_world` (4x4)
    /// is given. Returns `(uv, valid)`: (N, 2) float64 pixels (NaN where not valid) and an (N,)
    /// bool mask. A point is not valid when behind the camera (`z < min_depth_m`), beyond
    /// `max_range_m`, outside the distortion model's domain or outside the image;
    /// `reject_reasons` says which. f64 throughout, the GIL released while projecting.
    #[pyo3(signature = (points, camera_from_world = None))]
    fn project<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        camera_from_world: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Projected<'py>> {
        let (pixels, codes) = self.project_codes(py, points, camera_from_world)?;
        let valid: Vec<bool> = codes.iter().map(|&c| c == 0).collect();
        let uv = matrix_from_vec(py, pixels, 2)?;
        Ok((uv, valid.into_pyarray(py)))
    }

    /// Per point why it did not project: `""` when it did, else one of `behind_camera`,
    /// `outside_image`, `beyond_range`, `non_finite`, `outside_model_domain`.
    #[pyo3(signature = (points, camera_from_world = None))]
    fn reject_reasons<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        camera_from_world: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<&'static str>> {
        let (_, codes) = self.project_codes(py, points, camera_from_world)?;
        Ok(codes.iter().map(|&c| RejectReason::from_code(c).map_or("", RejectReason::as_str)).collect())
    }

    /// The unit rays (camera frame) through (N, 2) pixels, by iterative undistortion; an error
    /// naming the pixel when one has no ray.
    fn pixel_to_ray<'py>(&self, py: Python<'py>, uv: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pixels = crate::arrays::pixels_arg(uv, "uv")?;
        let camera = self.inner;
        let rays: Vec<DVec3> =
            py.detach(|| pixels.iter().map(|&p| camera.pixel_to_ray(p)).collect::<georay::Result<_>>()).py_err()?;
        points_to_array(py, &rays)
    }

    fn __repr__(&self) -> String {
        format!("Camera.{}({} x {} px)", self.model(), self.inner.width_px, self.inner.height_px)
    }
}

impl Camera {
    /// Pixels and reject codes of `points` (library `project_points_f64`, GIL released).
    fn project_codes<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        camera_from_world: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Vec<f64>, Vec<u32>)> {
        let points = points_arg_unchecked(points, "points")?;
        let pose = match camera_from_world {
            Some(m) => pose_arg(m, "camera_from_world")?,
            None => Pose::IDENTITY,
        };
        let slice = points.as_slice();
        let camera = self.inner;
        let projected = py.detach(|| {
            // u, v interleaved: the (N, 2) array's memory, filled in place as DVec2 (same layout).
            let mut pixels = vec![0.0f64; 2 * slice.len()];
            let mut codes = vec![0u32; slice.len()];
            let pixels_px: &mut [DVec2] = bytemuck::cast_slice_mut(&mut pixels);
            project_points_f64(&camera, &pose, slice, pixels_px, &mut codes).map(|()| (pixels, codes))
        });
        let (pixels, codes) = projected.py_err()?;
        // A non-finite input point is bad input here, as for every array argument (the library
        // marked it NonFinite; its first index is named).
        let non_finite = RejectReason::NonFinite.code();
        if let Some(i) = codes.iter().position(|&c| c == non_finite) {
            let p = slice[i];
            return Err(raise("InvalidInputError", format!("points[{i}] is not finite: ({}, {}, {})", p.x, p.y, p.z)));
        }
        Ok((pixels, codes))
    }
}
