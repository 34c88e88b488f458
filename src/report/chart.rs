//! Line charts of the report (time series, paths, per-scan figures), drawn with the plotters crate
//! on its bitmap backend. Text uses the DejaVu Sans georay-render compiles in, registered once with
//! plotters' ab_glyph font registry, so a chart never reads a system font and is byte-identical on
//! every machine.

use std::sync::OnceLock;

use georay_render::overlay::Font;
use georay_render::RgbaImage;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::error::{Error, Result};

/// One line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// RGBA colour.
    pub color: [u8; 4],
    /// Points `(x, y)` in data units, drawn in order; a non-finite point breaks the line.
    pub points: Vec<[f64; 2]>,
}

/// A line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Same scale on both axes (top views).
    pub equal_aspect: bool,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
}

/// Distinct colours for series (colour-blind safe: Okabe-Ito).
pub const PALETTE: [[u8; 4]; 6] = [
    [0, 114, 178, 255],
    [213, 94, 0, 255],
    [0, 158, 115, 255],
    [204, 121, 167, 255],
    [230, 159, 0, 255],
    [86, 180, 233, 255],
];
/// Ground-truth colour.
pub const GREY: [u8; 4] = [90, 90, 90, 255];

/// The family name the shipped face is registered under in plotters.
const FAMILY: &str = "georay-sans";
const TEXT_PX: u32 = 14;
const TITLE_PX: u32 = 18;
const MARGIN_PX: u32 = 12;
const X_LABEL_AREA_PX: u32 = 48;
const Y_LABEL_AREA_PX: u32 = 78;
/// A line keeps at most this many points per pixel of plot width (stride decimation).
const POINTS_PER_PIXEL: usize = 2;

/// Register the shipped font with plotters once per process.
fn font_registered() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, Font::dejavu_sans_ttf())
                .map_err(|_| "DejaVuSans.ttf is not a font plotters can read".to_string())
        })
        .clone()
        .map_err(Error::Font)
}

/// Axis range of finite values, padded by 4 % (a constant gets +-50 % of its magnitude, or +-0.5).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.04 * (hi - lo) } else { lo.abs().max(1.0) * 0.5 };
    (lo - pad, hi + pad)
}

/// The finite runs of a series after stride decimation (the last point always kept), each run a
/// polyline of its own so a non-finite sample shows as a gap, never as a line to infinity.
fn decimated_runs(points: &[[f64; 2]], max_points: usize) -> Vec<Vec<(f64, f64)>> {
    let stride = points.len().div_ceil(max_points.max(2)).max(1);
    let mut kept: Vec<&[f64; 2]> = points.iter().step_by(stride).collect();
    if let Some(last) = points.last().filter(|_| (points.len() - 1) % stride != 0) {
        kept.push(last);
    }
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in kept {
        if p[0].is_finite() && p[1].is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push((p[0], p[1]));
            }
        } else if runs.last().is_some_and(|run| !run.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|run| !run.is_empty());
    runs
}

/// Decimals a tick label needs when about `ticks` ticks span `span` (step 1, 2 or 5 x 10^k: the
/// decimals of 10^k; none for steps of 1 and above).
fn label_decimals(span: f64, ticks: f64) -> usize {
    let step = (span / ticks).max(f64::MIN_POSITIVE);
    let power = step.log10().floor() + if step / 10f64.powf(step.log10().floor()) >= 7.5 { 1.0 } else { 0.0 };
    (-power).clamp(0.0, 6.0) as usize
}

fn rgb(color: [u8; 4]) -> RGBColor {
    RGBColor(color[0], color[1], color[2])
}

fn chart_error(e: impl std::fmt::Display) -> Error {
    Error::Chart(e.to_string())
}

impl LineChart {
    /// The legend place (a corner or a side's middle) whose quarter-width by third-height box holds
    /// the fewest data points (ties go to the earlier place in the list), so it hides what it least can.
    fn legend_corner(&self, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
        use SeriesLabelPosition as P;
        // (place, right side, vertical band: 2 upper, 1 middle, 0 lower)
        let places = [
            (P::UpperRight, true, 2),
            (P::UpperLeft, false, 2),
            (P::LowerRight, true, 0),
            (P::LowerLeft, false, 0),
            (P::MiddleRight, true, 1),
            (P::MiddleLeft, false, 1),
        ];
        let inside = |right: bool, band: i32, p: &[f64; 2]| {
            let u = (p[0] - x0) / (x1 - x0);
            let v = (p[1] - y0) / (y1 - y0);
            let in_band = (v * 3.0).floor().clamp(0.0, 2.0) as i32 == band;
            (if right { u >= 0.75 } else { u <= 0.25 }) && in_band
        };
        let count = |right, band| self.series.iter().flat_map(|s| &s.points).filter(|p| inside(right, band, p)).count();
        places
            .into_iter()
            .enumerate()
            .min_by_key(|(k, (_, right, band))| (count(*right, *band), *k))
            .map_or(P::UpperRight, |(_, (place, _, _))| place)
    }

    /// Draw the chart into an opaque RGBA image.
    pub fn draw(&self) -> Result<RgbaImage> {
        font_registered()?;
        let (width, height) = (self.width_px.max(64), self.height_px.max(64));
        let mut rgb_buffer = vec![255u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb_buffer, (width, height)).into_drawing_area();
            root.fill(&WHITE).map_err(chart_error)?;
            let area = root.titled(&self.title, (FAMILY, TITLE_PX).into_font().color(&BLACK)).map_err(chart_error)?;
            let (area_w, area_h) = area.dim_in_pixel();
            // ChartBuilder splits the area exactly by margins and label areas: the plot's pixels.
            let plot_w = f64::from(area_w.saturating_sub(2 * MARGIN_PX + Y_LABEL_AREA_PX).max(10));
            let plot_h = f64::from(area_h.saturating_sub(2 * MARGIN_PX + X_LABEL_AREA_PX).max(10));
            let all = || self.series.iter().flat_map(|s| s.points.iter());
            let (mut x0, mut x1) = range(all().map(|p| p[0]));
            let (mut y0, mut y1) = range(all().map(|p| p[1]));
            if self.equal_aspect {
                // Widen the tighter axis so one data unit is as many pixels on both axes.
                let per_px = ((x1 - x0) / plot_w).max((y1 - y0) / plot_h);
                let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
                (x0, x1) = (cx - 0.5 * per_px * plot_w, cx + 0.5 * per_px * plot_w);
                (y0, y1) = (cy - 0.5 * per_px * plot_h, cy + 0.5 * per_px * plot_h);
            }
            let mut chart = ChartBuilder::on(&area)
                .margin(MARGIN_PX)
                .x_label_area_size(X_LABEL_AREA_PX)
                .y_label_area_size(Y_LABEL_AREA_PX)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(chart_error)?;
            let label_font = (FAMILY, TEXT_PX).into_font();
            let (x_decimals, y_decimals) = (label_decimals(x1 - x0, 8.0), label_decimals(y1 - y0, 6.0));
            let x_format = |v: &f64| format!("{v:.x_decimals$}");
            let y_format = |v: &f64| format!("{v:.y_decimals$}");
            chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .label_style(label_font.clone())
                .axis_desc_style(label_font.clone())
                .x_labels(8)
                .y_labels(6)
                .x_label_formatter(&x_format)
                .y_label_formatter(&y_format)
                .light_line_style(RGBColor(240, 240, 240))
                .bold_line_style(RGBColor(222, 222, 222))
                .draw()
                .map_err(chart_error)?;
            let max_points = plot_w as usize * POINTS_PER_PIXEL;
            for s in &self.series {
                let color = rgb(s.color);
                for (k, run) in decimated_runs(&s.points, max_points).into_iter().enumerate() {
                    let drawn = chart.draw_series(LineSeries::new(run, color.stroke_width(2))).map_err(chart_error)?;
                    if k == 0 {
                        drawn
                            .label(s.label.as_str())
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
                    }
                }
            }
            if self.series.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .label_font(label_font)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(self.legend_corner((x0, x1), (y0, y1)))
                    .draw()
                    .map_err(chart_error)?;
            }
            root.present().map_err(chart_error)?;
        }
        let rgba = rgb_buffer.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        RgbaImage::from_rgba(width, height, rgba).map_err(|e| chart_error(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(series: Vec<Series>, equal_aspect: bool) -> LineChart {
        LineChart {
            title: "title".into(),
            x_label: "x, s".into(),
            y_label: "y, m".into(),
            series,
            equal_aspect,
            width_px: 400,
            height_px: 300,
        }
    }

    fn count(image: &RgbaImage, color: [u8; 4]) -> usize {
        let mut n = 0;
        for y in 0..300 {
            for x in 0..400 {
                n += usize::from(image.pixel(x, y) == Some(color));
            }
        }
        n
    }

    #[test]
    fn draws_every_series_in_its_colour_deterministically() {
        let a = Series { label: "a".into(), color: PALETTE[0], points: vec![[0.0, 0.0], [10.0, 5.0]] };
        let b = Series { label: "b".into(), color: PALETTE[1], points: vec![[0.0, 5.0], [10.0, 0.0]] };
        let c = chart(vec![a, b], false);
        let image = c.draw().unwrap();
        assert!(count(&image, PALETTE[0]) > 200, "series a drawn");
        assert!(count(&image, PALETTE[1]) > 200, "series b drawn");
        assert_eq!(image, c.draw().unwrap(), "same chart, same pixels");
    }

    #[test]
    fn non_finite_points_break_the_line_and_never_set_the_range() {
        let runs = decimated_runs(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 1.0], [3.0, 2.0]], 100);
        assert_eq!(runs, vec![vec![(0.0, 0.0)], vec![(2.0, 1.0), (3.0, 2.0)]]);
        assert_eq!(range([1.0, f64::INFINITY, 3.0].into_iter()), (1.0 - 0.08, 3.0 + 0.08));
        let s = Series { label: "gap".into(), color: PALETTE[2], points: vec![[0.0, f64::NAN], [f64::NAN, 1.0]] };
        assert!(chart(vec![s], true).draw().is_ok(), "an all-NaN series draws an empty chart");
    }

    #[test]
    fn decimation_keeps_the_last_point() {
        let points: Vec<[f64; 2]> = (0..1001).map(|k| [k as f64, 0.0]).collect();
        let runs = decimated_runs(&points, 100);
        let run = &runs[0];
        assert!(run.len() <= 102);
        assert_eq!(run.last(), Some(&(1000.0, 0.0)));
    }

    #[test]
    fn tick_labels_carry_the_decimals_their_step_needs() {
        assert_eq!(label_decimals(4000.0, 8.0), 0, "step 500");
        assert_eq!(label_decimals(2.5, 8.0), 1, "step 0.2 or 0.5");
        assert_eq!(label_decimals(0.7, 6.0), 1, "step 0.1");
        assert_eq!(label_decimals(0.03, 6.0), 3, "step 0.005");
    }

    #[test]
    fn legend_goes_where_the_data_is_not() {
        let line = |y: f64| Series {
            label: "l".into(),
            color: PALETTE[0],
            points: (0..=100).map(|k| [f64::from(k), y]).collect(),
        };
        let place = |c: &LineChart| format!("{:?}", c.legend_corner((0.0, 100.0), (0.0, 100.0)));
        assert_eq!(place(&chart(vec![line(10.0)], false)), "UpperRight");
        assert_eq!(place(&chart(vec![line(90.0)], false)), "LowerRight");
        assert_eq!(place(&chart(vec![line(10.0), line(90.0)], false)), "MiddleRight");
    }
}
