//! Which plot the user means: the plot holding a point, or a plot named by id (its centre on the
//! ground); a point outside every plot is an error naming the nearest plot.

use glam::{DVec2, DVec3};

use super::layout::Layout;
use crate::{Error, Result};

/// What the user selected.
#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// A point in the mapping frame, metres.
    Point(DVec3),
    /// A plot id of the layout.
    Plot(String),
}

/// The selected plot (index into the layout) and the point to show: the given point, or the
/// plot's vertex centroid at `ground_z_m` (0 when unknown).
pub fn resolve(
    layout: &Layout,
    selection: &Selection,
    ground_z_m: impl Fn(usize) -> Option<f64>,
) -> Result<(usize, DVec3)> {
    match selection {
        Selection::Point(p) => {
            if !p.is_finite() {
                return Err(Error::InvalidInput(format!("point {p} is not finite")));
            }
            match layout.plot_at(p.truncate()) {
                Some(i) => Ok((i, *p)),
                None => {
                    let nearest = layout
                        .nearest(p.truncate())
                        .map(|(i, d)| format!("; the nearest plot is '{}', {d:.2} m away", layout.plots[i].id))
                        .unwrap_or_default();
                    Err(Error::InvalidInput(format!(
                        "point ({:.3}, {:.3}) lies outside every plot of {}{nearest}",
                        p.x,
                        p.y,
                        layout.path.display()
                    )))
                }
            }
        }
        Selection::Plot(id) => {
            let i = layout.find(id).ok_or_else(|| {
                let some: Vec<&str> = layout.plots.iter().take(5).map(|p| p.id.as_str()).collect();
                Error::InvalidInput(format!(
                    "{} has no plot '{id}' ({} plots, e.g. {})",
                    layout.path.display(),
                    layout.plots.len(),
                    some.join(", ")
                ))
            })?;
            let ring = &layout.plots[i].ring_m;
            let centre = ring.iter().copied().sum::<DVec2>() / ring.len().max(1) as f64;
            Ok((i, centre.extend(ground_z_m(i).unwrap_or(0.0))))
        }
    }
}
