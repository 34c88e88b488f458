#!/usr/bin/env python3
"""georay from Python, notebook style: simulate the demo corridor, colorize its LiDAR from the
cameras, register two consecutive scans, and show the rendered pictures with matplotlib.

    pip install georay matplotlib        # (the wheel: scripts/python_test.sh builds it)
    python examples/python/colorize_demo.py --out demo_py

Writes OUT/colorize_demo.png (three panels) and OUT/summary.json; `--show` opens a window instead
of only saving. `--dataset DIR` reuses a simulated dataset and `--stride N` colours every N-th
point (the test suite runs it that way to stay fast). Exits 1 when a result is off its truth.
"""

import argparse
import json
import pathlib
import sys

import matplotlib

import numpy as np

import georay


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("demo_py"))
    parser.add_argument("--dataset", type=pathlib.Path, help="a `georay sim` dataset (default: simulate one)")
    parser.add_argument("--stride", type=int, default=1, help="colour every N-th LiDAR point")
    parser.add_argument("--backend", default="auto", choices=["cpu", "gpu", "auto"])
    parser.add_argument("--show", action="store_true", help="open a window (default: save the PNG only)")
    args = parser.parse_args()
    if not args.show:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)

    # 1. The demo corridor: 120 m, VLP-16, three cameras, GNSS/INS (georay sim's defaults).
    dataset = args.dataset or args.out / "corridor"
    if args.dataset is None:
        georay.simulate(dataset)
    project = georay.Project.open(dataset / "project.toml")
    print(project, "backend:", georay.device_info(args.backend))

    # 2. Colorize: every point takes the colour of the images that truly see it (occlusion tested).
    lidar = project.lidar_files[0]
    source = lidar
    if args.stride > 1:
        points = georay.read_points(lidar)
        source = args.out / "lidar_subset.laz"
        georay.write_points(source, {k: v[:: args.stride] for k, v in points.items()})
    colorized = args.out / "colorized.laz"
    summary = georay.colorize(project, source, colorized, backend=args.backend)
    fraction = summary["points_coloured"] / summary["points_in"]
    print(f"coloured {summary['points_coloured']} of {summary['points_in']} points ({100 * fraction:.1f} %) "
          f"from {summary['images_used']} images in {summary['elapsed_s']:.1f} s")

    cloud = georay.read_points(colorized)
    seen = cloud["image_id"] != 0xFFFFFFFF
    rgb8 = (cloud["rgb"] >> 8).astype(np.uint8)
    rgb8[~seen] = 70  # uncoloured points grey
    xyz = cloud["xyz"]
    # A perspective from behind and above the start of the corridor, looking down its axis.
    centre = np.median(xyz[seen], axis=0)
    eye = centre + np.array([-35.0, -12.0, 18.0])
    view = georay.View.look_at(960, 540, tuple(eye), tuple(centre))
    colour_picture = georay.render_points(xyz, rgb8, view)

    # 3. Register two consecutive KITTI-style scans of the drive and score against the simulator's poses.
    kitti = dataset / "kitti" / "vlp16"
    poses = georay.Trajectory.read(kitti / "poses.txt").matrices()
    target_i = len(poses) // 2
    source_i = target_i + 1
    target = georay.read_points(kitti / "velodyne" / f"{target_i:06d}.bin")["xyz"]
    scan = georay.read_points(kitti / "velodyne" / f"{source_i:06d}.bin")["xyz"]
    result = georay.register(scan, target, backend=args.backend)
    truth = np.linalg.inv(poses[target_i]) @ poses[source_i]
    error = np.linalg.inv(truth) @ result.target_from_source
    error_m = float(np.linalg.norm(error[:3, 3]))
    print(f"scans {source_i} -> {target_i}: {result}; error {100 * error_m:.2f} cm "
          f"(true step {np.linalg.norm(truth[:3, 3]):.2f} m)")

    def both(moved):
        xyz = np.concatenate([target, moved])
        colors = np.zeros((len(xyz), 3), dtype=np.uint8)
        colors[: len(target)] = [60, 160, 255]
        colors[len(target):] = [255, 90, 40]
        top = georay.View.top(640, 640, (0.0, 0.0, 0.0), 0.06, point_size_px=2.0)
        return georay.render_points(xyz, colors, top)

    moved = scan @ result.target_from_source[:3, :3].T + result.target_from_source[:3, 3]
    before, after = both(scan), both(moved)

    # 4. Show them.
    fig, axes = plt.subplots(1, 3, figsize=(18, 5.2), gridspec_kw={"width_ratios": [1.8, 1, 1]})
    for ax, image, title in [
        (axes[0], colour_picture, f"colorized corridor ({100 * fraction:.0f} % coloured)"),
        (axes[1], before, f"scans {source_i} (orange) and {target_i} (blue) as given"),
        (axes[2], after, f"after register: error {100 * error_m:.1f} cm"),
    ]:
        ax.imshow(image)
        ax.set_title(title)
        ax.axis("off")
    fig.tight_layout()
    png = args.out / "colorize_demo.png"
    fig.savefig(png, dpi=80)
    if args.show:
        plt.show()
    report = {"colorize": summary, "registration": result.as_dict(), "registration_error_m": error_m,
              "picture": str(png)}
    (args.out / "summary.json").write_text(json.dumps(report, indent=1, default=str))
    print(f"picture: {png}")
    ok = fraction > 0.5 and error_m < 0.10 and result.converged
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
