//! The sections of the report page (dataset, trajectory, calibration QC, gallery, colorization,
//! evaluation, lane ROIs, plots, odometry), each written from report.json's value through [`Page`].

use serde_json::Value;

use super::html_page::{escape, Page, STYLE};

/// The whole page of `report` (report.json's value).
pub fn report_html(report: &Value) -> String {
    let mut p = Page::new(report);
    p.push("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>georay QC report</title>");
    p.push(&format!("<style>{STYLE}</style></head><body>"));
    p.push(&format!(
        "<h1>georay QC report</h1><p>Written by georay {}; every number on this page is in <a href=\"report.json\">report.json</a>.</p>",
        p.text("/georay_version")
    ));
    if p.exists("/device_note") {
        p.push(&format!("<p class=\"note\">{}</p>", p.text("/device_note")));
    }
    for k in 0..p.len("/projects") {
        project_section(&mut p, &format!("/projects/{k}"));
    }
    outputs_sections(&mut p);
    p.push("</body></html>");
    p.finish()
}

fn project_section(p: &mut Page, at: &str) {
    let s = format!("{at}/summary");
    p.push(&format!("<h2>Dataset {}</h2>", p.text(&format!("{s}/name"))));
    let row = |label: &'static str, field: &str, d: Option<usize>| (label, format!("{s}/{field}"), d);
    p.kv_table(&[
        row("project", "project", None),
        row("LiDAR points", "points", Some(0)),
        row("images", "images", Some(0)),
        row("images outside the trajectory", "images_outside_trajectory", Some(0)),
        row("time start, s", "time_start_s", Some(3)),
        row("time end, s", "time_end_s", Some(3)),
        row("duration, s", "duration_s", Some(3)),
        row("trajectory length, m", "trajectory_length_m", Some(2)),
    ]);
    let cameras = [
        ("camera", "name", None),
        ("model", "model", None),
        ("width, px", "width_px", Some(0)),
        ("height, px", "height_px", Some(0)),
        ("images", "images", Some(0)),
    ];
    p.list_table(&format!("{s}/cameras"), &cameras, 50);
    p.list_table(&format!("{s}/lidars"), &[("LiDAR", "name", None), ("points", "points", Some(0))], 50);
    p.figures(&format!("{at}/map_figures"));
    let t = format!("{at}/trajectory");
    p.push("<h2>Trajectory quality</h2>");
    let row = |label: &'static str, field: &str, d: Option<usize>| (label, format!("{t}/{field}"), d);
    p.kv_table(&[
        row("poses", "poses", Some(0)),
        row("median rate, Hz", "rate_hz", Some(2)),
        row("gap threshold, s", "gap_threshold_s", Some(4)),
        row("gaps", "gaps", Some(0)),
        row("largest gap, s", "largest_gap_s", Some(4)),
        row("mean speed, m/s", "mean_speed_mps", Some(3)),
        row("max speed, m/s", "max_speed_mps", Some(3)),
    ]);
    let gaps = [("gap start, s", "start_s", Some(3)), ("duration, s", "duration_s", Some(4))];
    p.list_table(&format!("{t}/gap_list"), &gaps, 20);
    p.figures(&format!("{at}/trajectory_figures"));
    accuracy_part(p, &format!("{at}/sbet_accuracy"), &format!("{at}/sbet_accuracy_note"));
    calibration_section(p, &format!("{at}/calibration"));
}

fn accuracy_part(p: &mut Page, at: &str, note: &str) {
    p.push("<h3>SBET accuracy</h3>");
    if !p.exists(at) {
        p.push(&format!("<p class=\"note\">{}</p>", p.text(note)));
        return;
    }
    p.kv_table(&[
        ("file", format!("{at}/file"), None),
        ("records", format!("{at}/records"), Some(0)),
        ("first record, s", format!("{at}/time_span_s/0"), Some(3)),
        ("last record, s", format!("{at}/time_span_s/1"), Some(3)),
    ]);
    let mut t = String::from("<table><tr><th>RMS</th><th>median</th><th>p95</th><th>max</th></tr>");
    for (label, field) in [
        ("north, m", "north_rms_m"),
        ("east, m", "east_rms_m"),
        ("down, m", "down_rms_m"),
        ("horizontal, m", "horizontal_rms_m"),
        ("roll, arcmin", "roll_rms_arcmin"),
        ("pitch, arcmin", "pitch_rms_arcmin"),
        ("heading, arcmin", "heading_rms_arcmin"),
    ] {
        let c = |q: &str| p.num(&format!("{at}/{field}/{q}"), 4);
        t.push_str(&format!(
            "<tr><th>{label}</th><td>{}</td><td>{}</td><td>{}</td></tr>",
            c("median"),
            c("p95"),
            c("max")
        ));
    }
    t.push_str("</table>");
    p.push(&t);
    p.figure(&format!("{at}/figure"));
}

fn verdict(p: &Page, pointer: &str) -> String {
    match p.at(pointer).and_then(Value::as_bool) {
        Some(true) => "<span class=\"pass\">pass</span>".into(),
        Some(false) => "<span class=\"fail\">FAIL</span>".into(),
        None => "&ndash;".into(),
    }
}

fn calibration_section(p: &mut Page, at: &str) {
    p.push("<h2>Calibration QC</h2>");
    p.kv_table(&[("mode", format!("{at}/mode"), None), ("source", format!("{at}/source"), None)]);
    if p.exists(&format!("{at}/note")) {
        p.push(&format!("<p class=\"note\">{}</p>", p.text(&format!("{at}/note"))));
    }
    let c = format!("{at}/check_points");
    if p.exists(&c) {
        p.push(&format!("<p>Verdict: {}</p>", verdict(p, &format!("{c}/passed"))));
        let mut t =
            String::from("<table><tr><th>check</th><th>value</th><th>tolerance</th><th>unit</th><th>result</th></tr>");
        for i in 0..p.len(&format!("{c}/checks")) {
            let k = format!("{c}/checks/{i}");
            t.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                p.text(&format!("{k}/name")),
                p.num(&format!("{k}/value"), 4),
                p.num(&format!("{k}/tolerance"), 4),
                p.text(&format!("{k}/unit")),
                verdict(p, &format!("{k}/passed"))
            ));
        }
        t.push_str("</table>");
        p.push(&t);
        let row = |label: &'static str, field: &str, d: Option<usize>| (label, format!("{c}/{field}"), d);
        p.kv_table(&[
            row("check points", "check_points", Some(0)),
            row("observations", "observations", Some(0)),
            row("outliers", "outliers", Some(0)),
            row("points intersected", "points_intersected", Some(0)),
            row("of those well-determined", "points_well_determined", Some(0)),
            row("RMS residual, px", "overall/rms_px", Some(3)),
            row("max residual, px", "overall/max_px", Some(3)),
        ]);
        let stats = [
            ("camera", "camera", None),
            ("images", "images", Some(0)),
            ("observations", "observations", Some(0)),
            ("mean, px", "mean_px", Some(3)),
            ("RMS, px", "rms_px", Some(3)),
            ("max, px", "max_px", Some(3)),
        ];
        p.list_table(&format!("{c}/cameras"), &stats, 50);
        let points = [
            ("point", "point", None),
            ("observations", "observations", Some(0)),
            ("error vs survey, m", "error_norm_m", Some(3)),
            ("horizontal, m", "error_horizontal_m", Some(3)),
            ("ray angle, deg", "intersection_angle_deg", Some(2)),
            ("weak geometry", "weak_geometry", None),
            ("outlier", "outlier", None),
            ("not intersected", "not_intersected", None),
        ];
        p.push("<h3>Check points (multi-ray intersection vs survey)</h3>");
        p.list_table(&format!("{c}/points"), &points, 40);
    }
    let t = format!("{at}/truth");
    if p.exists(&t) {
        let row = |label: &'static str, field: &str, d: Option<usize>| (label, format!("{t}/{field}"), d);
        p.kv_table(&[
            row("check points", "check_points", Some(0)),
            row("seen", "check_points_seen", Some(0)),
            row("(point, image) pairs", "observations", Some(0)),
            row("mean disagreement, px", "mean_error_px", Some(3)),
            row("max disagreement, px", "max_error_px", Some(3)),
        ]);
        let stats = [
            ("camera", "camera", None),
            ("images", "images", Some(0)),
            ("pairs", "observations", Some(0)),
            ("mean, px", "mean_error_px", Some(3)),
            ("max, px", "max_error_px", Some(3)),
        ];
        p.list_table(&format!("{t}/cameras"), &stats, 50);
    }
    p.figures(&format!("{at}/figures"));
    let n = p.len(&format!("{at}/gallery"));
    if n > 0 {
        p.push("<h3>Backprojection gallery</h3><div class=\"gallery\">");
        for i in 0..n {
            p.figure(&format!("{at}/gallery/{i}/figure"));
        }
        p.push("</div>");
    }
}

fn outputs_sections(p: &mut Page) {
    let c = "/colorization";
    if p.exists(c) {
        p.push("<h2>Colorization coverage</h2>");
        p.kv_table(&[
            ("file", format!("{c}/file"), None),
            ("points", format!("{c}/points"), Some(0)),
            ("points coloured", format!("{c}/points_colored"), Some(0)),
            ("fraction coloured", format!("{c}/fraction_colored"), Some(4)),
            ("images used", format!("{c}/images_used"), Some(0)),
        ]);
        let per = [("image id", "image_id", Some(0)), ("image", "image", None), ("points", "points", Some(0))];
        p.list_table(&format!("{c}/per_image"), &per, super::report_outputs::IMAGES_LISTED);
        if p.exists(&format!("{c}/figure")) {
            p.figure(&format!("{c}/figure"));
        }
    }
    if p.exists("/evaluation") {
        p.push("<h2>Trajectory evaluation</h2>");
        for i in 0..p.len("/evaluation/summaries") {
            let s = format!("/evaluation/summaries/{i}");
            p.push(&format!("<h3>{} vs {}</h3>", p.text(&format!("{s}/estimate")), p.text(&format!("{s}/reference"))));
            let mut rows = vec![
                ("pairs".to_string(), format!("{s}/pairs")),
                ("reference path, m".to_string(), format!("{s}/reference_path_m")),
            ];
            for metric in ["ape", "rpe"] {
                for (path, _) in numeric_leaves(p.at(&format!("{s}/{metric}")), &format!("{s}/{metric}")) {
                    let label = path.trim_start_matches(&s).trim_start_matches('/').replace('/', " ");
                    rows.push((label, path));
                }
            }
            let mut t = String::from("<table>");
            for (label, pointer) in rows {
                t.push_str(&format!("<tr><th>{}</th><td>{}</td></tr>", escape(&label), p.num(&pointer, 4)));
            }
            t.push_str("</table>");
            p.push(&t);
        }
    }
    lanes_section(p);
    plots_section(p);
    odometry_section(p);
}

fn odometry_section(p: &mut Page) {
    let o = "/odometry";
    if !p.exists(o) {
        return;
    }
    p.push("<h2>Odometry</h2>");
    let row = |label: &'static str, field: &str, d: Option<usize>| (label, format!("{o}/{field}"), d);
    p.kv_table(&[
        row("folder", "dir", None),
        row("scans", "scans", Some(0)),
        row("accepted", "accepted", Some(0)),
        row("rejected", "rejected", Some(0)),
        row("skipped", "skipped", Some(0)),
        row("deskewed", "deskewed", Some(0)),
        row("predicted by the IMU", "predicted_by_imu", Some(0)),
        row("predicted by constant velocity", "predicted_by_constant_velocity", Some(0)),
        row("degenerate registrations", "degenerate", Some(0)),
        row("not converged", "not_converged", Some(0)),
        row("path length, m", "path_length_m", Some(2)),
        row("median fitness", "median_fitness", Some(3)),
        row("min fitness", "min_fitness", Some(3)),
        row("median inlier RMSE, m", "median_inlier_rmse_m", Some(4)),
        row("max inlier RMSE, m", "max_inlier_rmse_m", Some(4)),
    ]);
    let notes = [("scan", "scan", Some(0)), ("status", "status", None), ("reason", "reason", None)];
    p.list_table(&format!("{o}/notes"), &notes, super::report_odometry::REASONS_LISTED);
    p.figures(&format!("{o}/figures"));
}

fn lanes_section(p: &mut Page) {
    let l = "/lanes";
    if !p.exists(l) {
        return;
    }
    p.push("<h2>Lane ROIs</h2>");
    p.kv_table(&[
        ("file", format!("{l}/file"), None),
        ("ROIs", format!("{l}/rois"), Some(0)),
        ("narrow-lane ROIs", format!("{l}/narrow_lane_rois"), Some(0)),
        ("narrow-lane length, m", format!("{l}/narrow_lane_length_m"), Some(1)),
        ("ambiguous-marking ROIs", format!("{l}/ambiguous_marking_rois"), Some(0)),
        ("ambiguous-marking length, m", format!("{l}/ambiguous_marking_length_m"), Some(1)),
        ("narrowest width, m", format!("{l}/min_width_m"), Some(3)),
        ("ROIs seen by no image", format!("{l}/rois_seen_by_no_image"), Some(0)),
    ]);
    if p.exists(&format!("{l}/note")) {
        p.push(&format!("<p class=\"note\">{}</p>", p.text(&format!("{l}/note"))));
    }
    let columns = [
        ("ROI", "id", Some(0)),
        ("kind", "kind", None),
        ("lane", "lane", Some(0)),
        ("station start, m", "station_start_m", Some(1)),
        ("station end, m", "station_end_m", Some(1)),
        ("length, m", "length_m", Some(1)),
        ("narrowest, m", "min_width_m", Some(3)),
        ("mean width, m", "mean_width_m", Some(3)),
        ("images", "images", Some(0)),
    ];
    p.list_table(&format!("{l}/list"), &columns, 100);
    p.figures(&format!("{l}/figures"));
}

fn plots_section(p: &mut Page) {
    let s = "/plots";
    if !p.exists(s) {
        return;
    }
    p.push("<h2>Plots</h2>");
    p.kv_table(&[
        ("layout", format!("{s}/layout"), None),
        ("plots", format!("{s}/plots"), Some(0)),
        ("plot drawn across dates", format!("{s}/plot_drawn"), None),
    ]);
    let totals = [
        ("dataset", "dataset", None),
        ("date", "date", None),
        ("platform", "platform", None),
        ("points in plots", "points_in_plots", Some(0)),
        ("plots with points", "plots_with_points", Some(0)),
        ("mean height p95, m", "mean_height_p95_m", Some(3)),
        ("mean canopy cover", "mean_canopy_cover", Some(3)),
    ];
    p.list_table(&format!("{s}/datasets"), &totals, 50);
    p.figures(&format!("{s}/figures"));
    let rows = [
        ("plot", "plot_id", None),
        ("date", "date", None),
        ("platform", "platform", None),
        ("points", "points", Some(0)),
        ("height p50, m", "height_p50_m", Some(3)),
        ("height p95, m", "height_p95_m", Some(3)),
        ("canopy cover", "canopy_cover", Some(3)),
    ];
    p.push("<h3>Plot statistics</h3>");
    p.list_table(&format!("{s}/rows"), &rows, super::report_plots::ROWS_LISTED);
}

/// JSON pointers of every number under `value` (objects only, in key order).
fn numeric_leaves(value: Option<&Value>, pointer: &str) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    if let Some(Value::Object(map)) = value {
        for (k, v) in map {
            let here = format!("{pointer}/{}", k.replace('~', "~0").replace('/', "~1"));
            match v {
                Value::Number(n) => out.push((here, n.as_f64().unwrap_or(f64::NAN))),
                Value::Object(_) => out.extend(numeric_leaves(Some(v), &here)),
                _ => {}
            }
        }
    }
    out
}
