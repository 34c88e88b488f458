"""The project calls on a simulated corridor, against the simulator's truth (check points: exact
lane-dash corners observed with 0.5 px noise) and against the CLI on the same inputs."""

import json
import subprocess

import numpy as np
import pytest

import georay
from test_register import georay_bin

# 0.5 px per-axis noise on the simulated observations: 4 sigma of the 2-D error.
PIXEL_TOL_PX = 2.0 * np.sqrt(2.0)


def check_points(folder):
    return json.loads((folder / "check_points.json").read_text())["check_points"]


def test_project_open_exposes_cameras_and_trajectory(corridor):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    assert sorted(project.cameras) == ["front_left", "front_right", "rear"]
    cam = project.cameras["front_left"]
    assert (cam.width, cam.height) == (640, 400) and cam.model == "pinhole"
    assert len(project.trajectory) > 10
    assert [str(p) for p in project.lidar_files] == summary["lidar_files"]
    with pytest.raises(georay.IoError, match="missing.toml"):
        georay.Project.open(folder / "missing.toml")


def test_backproject_finds_the_images_that_observed_each_check_point(corridor):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    checked = 0
    for cp in check_points(folder)[:12]:
        hits = georay.backproject(project, tuple(cp["point_in_world"]))
        by_image = {(h["camera"], h["image"]): h for h in hits}
        distances = [h["distance_m"] for h in hits]
        assert distances == sorted(distances), "nearest first"
        for obs in cp["observations"]:
            hit = by_image[(obs["camera"], obs["image"])]
            err = np.hypot(*(np.array(hit["pixel"]) - obs["pixel"]))
            assert err < PIXEL_TOL_PX, f"{cp['name']} in {obs['camera']}/{obs['image']}: {err} px"
            checked += 1
    assert checked >= 12


def test_intersect_recovers_check_points(corridor):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    multi = [cp for cp in check_points(folder) if len(cp["observations"]) >= 3][:5]
    assert multi, "the corridor has check points seen three times"
    for cp in multi:
        obs = [(o["camera"], o["image"], tuple(o["pixel"])) for o in cp["observations"]]
        result = georay.intersect(project, obs, pixel_sigma_px=0.5)
        err = np.linalg.norm(np.array(result.point_in_world) - cp["point_in_world"])
        sigma = np.linalg.norm(result.std_dev_m)
        # Within 4 sigma of the intersection's own covariance (plus 1 cm).
        assert err < 4 * sigma + 0.01, f"{cp['name']}: {err} m, sigma {sigma} m"
        assert not result.degenerate and len(result.rays) == len(obs)
        text = [f"{o['camera']}/{o['image']}:{o['pixel'][0]!r},{o['pixel'][1]!r}" for o in cp["observations"]]
        same = georay.intersect(project, text, pixel_sigma_px=0.5)
        assert same.point_in_world == result.point_in_world
    with pytest.raises(georay.InvalidInputError, match="expected CAMERA/IMAGE:U,V"):
        georay.intersect(project, ["front_left:1,2"])


def test_colorize_equals_the_cli_on_the_same_input(corridor, tmp_path):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    points = georay.read_points(summary["lidar_files"][0])
    subset = {k: v[::8] for k, v in points.items()}
    small = tmp_path / "subset.laz"
    georay.write_points(small, subset)
    ours = georay.colorize(project, small, tmp_path / "py.laz", backend="cpu")
    assert ours["points_in"] == len(subset["xyz"])
    assert ours["points_coloured"] > 0.5 * ours["points_in"]
    colored = georay.read_points(tmp_path / "py.laz")
    assert colored["rgb"].shape == subset["xyz"].shape
    seen = colored["image_id"] != 0xFFFFFFFF
    assert seen.sum() == ours["points_coloured"]
    subprocess.run([georay_bin(), "colorize", str(summary["project"]), "--input", str(small), "--out",
                    str(tmp_path / "cli.laz"), "--backend", "cpu", "--json"], check=True, capture_output=True)
    assert (tmp_path / "py.laz").read_bytes() == (tmp_path / "cli.laz").read_bytes()
    with pytest.raises(georay.InvalidInputError, match="policy must be one of nearest-time, nearest-distance, best-angle, weighted, medoid"):
        georay.colorize(project, small, tmp_path / "x.laz", policy="brightest")
    with pytest.raises(georay.OutputError):
        georay.colorize(project, small, small)


def test_lanes_equal_the_cli(corridor, tmp_path):
    folder, summary = corridor
    ours = georay.lanes(summary["project"], tmp_path / "py")
    out = subprocess.run([georay_bin(), "lanes", "extract", str(summary["project"]), "--out", str(tmp_path / "cli"),
                          "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    strip = lambda s: {k: v for k, v in s.items() if k != "files"}  # noqa: E731
    assert strip(ours["summary"]) == strip(cli)
    assert ours["summary"]["lane_samples"] > 0
    assert (tmp_path / "py" / "rois.json").read_bytes() == (tmp_path / "cli" / "rois.json").read_bytes()


def test_plots_needs_a_crs_for_a_corners_csv(tmp_path):
    layout = tmp_path / "corners.csv"
    layout.write_text("plot_id,x1,y1,x2,y2,x3,y3,x4,y4\nA,0,0,1,0,1,1,0,1\n")
    with pytest.raises(georay.ConfigError, match="a corners CSV says nothing of its CRS"):
        georay.plots([tmp_path / "p.toml"], layout)


def test_render_points_draws_points_where_the_view_says():
    # Three red points in a top view of 0.1 m/px centred on (10, 20): a point at (x, y) lands at
    # column (x - 10) / 0.1 + w/2, row h/2 - (y - 20) / 0.1.
    xyz = np.array([[10.0, 20.0, 1.0], [12.0, 20.0, 1.0], [10.0, 17.0, 1.0]])
    colors = np.array([[255, 0, 0]] * 3, dtype=np.uint8)
    view = georay.View.top(100, 80, (10.0, 20.0, 0.0), 0.1, point_size_px=3.0, background=(0, 0, 0),
                           eye_dome=False)
    image = georay.render_points(xyz, colors, view)
    assert image.shape == (80, 100, 3) and image.dtype == np.uint8
    for col, row in [(50, 40), (70, 40), (50, 70)]:
        assert image[row, col].tolist() == [255, 0, 0], (col, row, image[row, col])
    assert (image.reshape(-1, 3) == [255, 0, 0]).all(axis=1).sum() <= 3 * 16
    assert image[10, 10].tolist() == [0, 0, 0]
    default = georay.render_points(xyz)
    assert default.ndim == 3 and default.shape[2] == 3 and default.max() > 0
