"""Pictures of a mission: entropy against time, and the paper's Fig. 6 at several instants."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

ROBOT_COLORS = ["tab:orange", "tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]


def entropy_plot(rows, n_robots: int, path, title: str = "", stop_fraction: float | None = None) -> None:
    """Team map and each robot's map entropy (bits) against simulated time, with the entropy the
    mission stops at (``stop_fraction`` of the team map's initial entropy) as a dashed line."""
    data = np.asarray(rows, dtype=float)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.plot(data[:, 0], data[:, 1], color="black", lw=2, label="team map")
    for i in range(n_robots):
        ax.plot(data[:, 0], data[:, 2 + i], color=ROBOT_COLORS[i % len(ROBOT_COLORS)], lw=1, label=f"robot {i}")
    if stop_fraction is not None:
        ax.axhline(stop_fraction * data[0, 1], color="tab:red", ls="--", lw=1,
                   label=f"stop: H = {stop_fraction:g} H0")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("map entropy H(C | M_k) (bits)")
    ax.set_title(title or "Map entropy during the mission")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def mission_plot(snapshots, bounds, path, footprint=None, title: str = "") -> None:
    """One row per instant: the team map in 3-D, the paths seen from above with the last viewpoints
    and gazes, and the entropy gradient one robot steers by (the paper's Fig. 6), each with its units.

    ``footprint`` (nx, ny bool over the bounds) shades where the world has obstacles, under the paths.
    """
    n = len(snapshots)
    fig = plt.figure(figsize=(15, 3.9 * n + 0.9), dpi=90)
    lo, hi = np.asarray(bounds)
    for row, snap in enumerate(snapshots):
        ax3 = fig.add_subplot(n, 3, 3 * row + 1, projection="3d")
        occ = snap.team_map.occupied_centres()
        height = ax3.scatter(occ[:, 0], occ[:, 1], occ[:, 2], c=occ[:, 2], cmap="viridis", vmin=lo[2], vmax=hi[2],
                             s=4, marker="s")
        fig.colorbar(height, ax=ax3, fraction=0.03, pad=0.08, label="voxel height z (m)")
        ax3.set_xlim(lo[0], hi[0]), ax3.set_ylim(lo[1], hi[1]), ax3.set_zlim(lo[2], hi[2])
        ax3.set_xlabel("x (m)", fontsize=8), ax3.set_ylabel("y (m)", fontsize=8)
        ax3.set_title(f"t = {snap.time_s:.0f} s: the team map's occupied voxels\n"
                      f"entropy H = {snap.entropy_bits:.0f} bits", fontsize=9)
        ax3.set_box_aspect((hi - lo) / (hi - lo).max())
        ax3.set_zticks([lo[2], hi[2]])
        ax3.tick_params(labelsize=7)

        ax = fig.add_subplot(n, 3, 3 * row + 2)
        handles = []
        if footprint is not None:
            ax.imshow(footprint.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="Greys",
                      vmin=0, vmax=2.5, interpolation="nearest")
            handles.append(Patch(color="0.6", label="obstacles (ground truth)"))
        for i, (path_i, vps) in enumerate(zip(snap.paths, snap.viewpoints)):
            color = ROBOT_COLORS[i % len(ROBOT_COLORS)]
            xy = np.array([(x, y) for _, x, y in path_i])
            handles += ax.plot(xy[:, 0], xy[:, 1], "-o", color=color, ms=2, lw=1, label=f"robot {i}")
            for _, pos, gaze in vps[-3:]:
                ax.arrow(pos[0], pos[1], 0.3 * gaze[0], 0.3 * gaze[1], color=color, width=0.01, head_width=0.06)
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_aspect("equal")
        ax.set_xlabel("x (m)", fontsize=8), ax.set_ylabel("y (m)", fontsize=8)
        ax.set_title("from above: paths so far; arrows: the last viewpoints\nand where the cameras looked",
                     fontsize=9)
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
        ax.tick_params(labelsize=7)

        ax2 = fig.add_subplot(n, 3, 3 * row + 3)
        xy, values = snap.gradient_field
        top = max(float(np.max(values)), 1e-9) if len(values) else 1.0
        field = ax2.scatter(xy[:, 0], xy[:, 1], c=values, cmap="jet", vmin=0, vmax=top, s=12, marker="s")
        fig.colorbar(field, ax=ax2, fraction=0.046, label="normalised gradient ‖∇H_Γ‖_N (no unit)")
        ax2.set_xlim(lo[0], hi[0]), ax2.set_ylim(lo[1], hi[1]), ax2.set_aspect("equal")
        ax2.set_xlabel("x (m)", fontsize=8), ax2.set_ylabel("y (m)", fontsize=8)
        ax2.set_title(f"robot {snap.gradient_robot}'s entropy gradient (eq. 27) on the plane Γ:\n"
                      "high where known meets unknown, where it looks next", fontsize=9)
        ax2.tick_params(labelsize=7)
    fig.suptitle((title + "\n" if title else "") + f"the mission at {n} instants, one a row, as the map's "
                 "entropy fell", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    fig.savefig(path)
    plt.close(fig)
