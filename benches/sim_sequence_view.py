"""Top views of a `georay sim --scene sequence` folder: the chosen scans in the LiDAR frame (colour =
height, title = point count and .time range) and a map of every 10th scan's points above 0.3 m placed
with poses.txt (lidar0 frame) with the path in red. Usage:
python3 benches/sim_sequence_view.py SEQ_DIR 300,900 OUT.png   (needs numpy, matplotlib)"""
import sys, json, numpy as np, matplotlib
matplotlib.use('Agg'); import matplotlib.pyplot as plt
d = sys.argv[1]; scans = [int(s) for s in sys.argv[2].split(',')]; out = sys.argv[3]
poses = np.loadtxt(f'{d}/poses.txt').reshape(-1, 3, 4)
fig, axes = plt.subplots(1, len(scans) + 1, figsize=(6 * (len(scans) + 1), 6))
for ax, k in zip(axes, scans):
    p = np.fromfile(f'{d}/velodyne/{k:06d}.bin', dtype=np.float32).reshape(-1, 4)
    t = np.fromfile(f'{d}/velodyne/{k:06d}.time', dtype=np.float32)
    ax.scatter(p[:, 0], p[:, 1], s=0.05, c=p[:, 2], cmap='viridis', vmin=-2.5, vmax=6)
    ax.set_aspect('equal'); ax.set_xlim(-60, 60); ax.set_ylim(-60, 60)
    ax.set_title(f'scan {k}: {len(p)} pts, t {t.min():.4f}..{t.max():.4f} s')
ax = axes[-1]
# world map of every 10th scan, subsampled
for k in range(0, len(poses), 10):
    p = np.fromfile(f'{d}/velodyne/{k:06d}.bin', dtype=np.float32).reshape(-1, 4)[::20, :3].astype(float)
    w = p @ poses[k][:, :3].T + poses[k][:, 3]
    sel = w[:, 2] > 0.3
    ax.scatter(w[sel, 0], w[sel, 1], s=0.02, c='k')
ax.plot(poses[:, 0, 3], poses[:, 1, 3], 'r-')
ax.set_aspect('equal'); ax.set_title('lidar0 frame: points above 0.3 m (every 10th scan), path red')
plt.tight_layout(); plt.savefig(out, dpi=80)
