"""What the figure modules share: matplotlib set-up, the figure descriptions
behind --describe (and the tests), saving, and the choice of which campaign
axis goes where, so that every figure works for any campaign's axes.
"""

from __future__ import annotations

import json

import numpy as np

from .. import cli
from ..archive import AXIS_LABELS, Archive, format_number
from ..frames import DRIVE_COLUMNS

# The paper's three parameters: every archive has them per case (cases/gamma, omega, dc).
PAPER_KEYS = tuple(DRIVE_COLUMNS)


def axis_label(key: str) -> str:
    """Γ, ω, Dc for the paper's keys; any other key in full."""
    return AXIS_LABELS.get(key, key)


def setup_matplotlib():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"figure.dpi": 100, "savefig.dpi": 110, "font.size": 9, "axes.titlesize": 9,
                         "axes.labelsize": 9, "legend.fontsize": 8})
    return plt


def point_values(a: Archive) -> dict[str, np.ndarray]:
    """{key: value per grid point} for every axis key and for the paper's three
    (from the cases' own Γ, ω, Dc when they are not axes; NaN Dc: no tube)."""
    out = {}
    params = a.grid_params
    for k, key in enumerate(a.axes):
        out[key] = params[:, k].astype(float)
    drive = a.grid_drive()
    for key in PAPER_KEYS:
        if key not in out:
            out[key] = np.asarray(drive[DRIVE_COLUMNS[key]], dtype=float)
    return out


def same(u: float, v: float) -> bool:
    """Equal axis values, NaN equal to NaN."""
    return (np.isnan(u) and np.isnan(v)) or bool(abs(u - v) <= 1e-9 * max(1.0, abs(u), abs(v)))


def distinct(values) -> list[float]:
    """Sorted distinct values, NaN last (once)."""
    v = [float(x) for x in values]
    finite = sorted({x for x in v if np.isfinite(x)})
    return finite + ([float("nan")] if any(np.isnan(x) for x in v) else [])


def check_keys(a: Archive, *keys: str | None) -> None:
    for key in keys:
        if key is not None and key not in a.axes and key not in PAPER_KEYS:
            known = ", ".join(list(a.axes) + [k for k in PAPER_KEYS if k not in a.axes])
            raise ValueError(f"'{key}' is not an axis of campaign '{a.campaign_name}' (choose from {known})")


def layout(a: Archive, x: str | None = None, panels: str | None = None) -> dict:
    """Which key goes on the x axis, which one makes the panels and which ones
    make the series within a panel. Defaults: x is the tube width when it is
    swept, else the first swept axis that is not Γ or ω; the panels are Γ when
    swept, else the next swept axis; the series are the remaining axes and ω.
    The paper's grid gets the paper's layout (x Dc, a panel per Γ, a marker per ω);
    a grains.count × contact.gamma campaign gets x grains.count and a panel per contact.gamma."""
    check_keys(a, x, panels)
    if x is not None and x == panels:
        raise ValueError(f"'{x}' cannot be both the x axis and the panels")
    axes = list(a.axes)
    others = [k for k in axes if k not in PAPER_KEYS]
    if x is None:
        preferred = (["tube.dc"] if "tube.dc" in axes else []) + others + ["tube.dc", "drive.omega", "drive.gamma"]
        x = next(k for k in preferred if k != panels)
    if panels is None:
        rest = [k for k in axes if k != x]
        preferred = (["drive.gamma"] if "drive.gamma" in rest else []) + \
            [k for k in rest if k != "drive.omega"] + ["drive.gamma", "drive.omega", "tube.dc"]
        panels = next(k for k in preferred if k != x)
    series = [k for k in axes if k not in (x, panels)]
    if "drive.omega" not in series and "drive.omega" not in (x, panels):
        series.append("drive.omega")
    return {"x": x, "panels": panels, "series": series}


def describe_figure(fig, path: str | None = None) -> dict:
    """A JSON-able description of a figure: suptitle, and for each panel its
    title, axis labels, legend entries and artist counts (for tests and --describe)."""
    sup = fig._suptitle.get_text() if getattr(fig, "_suptitle", None) is not None else ""
    panels = []
    for ax in fig.axes:
        if not ax.get_visible() or ax.get_label() == "<colorbar>":
            continue
        legend = ax.get_legend()
        panels.append({
            "title": " | ".join(t for t in (ax.get_title("left"), ax.get_title(), ax.get_title("right")) if t),
            "xlabel": ax.get_xlabel(),
            "ylabel": ax.get_ylabel(),
            "lines": len(ax.lines),
            "collections": len(ax.collections),
            "patches": len(ax.patches),
            "containers": len(ax.containers),
            "texts": [t.get_text() for t in ax.texts],
            "legend": [t.get_text() for t in legend.get_texts()] if legend else [],
            "quivers": sum(1 for c in ax.collections if type(c).__name__ == "Quiver"),
        })
    return {"file": path, "suptitle": sup, "panels": panels,
            "texts": [t.get_text() for t in fig.texts]}


def print_description(figures: list[dict], **extra) -> None:
    doc = {"figures": figures}
    doc.update(extra)
    print(json.dumps(doc, indent=1, ensure_ascii=False, default=_json_default))


def _json_default(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def output_prefix(out: str | None, archive_path: str, suffix: str) -> str:
    """--out without its .png, or ARCHIVE without .h5 + suffix."""
    import os

    prefix = out or os.path.splitext(archive_path)[0] + suffix
    return prefix[:-4] if prefix.endswith(".png") else prefix


def save_figures(figures, describe: bool, **extra) -> None:
    """Saves each (path, figure) (exit 1 with a message if one cannot be
    written), then prints the paths, or with `describe` the JSON description
    with `extra` (the plot commands' --describe)."""
    descs = []
    for path, fig in figures:
        try:
            fig.savefig(path)
        except OSError as e:
            cli.fail(f"cannot write '{path}': {e.strerror or e}", code=1)
        descs.append(describe_figure(fig, path))
    if describe:
        print_description(descs, **extra)
    else:
        for d in descs:
            print(d["file"])


def value_text(key: str, v: float) -> str:
    """'Γ=5', 'grains.count=200', 'Dc=none' (no tube)."""
    if key == "tube.dc" and np.isnan(v):
        return "no tube"
    return f"{axis_label(key)}={format_number(v)}"
