//! The `georay` Python module (`georay._georay`, re-exported by `georay/__init__.py`): numpy in and
//! out over the library's entry points; one device per process; library errors as `georay.Error`.
//!
//! Each file binds one part of the library and registers itself in [`_georay`]; a new capability
//! (odometry, objects) is a new file with its `#[pyfunction]`s, one line here and its stubs in
//! `pysrc/georay/_georay.pyi`.

mod apps;
mod arrays;
mod camera;
mod device;
mod errors;
mod evaluate;
mod json;
mod objects;
mod odometry;
mod points_io;
mod project;
mod register;
mod render;
mod result;
mod sim;
mod timing;
mod trajectory;

use pyo3::prelude::*;

/// The native part of `georay`; import `georay`, not this module.
#[pymodule]
fn _georay(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // As the CLI's main: Mesa's device-select layer would print "XDG_RUNTIME_DIR is invalid" on
    // every adapter probe of a headless machine; georay picks its adapter itself.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    // The library's warnings (skipped images, repeated timestamps...) on stderr as in the CLI,
    // unless RUST_LOG says otherwise; a host that installed its own subscriber keeps it.
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
    m.add_class::<camera::Camera>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_class::<project::Project>()?;
    m.add_class::<register::RegistrationResult>()?;
    m.add_class::<result::Result>()?;
    m.add_class::<render::View>()?;
    m.add_function(wrap_pyfunction!(device::device_info, m)?)?;
    m.add_function(wrap_pyfunction!(points_io::read_points, m)?)?;
    m.add_function(wrap_pyfunction!(points_io::write_points, m)?)?;
    m.add_function(wrap_pyfunction!(register::register, m)?)?;
    m.add_function(wrap_pyfunction!(project::colorize, m)?)?;
    m.add_function(wrap_pyfunction!(project::backproject, m)?)?;
    m.add_function(wrap_pyfunction!(project::intersect, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(objects::objects, m)?)?;
    m.add_function(wrap_pyfunction!(apps::lanes, m)?)?;
    m.add_function(wrap_pyfunction!(apps::plots, m)?)?;
    m.add_function(wrap_pyfunction!(render::render_points, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(odometry::odometry, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::_borrows_points, m)?)?;
    m.add_function(wrap_pyfunction!(timing::_rust_register_s, m)?)?;
    m.add_function(wrap_pyfunction!(timing::_rust_project_s, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
