//! `render_points(xyz, colors, view) -> HxWx3 uint8` on georay-render (headless, on the process's
//! device; lavapipe will do) and `georay.View`, where to look from.

use georay::report::draw::render_error;
use georay_render::{ColorMap, EyeDomeLighting, PointCloudRenderer, PointColors, PointScene, View as LibView};
use glam::{DVec3, Vec2};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::arrays::points_arg;
use crate::device::DEVICE;
use crate::errors::{raise, IntoPy};

#[derive(Clone, Copy)]
enum Kind {
    /// Perspective from `eye` towards `target`.
    LookAt { eye_m: DVec3, target_m: DVec3, up: DVec3, fov_y_deg: f64 },
    /// Orthographic top view centred on `center` (z is ignored), `metres_per_px`.
    Top { center_m: DVec3, metres_per_px: f64 },
}

/// Where to look from: `View.look_at(...)` (perspective) or `View.top(...)` (orthographic, looking
/// down -z). Coordinates are in the points' frame, in float64: the renderer's f32 positions are
/// taken relative to the view's target, so mapping-frame (UTM) coordinates draw without loss.
#[pyclass(module = "georay", frozen, from_py_object)]
#[derive(Clone)]
pub struct View {
    kind: Kind,
    width: u32,
    height: u32,
    point_size_px: f32,
    background: [u8; 4],
    eye_dome: bool,
}

fn size(width: u32, height: u32) -> PyResult<(u32, u32)> {
    if width == 0 || height == 0 || width > 16384 || height > 16384 {
        return Err(raise("InvalidInputError", format!("view size must be 1..=16384 px, got {width} x {height}")));
    }
    Ok((width, height))
}

fn finite3(name: &str, v: (f64, f64, f64)) -> PyResult<DVec3> {
    let p = DVec3::new(v.0, v.1, v.2);
    if p.is_finite() {
        Ok(p)
    } else {
        Err(raise("InvalidInputError", format!("{name} must be finite, got {v:?}")))
    }
}

#[pymethods]
impl View {
    /// A perspective view from `eye` towards `target` (`up` not parallel to the view direction),
    /// vertical field of view `fov_deg`.
    #[staticmethod]
    #[pyo3(signature = (width, height, eye, target, *, up = (0.0, 0.0, 1.0), fov_deg = 55.0, point_size_px = 2.0, background = (18, 20, 26), eye_dome = true))]
    #[allow(clippy::too_many_arguments)]
    fn look_at(
        width: u32,
        height: u32,
        eye: (f64, f64, f64),
        target: (f64, f64, f64),
        up: (f64, f64, f64),
        fov_deg: f64,
        point_size_px: f32,
        background: (u8, u8, u8),
        eye_dome: bool,
    ) -> PyResult<Self> {
        let (width, height) = size(width, height)?;
        let (eye_m, target_m, up) = (finite3("eye", eye)?, finite3("target", target)?, finite3("up", up)?);
        if (target_m - eye_m).length() < 1e-6 || up.cross(target_m - eye_m).length() < 1e-9 * up.length() {
            return Err(raise(
                "InvalidInputError",
                "eye and target must differ and up must not be parallel to the view",
            ));
        }
        if !(fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(raise("InvalidInputError", format!("fov_deg must be within (0, 180), got {fov_deg}")));
        }
        let kind = Kind::LookAt { eye_m, target_m, up, fov_y_deg: fov_deg };
        Ok(Self {
            kind,
            width,
            height,
            point_size_px,
            background: [background.0, background.1, background.2, 255],
            eye_dome,
        })
    }

    /// An orthographic top view centred on `center` (x, y; z ignored), `metres_per_px` per pixel.
    #[staticmethod]
    #[pyo3(signature = (width, height, center, metres_per_px, *, point_size_px = 2.0, background = (18, 20, 26), eye_dome = true))]
    #[allow(clippy::too_many_arguments)]
    fn top(
        width: u32,
        height: u32,
        center: (f64, f64, f64),
        metres_per_px: f64,
        point_size_px: f32,
        background: (u8, u8, u8),
        eye_dome: bool,
    ) -> PyResult<Self> {
        let (width, height) = size(width, height)?;
        if !(metres_per_px.is_finite() && metres_per_px > 0.0) {
            return Err(raise("InvalidInputError", format!("metres_per_px must be positive, got {metres_per_px}")));
        }
        let kind = Kind::Top { center_m: finite3("center", center)?, metres_per_px };
        Ok(Self {
            kind,
            width,
            height,
            point_size_px,
            background: [background.0, background.1, background.2, 255],
            eye_dome,
        })
    }

    fn __repr__(&self) -> String {
        let kind = match self.kind {
            Kind::LookAt { .. } => "look_at",
            Kind::Top { .. } => "top",
        };
        format!("View.{kind}({} x {} px)", self.width, self.height)
    }
}

impl View {
    /// The renderer's view relative to `origin` (subtracted from the points in f64), given the
    /// points' height range (for the top view's clipping).
    fn lib_view(&self, origin: DVec3, z_range_m: (f64, f64)) -> LibView {
        let mut view = match self.kind {
            Kind::LookAt { eye_m, target_m, up, fov_y_deg } => LibView::look_at(
                self.width,
                self.height,
                (eye_m - origin).as_vec3(),
                (target_m - origin).as_vec3(),
                up.as_vec3(),
                (fov_y_deg as f32).to_radians(),
            ),
            Kind::Top { center_m, metres_per_px } => {
                let c = center_m - origin;
                let (lo, hi) = ((z_range_m.0 - origin.z) as f32, (z_range_m.1 - origin.z) as f32);
                LibView::top_orthographic(
                    self.width,
                    self.height,
                    Vec2::new(c.x as f32, c.y as f32),
                    metres_per_px as f32,
                    lo,
                    hi,
                )
            }
        };
        view.point_size_px = self.point_size_px;
        view.background = self.background;
        view.eye_dome = self.eye_dome.then(EyeDomeLighting::default);
        view
    }

    fn origin(&self) -> DVec3 {
        match self.kind {
            Kind::LookAt { target_m, .. } => target_m,
            Kind::Top { center_m, .. } => center_m,
        }
    }
}

/// The top view that shows every point (800 px on the long side).
fn fitting_top(points: &[DVec3]) -> View {
    let (lo, hi) = points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
    let extent = (hi - lo).max(DVec3::splat(1e-3));
    let long_px = 800.0;
    let metres_per_px = extent.x.max(extent.y) * 1.05 / long_px;
    let (w, h) = if extent.x >= extent.y {
        (long_px, (extent.y * 1.05 / metres_per_px).clamp(64.0, long_px))
    } else {
        ((extent.x * 1.05 / metres_per_px).clamp(64.0, long_px), long_px)
    };
    let kind = Kind::Top { center_m: (lo + hi) * 0.5, metres_per_px };
    View { kind, width: w as u32, height: h as u32, point_size_px: 2.0, background: [18, 20, 26, 255], eye_dome: true }
}

/// Renders (N, 3) points to an (H, W, 3) uint8 image (a notebook shows it with `plt.imshow`).
/// `colors`: None (coloured by height, turbo), (N, 3) uint8 RGB, or (N,) float scalars (turbo
/// over their min-max range). `view`: a `georay.View`; None = a top
/// view that fits the points. Needs a GPU adapter (lavapipe will do): else `georay.NoAdapterError`.
#[pyfunction]
#[pyo3(signature = (xyz, colors = None, view = None))]
pub fn render_points<'py>(
    py: Python<'py>,
    xyz: &Bound<'py, PyAny>,
    colors: Option<&Bound<'py, PyAny>>,
    view: Option<View>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let points = points_arg(xyz, "xyz")?;
    let points = points.as_slice();
    let n = points.len();
    let rgb: Option<Vec<[u8; 3]>>;
    let scalar: Vec<f32>;
    match colors {
        None => {
            rgb = None;
            scalar = points.iter().map(|p| p.z as f32).collect();
        }
        Some(c) => {
            let array = c.cast::<PyUntypedArray>().map_err(|_| PyTypeError::new_err("colors must be a numpy array"))?;
            if array.ndim() == 2 {
                let a = c.cast::<PyArray2<u8>>().map_err(|_| {
                    PyTypeError::new_err(format!("(N, 3) colors must be uint8, got dtype {}", array.dtype()))
                })?;
                let view = a.readonly();
                let arr = view.as_array();
                if arr.shape() != [n, 3] {
                    return Err(raise(
                        "InvalidInputError",
                        format!("colors must have shape ({n}, 3), got {:?}", arr.shape()),
                    ));
                }
                rgb = Some(arr.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect());
                scalar = Vec::new();
            } else {
                let values = crate::arrays::f64_vec_arg(c, "colors")?;
                if values.len() != n {
                    return Err(raise(
                        "InvalidInputError",
                        format!("colors has {} values for {n} points", values.len()),
                    ));
                }
                rgb = None;
                scalar = values.iter().map(|&v| v as f32).collect();
            }
        }
    }
    let view = view.unwrap_or_else(|| fitting_top(points));
    let image = py
        .detach(|| -> georay::Result<_> {
            let ctx = DEVICE.get()?;
            let origin = view.origin();
            let positions: Vec<[f32; 3]> = points.iter().map(|&p| (p - origin).as_vec3().to_array()).collect();
            let z_range = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.z), b.max(p.z)));
            let colors = match &rgb {
                Some(c) => PointColors::Rgb(c),
                None => {
                    let (min, max) =
                        scalar.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                    PointColors::Scalar { values: &scalar, map: ColorMap::Turbo, min, max: max.max(min + 1e-6) }
                }
            };
            let scene = PointScene { positions: &positions, colors };
            let renderer = PointCloudRenderer::new(&ctx.device);
            renderer.render(&ctx.device, &ctx.queue, &scene, &view.lib_view(origin, z_range)).map_err(render_error)
        })
        .py_err()?;
    let (w, h) = (image.width as usize, image.height as usize);
    let rgb: Vec<u8> = image.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    Array3::from_shape_vec((h, w, 3), rgb)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| raise("Error", format!("internal shape error: {e}")))
}
