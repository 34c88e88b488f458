#!/usr/bin/env python3
"""Exposure normalisation against the simulator's known per-image gains (issue 13 item 3).

Usage: benches/colorize_exposure.py SIM_DIR [--bin target/release/georay] [--work DIR]
SIM_DIR from `georay sim --exposure-sigma 0.2 ...` (each image scaled by a known gain exp(0.2 n),
n ~ N(0, 1), clamped to 0..255; the gains in ground_truth/image_exposure.csv). Colourises three
ways in one run (no correction, --normalize-exposure, --solve-exposure) and prints wall time,
coverage, colour MAE against the true colour (8-bit, per channel, coloured points) and, for the
least-squares solve, the recovered gain error: |ln g_solved - ln g_true| after removing each side's
mean over the solved images (the solve fixes the mean log gain at 0: an overall brightness no
image overlap can tell), plus the MAE once that overall factor is set from the truth.
Needs python3 with numpy and laspy[lazrs].
"""
import argparse, json, os, subprocess, tempfile, time
import numpy as np, laspy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sim")
    ap.add_argument("--bin", default="target/release/georay")
    ap.add_argument("--work", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="georay_expo_")
    truth = laspy.read(f"{a.sim}/ground_truth/vlp16_truth.laz")
    true_rgb = np.vstack([truth.red, truth.green, truth.blue]).T.astype(np.float64) / 257.0
    gt = {}
    for line in open(f"{a.sim}/ground_truth/image_exposure.csv").read().splitlines()[1:]:
        cam, image, gain = line.split(",")
        gt[f"{cam}/{image}"] = float(gain)
    for name, flags in (("none", []), ("normalize-exposure", ["--normalize-exposure"]), ("solve-exposure", ["--solve-exposure"])):
        out = os.path.join(work, f"{name}.laz")
        start = time.time()
        res = subprocess.run([a.bin, "colorize", f"{a.sim}/project.toml", "--input", f"{a.sim}/lidar/vlp16.laz",
                              "--out", out, "--json"] + flags, capture_output=True, text=True)
        wall = time.time() - start
        if res.returncode:
            raise SystemExit(res.stderr[-2000:])
        summary = json.loads(res.stdout)
        las = laspy.read(out)
        colored = np.asarray(las["image_id"], dtype=np.int64) != 0xFFFFFFFF
        rgb = np.vstack([las.red, las.green, las.blue]).T.astype(np.float64) / 257.0
        mae = np.abs(rgb[colored] - true_rgb[colored]).mean()
        line = f"{name:20s} wall {wall:6.1f} s  coverage {colored.mean():.2%}  colour MAE {mae:.2f}"
        if "exposure" in summary:
            e = summary["exposure"]
            ids = [i for i, ok in enumerate(e["solved"]) if ok]
            est = np.log([e["gains"][i] for i in ids])
            tru = np.log([gt[e["images"][i]] for i in ids])
            err = np.abs((est - est.mean()) - (tru - tru.mean()))
            gauged = np.abs(np.clip(rgb[colored] * np.exp(tru.mean()), 0, 255) - true_rgb[colored]).mean()
            line += (f"\n  {len(ids)}/{len(e['gains'])} images solved from {e['pairs']} pairs; gain error median "
                     f"{np.median(err):.2%} max {err.max():.2%} (true gains {np.exp(tru).min():.2f}..{np.exp(tru).max():.2f}, "
                     f"their mean log {tru.mean():+.3f}); MAE with the overall factor from the truth {gauged:.2f}")
        print(line, flush=True)


if __name__ == "__main__":
    main()
