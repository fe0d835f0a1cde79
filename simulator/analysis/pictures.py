"""Pictures of a shear cell, as the paper's Fig. 1: the grains coloured by their velocity with the
contact force chains, and the fluid's pressure and velocity, from a snapshot
(:mod:`simulator.scenes.shear_cell.snapshot`); and a movie of the snapshots of a run.
"""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import matplotlib.collections
import matplotlib.patches

matplotlib.use("Agg")  # headless: the workflow runs without a display
import matplotlib.animation  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

#: the largest number of fluid velocity arrows along x
ARROWS_X = 16


def _grains(ax, snap: xr.Dataset, color_by_velocity: bool) -> matplotlib.collections.PatchCollection:
    circles = [matplotlib.patches.Circle((x, y), r) for x, y, r in
               zip(snap["grain_x"].values, snap["grain_y"].values, snap["grain_radius"].values)]
    glued = snap["grain_kind"].values != 0
    patches = matplotlib.collections.PatchCollection(circles, linewidths=0.3)
    if color_by_velocity:
        vx = snap["grain_vx"].values
        patches.set_array(vx)
        patches.set_cmap("coolwarm")
        lim = float(np.nanmax(np.abs(vx))) or 1.0
        patches.set_clim(-lim, lim)
        patches.set_edgecolor(np.where(glued[:, None], [[0, 0, 0, 1]], [[0.3, 0.3, 0.3, 1]]))
    else:
        patches.set_facecolor("none")
        patches.set_edgecolor("0.3")
    ax.add_collection(patches)
    return patches


def _force_chains(ax, snap: xr.Dataset) -> None:
    """A segment between the centres of each pair in contact, its width the normal force over
    the mean (pairs across the periodic edge drawn on both sides)."""
    i, j, fn = (snap[k].values for k in ("contact_i", "contact_j", "contact_fn"))
    if not i.size:
        return
    x, y, length = snap["grain_x"].values, snap["grain_y"].values, snap.attrs["length_x"]
    dx = x[j] - x[i]
    shift = length * np.rint(dx / length)
    segments = [((x[a], y[a]), (x[b] - sx, y[b])) for a, b, sx in zip(i, j, shift)]
    segments += [((x[a] + sx, y[a]), (x[b], y[b])) for a, b, sx in zip(i, j, shift) if sx]
    width = np.concatenate([fn, fn[shift != 0]]) / max(float(np.mean(fn)), 1e-300)
    ax.add_collection(matplotlib.collections.LineCollection(segments, linewidths=0.6 * width,
                                                            colors="k"))


def draw(snap: xr.Dataset, title: str = ""):
    """The figure of one snapshot: grains and force chains (left), fluid (right)."""
    length, top = snap.attrs["length_x"], float(snap["y"].values[-1] + snap["y"].values[0])
    fig, axes = plt.subplots(1, 2, figsize=(8.5, 4.8 * top / max(length, 1e-12) / 2 + 1.2),
                             sharey=True)
    ax = axes[0]
    patches = _grains(ax, snap, color_by_velocity=True)
    _force_chains(ax, snap)
    fig.colorbar(patches, ax=ax, shrink=0.8, label="grain velocity along x [m/s]")
    ax.set_title("grains and contact force chains", fontsize=8)
    ax = axes[1]
    p = snap["fluid_pressure"].values
    extent = (0.0, length, 0.0, top)
    image = ax.imshow(p - np.nanmean(p), origin="lower", extent=extent, cmap="viridis",
                      aspect="equal")
    fig.colorbar(image, ax=ax, shrink=0.8, label="fluid pressure - mean [Pa]")
    step = max(1, snap.sizes["x"] // ARROWS_X)
    X, Y = np.meshgrid(snap["x"].values[::step], snap["y"].values[::step])
    ax.quiver(X, Y, snap["fluid_ux"].values[::step, ::step], snap["fluid_uy"].values[::step, ::step],
              color="w", width=0.004)
    _grains(ax, snap, color_by_velocity=False)
    ax.set_title("fluid pressure and velocity", fontsize=8)
    for ax in axes:
        ax.set_xlim(0.0, length)
        ax.set_ylim(0.0, top)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
    axes[0].set_ylabel("y [m]")
    fig.suptitle(title or f"{snap.attrs.get('case', '')} at strain {snap.attrs['strain']:.3g}",
                 fontsize=9)
    return fig


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")  # the suffix picks the format
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)
    return path


def picture(snapshot_path, path) -> Path:
    """snapshot.png of a case from its snapshot.nc."""
    with xr.open_dataset(snapshot_path) as snap:
        return _save(draw(snap.load()), path)


def placeholder(message: str, path) -> Path:
    """The picture of a case that left no snapshot (refused or stopped): its reason."""
    fig, ax = plt.subplots(figsize=(6, 1.5))
    ax.axis("off")
    ax.text(0.5, 0.5, message, ha="center", va="center", wrap=True, fontsize=8)
    return _save(fig, path)


def movie(case_dir, path, fps: int = 4) -> Path:
    """An animated GIF of the snapshots of a run (``snapshots/strain_*.nc``, written when the case
    sets ``run.snapshot_strain``)."""
    frames = sorted(Path(case_dir, "snapshots").glob("strain_*.nc"))
    if not frames:
        raise FileNotFoundError(f"{case_dir}/snapshots/ holds no snapshot: run the case with "
                                "run: {snapshot_strain: S} to take one every S strains")
    snaps = [xr.load_dataset(f) for f in frames]
    fig = draw(snaps[0])

    def show(k):
        fig.clf()
        new = draw(snaps[k])
        for ax in new.get_axes():  # move the new frame's axes onto the animated figure
            ax.remove()
            ax.figure = fig
            fig.add_axes(ax)
        fig.suptitle(new._suptitle.get_text(), fontsize=9)
        plt.close(new)
        return fig.get_axes()

    animation = matplotlib.animation.FuncAnimation(fig, show, frames=len(snaps))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    animation.save(tmp, writer=matplotlib.animation.PillowWriter(fps=fps))
    plt.close(fig)
    os.replace(tmp, path)
    return path
