"""Tables of an archive: the cases as a pandas DataFrame, the cases as an
xarray Dataset with one dimension per campaign axis, the grid points with
their aggregates.

The columns are read generically: every one-dimensional /cases dataset whose
length is the number of cases becomes a column, so a column that a later
vibrobed adds appears without a change here. The axis values come from
/cases/params and the axis keys (root attribute `axes`), under the full key
names ("drive.gamma", "grains.count"): short names are ambiguous
("contact.gamma" is not the drive's Γ).

A documented column that the file lacks (an archive written before the column
existed) is left out with one warning naming the columns, never an error.
"""

from __future__ import annotations

import warnings

import numpy as np

from .archive import SCHEMA, Archive, newer_than

# Columns every version-1 archive has (Archive() refuses a file without them).
REQUIRED_COLUMNS = ("case_id", "grid_index", "replica", "seed", "status", "gamma", "omega", "dc")
# The Γ, ω and Dc of every case, under the axis key they have when swept.
DRIVE_COLUMNS = {"drive.gamma": "gamma", "drive.omega": "omega", "tube.dc": "dc"}


class MissingColumnsWarning(UserWarning):
    """A documented per-case column is absent from the archive (older writer)."""


def per_case_columns(a: Archive) -> list[str]:
    """Short names of the 1-D /cases datasets with one entry per case, in file order."""
    import h5py

    names = []
    group = a.h5.get("cases")
    if group is None:
        return names
    for name, obj in group.items():
        if isinstance(obj, h5py.Dataset) and obj.ndim == 1 and obj.shape[0] == a.n_cases:
            names.append(name)
    return names


def _documented_1d_columns() -> list[str]:
    return [k.split("/", 1)[1] for k, (shape, _) in SCHEMA.items()
            if k.startswith("cases/") and shape == "cases"]


def missing_columns(a: Archive) -> list[str]:
    """Documented 1-D per-case columns that this archive does not have."""
    present = set(per_case_columns(a))
    return [c for c in _documented_1d_columns() if c not in present and not newer_than("cases/" + c, a.schema_version)]


def axis_values(a: Archive) -> np.ndarray:
    """[cases, len(axes)] axis values of every case (from /cases/params)."""
    params = np.asarray(a.case("params"), dtype=float).reshape(a.n_cases, -1)
    return params[:, :len(a.axes)]


def _warn_missing(a: Archive) -> None:
    missing = missing_columns(a)
    if missing:
        warnings.warn(f"'{a.path}' has no column(s) {', '.join(missing)} (written by an older vibrobed); "
                      "they are left out", MissingColumnsWarning, stacklevel=3)


def cases_frame(a: Archive, done_only: bool = False):
    """One row per case, indexed by case id: a column per axis key (float),
    `status_name`, then every 1-D /cases column (texts as str)."""
    import pandas as pd

    _warn_missing(a)
    data: dict = {}
    values = axis_values(a)
    for k, key in enumerate(a.axes):
        data[key] = values[:, k]
    for name in per_case_columns(a):
        if name in data:
            continue
        col = a.case(name)
        data[name] = list(col) if isinstance(col, list) else np.asarray(col)
    status = np.asarray(data["status"]).astype(int)
    data["status_name"] = [a.status_name(s) for s in status]
    df = pd.DataFrame(data)
    df.index = pd.Index(np.asarray(data.get("case_id", np.arange(a.n_cases))).astype(int), name="case")
    if done_only:
        df = df[status == a.status_code("done")]
    df.attrs.update({"archive": a.path, "campaign": a.campaign_name, "axes": list(a.axes),
                     "units": {c: a.units(c) for c in per_case_columns(a)}})
    return df


def cases_dataset(a: Archive, done_only: bool = True):
    """The numeric 1-D case columns as an xarray Dataset with dimensions
    (*axis keys, "replica"): ds["delta_z_mean"].sel({"drive.gamma": 7}).
    Grid points a campaign leaves out (a `where` filter) and, with done_only
    (the default), cases that are not done are NaN. Without axes the only
    dimension is "replica". Text columns are left out (use cases_frame)."""
    import xarray as xr

    df = cases_frame(a, done_only=False)
    status = df["status"].to_numpy().astype(int)
    index_keys = list(a.axes) + ["replica"]
    numeric = [c for c in df.columns
               if c not in index_keys and c != "status_name" and df[c].dtype.kind in "biuf"]
    table = df[index_keys + numeric].copy()
    if done_only:
        not_done = status != a.status_code("done")
        for c in numeric:
            if c in ("case_id", "grid_index", "seed", "status"):
                continue
            table[c] = table[c].astype(float)
            table.loc[not_done, c] = np.nan
    table = table.set_index(index_keys)
    ds = xr.Dataset.from_dataframe(table)
    for c in numeric:
        units = a.units(c)
        if units:
            ds[c].attrs["units"] = units
        description = a.description(c)
        if description:
            ds[c].attrs["description"] = description
    ds.attrs.update({"archive": a.path, "campaign": a.campaign_name, "axes": "\n".join(a.axes),
                     "replicas": a.replicas, "done_only": int(done_only)})
    return ds


def grid_frame(a: Archive):
    """One row per grid point (index "grid"): a column per axis key, the Γ, ω
    and Dc of the point under "drive.gamma", "drive.omega", "tube.dc" when they
    are not axes (NaN Dc: no tube), then the aggregates (/aggregates when
    consistent with the case rows, else computed; attrs["source"] says which)."""
    import pandas as pd

    data: dict = {}
    params = a.grid_params
    for k, key in enumerate(a.axes):
        data[key] = params[:, k]
        if a.axis_values(key) and any(isinstance(v, (bool, str)) for v in a.axis_values(key)):
            # booleans and strings as the campaign wrote them, not the index /grid/params stores
            data[key] = [a.grid_values(g)[key] for g in range(a.grid_points)]
    drive = a.grid_drive()
    for key, short in DRIVE_COLUMNS.items():
        if key not in data:
            data[key] = drive[short]
    agg = a.aggregates()
    for name, v in agg.items():
        if name != "source":
            data[name] = np.asarray(v)
    df = pd.DataFrame(data, index=pd.Index(np.arange(a.grid_points), name="grid"))
    df.attrs.update({"source": agg["source"], "axes": list(a.axes), "campaign": a.campaign_name})
    return df


def text_columns(a: Archive) -> list[str]:
    """The 1-D per-case columns that hold text (reason, host, ...)."""
    return [c for c in per_case_columns(a) if a.h5["cases/" + c].dtype.kind == "S"]


__all__ = ["MissingColumnsWarning", "cases_frame", "cases_dataset", "grid_frame", "missing_columns",
           "per_case_columns", "axis_values", "text_columns"]
