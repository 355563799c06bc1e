"""The paper's snapshot figure: one frame of one case, every grain drawn as
its sub-particles (Pöschel grains: centre disc Rc = 3 and four ring discs
Rr = 0.5), the vessel and tube sub-particles (Rv = 1.5), and a segment on
each grain showing its instantaneous velocity (mean of its sub-particles).

    vibrobed-plot snapshot ARCHIVE [--case N] [--frame K] [--out FILE.png] [--describe]

Default: the first done case with snapshots, its last frame. Lab frame; the
vessel is drawn displaced by snapshot_vessel_z, the tube static.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from .. import archive as va
from .. import cli
from .common import save_figures, setup_matplotlib


def vessel_discs(geo: va.Geometry, vessel_z: float):
    """Centres of the vessel sub-particles (bottom row, side walls) at a displacement."""
    if geo.walls != "discs":
        return np.zeros((0, 2))
    n_bottom = int(round(geo.width / geo.spacing)) + 1
    xs = np.arange(n_bottom) * geo.spacing
    bottom = np.column_stack([xs, np.zeros_like(xs)])
    n_side = int(round(geo.height / geo.spacing))
    zs = (np.arange(n_side) + 1) * geo.spacing
    left = np.column_stack([np.zeros_like(zs), zs])
    right = np.column_stack([np.full_like(zs, geo.width), zs])
    pts = np.vstack([bottom, left, right])
    pts[:, 1] += vessel_z
    return pts


def tube_discs(geo: va.Geometry):
    if not geo.tube:
        return np.zeros((0, 2))
    n = int(round(geo.hc / geo.spacing)) + 1
    zs = geo.hs + np.arange(n) * geo.spacing
    cols = [np.column_stack([np.full_like(zs, x), zs]) for x in geo.tube_columns()]
    return np.vstack(cols)


def pick(a: va.Archive, case: int | None, frame: int | None) -> tuple[int, int]:
    if a.snapshot_frames <= 0 or "cases/snapshot_x" not in a.h5:
        raise va.ArchiveError(f"'{a.path}' has no snapshots (snapshot_frames = {a.snapshot_frames}); "
                              "run with measure.snapshot_every > 0 and 'snapshots' in scene.measurements")
    times = np.asarray(a.case("snapshot_time"), dtype=float).reshape(a.n_cases, a.snapshot_frames)
    done = a.done
    if case is None:
        ok = [c for c in range(a.n_cases) if done[c] and np.any(np.isfinite(times[c]))]
        if not ok:
            raise va.ArchiveError(f"'{a.path}': no done case has snapshots yet")
        case = ok[0]
    if not 0 <= case < a.n_cases:
        raise va.ArchiveError(f"case {case} out of range (the archive has {a.n_cases} cases)")
    if not done[case]:
        raise va.ArchiveError(f"case {case} is {a.status_name(a.status[case])}, not done: "
                              "its snapshots are not valid")
    written = np.flatnonzero(np.isfinite(times[case]))
    if written.size == 0:
        raise va.ArchiveError(f"case {case} has no snapshot frames written")
    if frame is None:
        frame = int(written[-1])
    if frame < 0:
        frame += a.snapshot_frames
    if frame not in written:
        raise va.ArchiveError(f"frame {frame} of case {case} is not written (frames {written[0]}..{written[-1]})")
    return case, frame


def make_figure(a: va.Archive, case: int, frame: int, velocity_scale: float | None = None):
    plt = setup_matplotlib()
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.lines import Line2D

    geo = a.geometry(case)
    x = np.asarray(a.case_row("snapshot_x", case)[frame], dtype=float)
    z = np.asarray(a.case_row("snapshot_z", case)[frame], dtype=float)
    vx = np.asarray(a.case_row("snapshot_vx", case)[frame], dtype=float)
    vz = np.asarray(a.case_row("snapshot_vz", case)[frame], dtype=float)
    t = float(np.asarray(a.case("snapshot_time")).reshape(a.n_cases, -1)[case, frame])
    vessel_z = float(np.asarray(a.case("snapshot_vessel_z")).reshape(a.n_cases, -1)[case, frame])
    per = geo.per_grain if a.sub_particles % geo.per_grain == 0 else 1
    grains = a.sub_particles // per
    ok = np.isfinite(x) & np.isfinite(z)

    fig, ax = plt.subplots(figsize=(5.6, 8.0))
    ax.set_aspect("equal")
    # Vessel and tube sub-particles.
    walls = vessel_discs(geo, vessel_z)
    tube = tube_discs(geo)
    d = 2 * geo.wall_radius
    for pts, colour, label in ((walls, "0.45", "vessel"), (tube, "tab:red", "tube")):
        if len(pts):
            ax.add_collection(EllipseCollection(np.full(len(pts), d), np.full(len(pts), d), np.zeros(len(pts)),
                                                units="xy", offsets=pts, offset_transform=ax.transData,
                                                facecolors=colour, edgecolors="none", alpha=0.8, label=label))
    if geo.walls != "discs":
        ax.plot([0, 0, geo.width, geo.width], [geo.height + vessel_z, vessel_z, vessel_z, geo.height + vessel_z],
                color="0.45", lw=2)
    # Grains: centre discs (every per-th sub-particle) and ring discs.
    idx = np.arange(a.sub_particles)
    is_centre = (idx % per) == 0
    centre = is_centre & ok
    ring = ~is_centre & ok
    rc = geo.grain_radius
    ax.add_collection(EllipseCollection(np.full(centre.sum(), 2 * rc), np.full(centre.sum(), 2 * rc),
                                        np.zeros(centre.sum()), units="xy",
                                        offsets=np.column_stack([x[centre], z[centre]]), offset_transform=ax.transData,
                                        facecolors="#cfe0f3", edgecolors="#2c5d8f", linewidths=0.5, label="centre disc"))
    if ring.any():
        rr = geo.ring_radius
        ax.add_collection(EllipseCollection(np.full(ring.sum(), 2 * rr), np.full(ring.sum(), 2 * rr),
                                            np.zeros(ring.sum()), units="xy",
                                            offsets=np.column_stack([x[ring], z[ring]]), offset_transform=ax.transData,
                                            facecolors="#1f3f66", edgecolors="none", label="ring disc"))
    # Velocity segments from each grain's centre: mean velocity of its sub-particles.
    gx = x.reshape(grains, per)[:, 0]
    gz = z.reshape(grains, per)[:, 0]
    gvx = np.nanmean(vx.reshape(grains, per), axis=1)
    gvz = np.nanmean(vz.reshape(grains, per), axis=1)
    speed = np.hypot(gvx, gvz)
    good = np.isfinite(gx) & np.isfinite(gz) & np.isfinite(speed)
    if velocity_scale is None:
        typical = float(np.percentile(speed[good], 90)) if good.any() else 0.0
        # The 90th-percentile speed draws as one grain diameter.
        velocity_scale = (2 * rc / typical) if typical > 0 else 1.0
    segs = np.stack([np.column_stack([gx, gz]), np.column_stack([gx + velocity_scale * gvx, gz + velocity_scale * gvz])],
                    axis=1)[good]
    ax.add_collection(LineCollection(segs, colors="darkorange", linewidths=1.1, zorder=4, label="velocity"))
    ax.plot(gx[good], gz[good], ".", color="darkorange", ms=1.5, zorder=4)

    top = max((geo.hs + geo.hc) if geo.tube else 0, geo.height + vessel_z, np.nanmax(z) if ok.any() else 0) + 5
    ax.set_xlim(-5, geo.width + 5)
    ax.set_ylim(min(-5, vessel_z - 5), top)
    ax.set_xlabel("x (lab frame, length units)")
    ax.set_ylabel("z (lab frame, length units)")
    g = int(a.case("grid_index")[case])
    title = (f"case {case}: {a.grid_label(g)}, replica {int(a.case('replica')[case])}\n"
             f"frame {frame}: t = {t:.3f}, vessel z = {vessel_z:+.2f}, {int(good.sum())} grains")
    if a.partial:
        title += " — partial"
    ax.set_title(title)
    handles = [Line2D([], [], marker="o", ls="", mfc="#cfe0f3", mec="#2c5d8f", ms=8, label=f"centre disc (R={rc:g})"),
               Line2D([], [], marker="o", ls="", mfc="#1f3f66", mec="none", ms=3,
                      label=f"ring disc (R={geo.ring_radius:g})"),
               Line2D([], [], marker="o", ls="", mfc="0.45", mec="none", ms=5, label="vessel"),
               Line2D([], [], color="darkorange", lw=1.5,
                      label=f"velocity × {velocity_scale:.3g} (time units)")]
    if per == 1:
        handles.pop(1)
    if geo.tube:
        handles.insert(-1, Line2D([], [], marker="o", ls="", mfc="tab:red", mec="none", ms=5, label="tube (static)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.07), ncol=3, fontsize=7,
              frameon=False)
    sup = f"Snapshot — campaign '{a.campaign_name}'"
    if a.partial:
        sup += f" — {a.partial_label()}"
    fig.suptitle(sup, fontsize=10, color="firebrick" if a.partial else "black")
    fig.tight_layout()
    return fig


def main(argv=None, prog: str | None = None) -> int:
    p = argparse.ArgumentParser(prog=prog, description="One snapshot frame: grains as discs, vessel, tube, velocity segments.")
    p.add_argument("archive", help="vibrobed archive (.h5) with snapshots")
    p.add_argument("--case", type=int, default=None, help="case id (default: first done case with snapshots)")
    p.add_argument("--frame", type=int, default=None, help="frame index, negative from the end (default: last)")
    p.add_argument("--velocity-scale", type=float, default=None,
                   help="segment length = velocity × this (default: 90th-percentile speed = one grain diameter)")
    p.add_argument("--out", default=None, help="output PNG (default: ARCHIVE without .h5 + _snapshot.png)")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the figure on stdout")
    args = p.parse_args(argv)
    a = cli.open_or_exit(args.archive)
    out = args.out or os.path.splitext(args.archive)[0] + "_snapshot.png"
    with a:
        try:
            case, frame = pick(a, args.case, args.frame)
        except va.ArchiveError as e:
            cli.fail(str(e))
        fig = make_figure(a, case, frame, args.velocity_scale)
        save_figures([(out, fig)], args.describe, partial=a.partial, case=case, frame=frame)
    return 0

