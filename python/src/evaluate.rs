//! `evaluate(gt, est, align=...)`: trajectory evaluation as `georay eval` (evo's APE / RPE, the
//! KITTI odometry metric) with the same options and defaults.

use std::path::PathBuf;

use georay::eval::{
    evaluate as lib_evaluate, read_pose_series, AlignMode, AssociationOptions, DeltaUnit, EvalOptions, GravityAxis,
    PoseRelation, RpeOptions,
};
use pyo3::prelude::*;

use crate::errors::{raise, IntoPy};

fn choice<T: Copy>(name: &str, value: &str, choices: &[(&str, T)]) -> PyResult<T> {
    choices.iter().find(|(k, _)| k.eq_ignore_ascii_case(value)).map(|(_, v)| *v).ok_or_else(|| {
        let names: Vec<&str> = choices.iter().map(|(k, _)| *k).collect();
        raise("InvalidInputError", format!("{name} must be one of {}, got {value:?}", names.join(", ")))
    })
}

/// Evaluates the estimate file `est` against the ground-truth file `gt` (TUM, KITTI, EuRoC, SBET,
/// georay CSV) as `georay eval --json` does: `align` none | origin | 4dof | se3 | sim3, APE and
/// RPE of `pose_relation` trans | rot | full | angle_deg | angle_rad, RPE over `rpe_delta`
/// `rpe_unit` (frames | m), the KITTI metric when `kitti_metric`. Returns a `georay.Result` with
/// the CLI's keys (`ape.stats.rmse`, `rpe.stats.mean`, `alignment.scale`, ...).
#[pyfunction]
#[pyo3(signature = (
    gt, est, *, align = "none", n_align = None, t_max_diff = 0.01, t_offset = 0.0, rpe_delta = 1.0,
    rpe_unit = "frames", pose_relation = "trans", kitti_metric = false, gravity_axis = "z", ref_times = None,
    est_times = None
))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    gt: PathBuf,
    est: PathBuf,
    align: &str,
    n_align: Option<usize>,
    t_max_diff: f64,
    t_offset: f64,
    rpe_delta: f64,
    rpe_unit: &str,
    pose_relation: &str,
    kitti_metric: bool,
    gravity_axis: &str,
    ref_times: Option<PathBuf>,
    est_times: Option<PathBuf>,
) -> PyResult<crate::result::Result> {
    use AlignMode as A;
    use PoseRelation as R;
    let options = EvalOptions {
        align: choice(
            "align",
            align,
            &[("none", A::None), ("origin", A::Origin), ("4dof", A::FourDof), ("se3", A::Se3), ("sim3", A::Sim3)],
        )?,
        n_align,
        association: AssociationOptions { max_diff_s: t_max_diff, est_offset_s: t_offset },
        relation: choice(
            "pose_relation",
            pose_relation,
            &[
                ("trans", R::Trans),
                ("rot", R::Rot),
                ("full", R::Full),
                ("angle_deg", R::AngleDeg),
                ("angle_rad", R::AngleRad),
            ],
        )?,
        rpe: RpeOptions {
            delta: rpe_delta,
            unit: choice("rpe_unit", rpe_unit, &[("frames", DeltaUnit::Frames), ("m", DeltaUnit::Metres)])?,
        },
        kitti_metric,
        gravity: choice(
            "gravity_axis",
            gravity_axis,
            &[("x", GravityAxis::X), ("y", GravityAxis::Y), ("z", GravityAxis::Z)],
        )?,
    };
    let summary = py
        .detach(|| -> georay::Result<_> {
            let reference = read_pose_series(&gt, ref_times.as_deref())?;
            let estimate = read_pose_series(&est, est_times.as_deref())?;
            Ok(lib_evaluate(&reference, &estimate, &options)?.summary)
        })
        .py_err()?;
    crate::result::Result::from_serialize(py, "evaluate", &summary)
}
