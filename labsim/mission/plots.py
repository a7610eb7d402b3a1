"""Pictures of a mission: entropy against time, and the paper's Fig. 6 at several instants."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROBOT_COLORS = ["tab:orange", "tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]


def entropy_plot(rows, n_robots: int, path, title: str = "") -> None:
    """Team map and each robot's map entropy (bits) against simulated time."""
    data = np.asarray(rows, dtype=float)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.plot(data[:, 0], data[:, 1], color="black", lw=2, label="team map")
    for i in range(n_robots):
        ax.plot(data[:, 0], data[:, 2 + i], color=ROBOT_COLORS[i % len(ROBOT_COLORS)], lw=1, label=f"robot {i}")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("map entropy H(C | M_k) (bits)")
    ax.set_title(title or "Map entropy during the mission")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def mission_plot(snapshots, bounds, path, footprint=None) -> None:
    """One row per instant: 3-D map, paths with viewpoints and gazes, and ‖∇H_Γ‖_N over Γ (Fig. 6).

    ``footprint`` (nx, ny bool over the bounds) shades where the world has obstacles, under the paths.
    """
    n = len(snapshots)
    fig = plt.figure(figsize=(13, 3.6 * n), dpi=90)
    lo, hi = np.asarray(bounds)
    for row, snap in enumerate(snapshots):
        ax3 = fig.add_subplot(n, 3, 3 * row + 1, projection="3d")
        occ = snap.team_map.occupied_centres()
        if len(occ):
            ax3.scatter(occ[:, 0], occ[:, 1], occ[:, 2], c=occ[:, 2], cmap="viridis", s=4, marker="s")
        ax3.set_xlim(lo[0], hi[0]), ax3.set_ylim(lo[1], hi[1]), ax3.set_zlim(lo[2], hi[2])
        ax3.set_title(f"t = {snap.time_s:.0f} s, H = {snap.entropy_bits:.0f} bits", fontsize=9)
        ax3.set_box_aspect((hi - lo) / (hi - lo).max())
        ax3.set_zticks([lo[2], hi[2]])

        ax = fig.add_subplot(n, 3, 3 * row + 2)
        if footprint is not None:
            ax.imshow(footprint.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="Greys",
                      vmin=0, vmax=2.5, interpolation="nearest")
        for i, (path_i, vps) in enumerate(zip(snap.paths, snap.viewpoints)):
            color = ROBOT_COLORS[i % len(ROBOT_COLORS)]
            xy = np.array([(x, y) for _, x, y in path_i])
            ax.plot(xy[:, 0], xy[:, 1], "-o", color=color, ms=2, lw=1, label=f"robot {i}")
            for _, pos, gaze in vps[-3:]:
                ax.arrow(pos[0], pos[1], 0.3 * gaze[0], 0.3 * gaze[1], color=color, width=0.01, head_width=0.06)
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_aspect("equal")
        ax.set_title("paths, last viewpoints and gazes", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")

        ax2 = fig.add_subplot(n, 3, 3 * row + 3)
        xy, values = snap.gradient_field
        if len(values):
            sc = ax2.scatter(xy[:, 0], xy[:, 1], c=values, cmap="jet", vmin=0, vmax=max(float(np.max(values)), 1e-9),
                             s=12, marker="s")
            fig.colorbar(sc, ax=ax2, fraction=0.046)
        ax2.set_xlim(lo[0], hi[0]), ax2.set_ylim(lo[1], hi[1]), ax2.set_aspect("equal")
        ax2.set_title(f"robot {snap.gradient_robot}: normalised entropy gradient on Γ", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
