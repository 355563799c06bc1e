"""Reader for vibrobed campaign archives (HDF5, schema versions 1 to 3).

The archive layout is defined by src/archive/schema.cpp (datasets) and
src/archive/archive.cpp (root attributes); docs/ARCHIVE.md describes it for
users. This module reads only what the schema documents, plus any further
per-case column a newer vibrobed adds (see `Archive.to_pandas`):

    >>> import vibrobed
    >>> with vibrobed.open("quick.h5") as a:
    ...     print(a.axes, a.counts, a.partial)
    ...     dz = a.case("delta_z_mean")          # /cases/delta_z_mean, [cases]
    ...     agg = a.aggregates()                 # per grid point, mean/sem/n
    ...     df = a.to_pandas()                   # one row per case, a column per axis key
    ...     ds = a.to_xarray()                   # dims: the axis keys and "replica"

Needs h5py and numpy; pandas and xarray only for to_pandas/to_xarray.
"""

from __future__ import annotations

import functools
import math
import os
import re
import stat
import warnings

import numpy as np

try:  # Python >= 3.11
    import tomllib
except ImportError:  # pragma: no cover
    tomllib = None

from . import row_checksum
from .geometry import _GEOMETRY_KEYS, Geometry, flatten as _flatten
from .schema import *  # noqa: F401,F403  (the schema's names stay importable from vibrobed.archive)
from .aggregates import LIMIT_AGGREGATES
from .schema import (ADAPTIVE_DATASETS, ADAPTIVE_DECISIONS, ATTEMPT_OUTCOMES, AXIS_LABELS, BED_SCHEMA,
                     CHECKSUM_SINCE_3, FORMAT_NAME, INT_ATTRIBUTES, PROVENANCE_TEXTS, SCHEMA, SCHEMA_VERSION,
                     SNAPSHOT_DATASETS, STRING_ATTRIBUTES, _bed_schema, newer_than, stationarity_names)
from .stats import format_mean_sem, mean_sem, student_two_sided_p  # noqa: F401  (public since schema 2)

class ArchiveError(Exception):
    """The file is missing, not HDF5, not a vibrobed archive, or inconsistent."""


class CorruptRowsWarning(UserWarning):
    """Committed case rows whose data no longer match their row checksum."""


def _one_value(attrs, name: str, path: str):
    """A root attribute that must be one value: an array or an empty one (a
    foreign or damaged file) is refused, not read."""
    value = attrs[name]
    if not isinstance(value, (bytes, str, int, float, np.generic)) and np.ndim(value) != 0:
        raise ArchiveError(f"'{path}' is corrupt: attribute '{name}' is not a single value")
    if type(value).__name__ == "Empty":
        raise ArchiveError(f"'{path}' is corrupt: attribute '{name}' is not a single value")
    return value


def _int_attr(attrs, name: str, path: str) -> int:
    value = _one_value(attrs, name, path)
    if isinstance(value, (bytes, str)) or not float(value).is_integer():
        raise ArchiveError(f"'{path}' is corrupt: attribute '{name}' is not an integer")
    return int(value)


def _text_attr(attrs, name: str, path: str) -> str:
    value = _one_value(attrs, name, path)
    if not isinstance(value, (bytes, str, np.bytes_, np.str_)):
        raise ArchiveError(f"'{path}' is corrupt: attribute '{name}' is not a string")
    return _text(value)


def _enum_table(ds) -> dict[int, str]:
    """Code -> name of an "enum" dataset, from the file itself: its attribute
    'enum' ("0 pending\\n1 running...", the C++ table kCaseStatusNames), or, in
    archives written before that attribute, the codes its description lists
    ("0 pending, 1 running, 2 done, ...")."""
    text = _text(ds.attrs.get("enum", b"")) or _text(ds.attrs.get("description", b""))
    table = {int(code): name for code, name in re.findall(r"(?:^|[\s,])(\d+) ([a-z_]+)", text)}
    if not table:
        raise ArchiveError(f"{ds.file.filename}: {ds.name} lists no codes (no attribute 'enum', no codes in its "
                           f"description)")
    return table


def _text(value) -> str:
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).split(b"\0", 1)[0].decode("utf-8", "replace")
    return str(value)


def _texts(array) -> list[str]:
    return [_text(v) for v in np.asarray(array).ravel()]


def format_number(v, digits: int = 4) -> str:
    """Compact number for labels: 5.0 -> '5', 0.125 -> '0.125', NaN -> 'nan'."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "nan"
    return f"{float(v):.{digits}g}"


class Archive:
    """An open vibrobed archive (read only). Use as a context manager."""

    def __init__(self, path: str, verify: bool = True):
        import h5py  # Debian python3-h5py

        self.path = path
        if not os.path.exists(path):
            raise ArchiveError(f"'{path}': no such file")
        if os.path.isdir(path):
            raise ArchiveError(f"'{path}' is a directory, not an archive")
        if not stat.S_ISREG(os.stat(path).st_mode):  # a FIFO would block the open for ever
            raise ArchiveError(f"'{path}' is not a regular file (a FIFO, socket or device), not an archive")
        try:
            is_hdf5 = h5py.is_hdf5(path)
        except OSError as e:
            raise ArchiveError(f"'{path}': cannot read ({e.strerror or e})") from None
        if not is_hdf5:
            raise ArchiveError(f"'{path}' is not an HDF5 file (not a vibrobed archive)")
        try:
            self.h5 = h5py.File(path, "r")
        except OSError as e:
            raise ArchiveError(f"'{path}': cannot open as HDF5 (truncated or locked?): {e}") from None
        try:
            self._validate()
        except Exception:
            self.h5.close()
            raise
        self._cache: dict[str, np.ndarray] = {}
        if verify:
            try:
                bad = self.corrupt_rows()
            except ArchiveError:
                self.h5.close()
                raise
            if len(bad):
                warnings.warn(f"'{path}': {len(bad)} committed case row(s) no longer match their checksum "
                              f"(case {', '.join(str(c) for c in bad[:20])}{' ...' if len(bad) > 20 else ''}): "
                              "see 'vibrobed verify', recompute with 'vibrobed rerun --corrupt'",
                              CorruptRowsWarning, stacklevel=3)

    def corrupt_rows(self) -> list[int]:
        """Committed (done or failed) cases whose row no longer matches cases/row_checksum
        (and uncommitted ones that carry a checksum): vibrobed/row_checksum.py."""
        try:
            return row_checksum.corrupt_rows(self.h5, self.n_cases, self.status, _text,
                                             (self.status_code("done"), self.status_code("failed")))
        except (ValueError, TypeError, KeyError, OSError) as e:
            raise ArchiveError(f"'{self.path}' is corrupt: its row checksums cannot be checked ({e})") from None

    # -- opening ---------------------------------------------------------
    def _validate(self) -> None:
        attrs = self.h5.attrs
        if "format" not in attrs:
            raise ArchiveError(f"'{self.path}' is an HDF5 file but not a vibrobed archive (no 'format' attribute)")
        fmt = _text_attr(attrs, "format", self.path)
        if fmt != FORMAT_NAME:
            raise ArchiveError(f"'{self.path}' is not a vibrobed archive (format '{fmt}')")
        if "schema_version" not in attrs:
            raise ArchiveError(f"'{self.path}' is corrupt: missing attribute 'schema_version'")
        version = _int_attr(attrs, "schema_version", self.path)
        if version > SCHEMA_VERSION:
            raise ArchiveError(f"'{self.path}' has archive schema version {version}, newer than this reader "
                               f"({SCHEMA_VERSION}): use the tools of a newer vibrobed")
        if version < 1:
            raise ArchiveError(f"'{self.path}' has an invalid schema version {version}")
        self.schema_version = version
        for name in INT_ATTRIBUTES + STRING_ATTRIBUTES:
            if name not in attrs:
                raise ArchiveError(f"'{self.path}' is corrupt or incomplete: missing attribute '{name}'")
        self.format = fmt
        self.campaign_name = _text_attr(attrs, "campaign_name", self.path)
        self.campaign_seed = _text_attr(attrs, "campaign_seed", self.path)
        self.n_cases = _int_attr(attrs, "cases", self.path)
        self.grid_points = _int_attr(attrs, "grid_points", self.path)
        self.replicas = _int_attr(attrs, "replicas", self.path)
        self.max_periods = _int_attr(attrs, "max_periods", self.path)
        self.max_window = _int_attr(attrs, "max_window", self.path)
        self.flow_nx = _int_attr(attrs, "flow_nx", self.path)
        self.flow_nz = _int_attr(attrs, "flow_nz", self.path)
        self.snapshot_frames = _int_attr(attrs, "snapshot_frames", self.path)
        self.sub_particles = _int_attr(attrs, "sub_particles", self.path)
        self.adaptive_rounds = _int_attr(attrs, "adaptive_rounds", self.path) if "adaptive_rounds" in attrs else 0
        axes = _text_attr(attrs, "axes", self.path)
        self.axes: list[str] = axes.split("\n") if axes else []
        if self.n_cases < 0 or self.grid_points < 0 or self.max_periods < 1:
            raise ArchiveError(f"'{self.path}' has an inconsistent layout")
        for name in ("cases/status", "cases/grid_index", "cases/replica", "cases/gamma", "cases/omega",
                     "cases/dc", "grid/params"):
            if name not in self.h5 or not hasattr(self.h5[name], "shape"):  # missing, or a group
                raise ArchiveError(f"'{self.path}' is corrupt or incomplete: dataset '{name}' is missing")
        if self.h5["cases/status"].shape != (self.n_cases,) or self.h5["cases/status"].dtype.kind not in "iu":
            raise ArchiveError(f"'{self.path}' is inconsistent: cases/status has shape "
                               f"{self.h5['cases/status'].shape} and type {self.h5['cases/status'].dtype}, "
                               f"expected ({self.n_cases},) integers")

    def close(self) -> None:
        self.h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- raw datasets ----------------------------------------------------
    def read(self, name: str) -> np.ndarray:
        """A documented dataset, whole (e.g. 'cases/I', 'aggregates/done');
        fixed-length string datasets come back as lists of str."""
        if (name not in SCHEMA and name not in BED_SCHEMA and name not in PROVENANCE_TEXTS and
                not self._is_dataset(name)):
            raise ArchiveError(f"'{name}' is not a dataset of archive schema version {SCHEMA_VERSION}")
        if name in self._cache:
            return self._cache[name]
        if name not in self.h5:
            if name in SNAPSHOT_DATASETS:
                raise ArchiveError(f"'{self.path}' has no snapshots (snapshot_frames = {self.snapshot_frames})")
            if name in ADAPTIVE_DATASETS:
                raise ArchiveError(f"'{self.path}' is not an adaptive campaign (no /adaptive decisions)")
            if name in CHECKSUM_SINCE_3 and self.schema_version < 3:
                return np.zeros(self.n_cases, dtype=np.uint64)
            if newer_than(name, self.schema_version):
                n = self.grid_points if name.startswith("aggregates/") else self.n_cases
                return np.full(n, np.nan)
            if name in BED_SCHEMA and self.schema_version < _bed_schema.SINCE:
                shape = BED_SCHEMA[name][0]
                return np.full((self.n_cases, _bed_schema.MAX_PHASES) if "," in shape else self.n_cases, np.nan)
            raise ArchiveError(f"'{self.path}' is corrupt or incomplete: dataset '{name}' is missing")
        ds = self.h5[name]
        if ds.dtype.kind == "S":
            value = _texts(ds[()]) if ds.shape != () else _text(ds[()])
        else:
            value = ds[()]
        self._cache[name] = value
        return value

    def _is_dataset(self, name: str) -> bool:
        """True for a dataset in the file that the schema above does not list
        (a column added by a newer vibrobed of the same schema version)."""
        import h5py

        return name in self.h5 and isinstance(self.h5.get(name), h5py.Dataset)

    def case(self, column: str) -> np.ndarray:
        """A per-case dataset by its short name: case('I') is /cases/I."""
        return self.read(column if column.startswith("cases/") else "cases/" + column)

    def case_row(self, column: str, case_id: int) -> np.ndarray:
        """One case's row of a per-case dataset, without reading the others
        (use for the big flow and snapshot datasets)."""
        name = column if column.startswith("cases/") else "cases/" + column
        if name in self._cache:
            return self._cache[name][case_id]
        if name not in SCHEMA and name not in BED_SCHEMA and not self._is_dataset(name):
            raise ArchiveError(f"'{name}' is not a dataset of archive schema version {SCHEMA_VERSION}")
        if name not in self.h5:
            if name in SNAPSHOT_DATASETS:
                raise ArchiveError(f"'{self.path}' has no snapshots (snapshot_frames = {self.snapshot_frames})")
            raise ArchiveError(f"'{self.path}' is corrupt or incomplete: dataset '{name}' is missing")
        return self.h5[name][case_id]

    def units(self, name: str) -> str:
        name = name if "/" in name else "cases/" + name
        return _text(self.h5[name].attrs.get("units", b""))

    def description(self, name: str) -> str:
        name = name if "/" in name else "cases/" + name
        return _text(self.h5[name].attrs.get("description", b""))

    # -- status ----------------------------------------------------------
    @property
    def status(self) -> np.ndarray:
        return self.case("status").astype(int)

    def enum_names(self, name: str) -> dict[int, str]:
        """Code -> name of an enum dataset ("cases/status", "attempts/outcome"), as the archive spells it."""
        if name not in self._enum_cache:
            self._enum_cache[name] = _enum_table(self.h5[name])
        return self._enum_cache[name]

    @functools.cached_property
    def _enum_cache(self) -> dict[str, dict[int, str]]:
        return {}

    @property
    def status_names(self) -> dict[int, str]:
        """Code -> name of the case statuses (pending, running, done, failed, reserved)."""
        return self.enum_names("cases/status")

    def status_code(self, name: str) -> int:
        """The code of the case status `name` ("done"), as this archive spells it."""
        for code, known in self.status_names.items():
            if known == name:
                return code
        raise ArchiveError(f"'{self.path}': no case status '{name}' (it has {', '.join(self.status_names.values())})")

    def status_name(self, code) -> str:
        """The name of a case status code ("done"), or the code as text if the archive does not name it."""
        return self.status_names.get(int(code), str(int(code)))

    def has_status(self, *names: str) -> np.ndarray:
        """Boolean mask of the cases whose status is one of `names`."""
        return np.isin(self.status, [self.status_code(n) for n in names])

    @property
    def counts(self) -> dict[str, int]:
        s = self.status
        return {name: int(np.count_nonzero(s == code)) for code, name in self.status_names.items()}

    @property
    def n_done(self) -> int:
        return self.counts["done"]

    @property
    def done(self) -> np.ndarray:
        """Boolean mask of the done cases (the only ones whose results count)."""
        return self.has_status("done")

    @property
    def partial(self) -> bool:
        """True if any case is still pending or running (interrupted or in progress)."""
        c = self.counts
        return c["pending"] + c["running"] > 0

    def partial_label(self) -> str:
        return f"PARTIAL: {self.n_done} of {self.n_cases} cases done"

    def title_suffix(self) -> str:
        """' [PARTIAL: k of n cases done]' when partial, else ''."""
        return f"  [{self.partial_label()}]" if self.partial else ""

    # -- grid ------------------------------------------------------------
    @property
    def grid_params(self) -> np.ndarray:
        """[grid_points, max(1, len(axes))] axis values of each grid point."""
        return np.asarray(self.read("grid/params"), dtype=float).reshape(self.grid_points, -1)

    def grid_dict(self, g: int) -> dict[str, float]:
        """The numbers /grid/params stores for grid point g: a numeric axis's value, but the INDEX of a
        boolean or string value in its axis (tube.columns = [true, false] stores 0 for true): use
        grid_values for what the campaign wrote."""
        row = self.grid_params[g]
        return {key: float(row[k]) for k, key in enumerate(self.axes)}

    def axis_values(self, key: str) -> list | None:
        """The values of axis `key` as the stored campaign text writes them (bool, str or number), in the
        axis's order; None when the text is missing or does not parse."""
        if not hasattr(self, "_axis_cache"):
            self._axis_cache = {}
            if tomllib is not None:
                try:
                    axes = tomllib.loads(self.provenance().get("campaign_text", "")).get("axes", {})
                    self._axis_cache = {k: list(v) for k, v in axes.items() if isinstance(v, list)}
                except (tomllib.TOMLDecodeError, TypeError, AttributeError):
                    pass
        return self._axis_cache.get(key)

    def grid_values(self, g: int) -> dict:
        """Grid point g's axis values as the campaign wrote them: True/False and strings for
        non-numeric axes (decoded from the index /grid/params stores), numbers otherwise."""
        out = {}
        for key, number in self.grid_dict(g).items():
            values = self.axis_values(key)
            index = int(number) if math.isfinite(number) and number == int(number) else -1
            if values and 0 <= index < len(values) and not _is_number(values[index]):
                out[key] = values[index]
            else:
                out[key] = number
        return out

    def grid_label(self, g: int, sep: str = ", ") -> str:
        d = self.grid_values(g)
        if not d:  # no axes: the drive and tube of the (single) point
            drive = self.grid_drive()
            d = {"drive.gamma": drive["gamma"][g], "drive.omega": drive["omega"][g]}
            if np.isfinite(drive["dc"][g]):
                d["tube.dc"] = drive["dc"][g]
        return sep.join(f"{AXIS_LABELS.get(k, k)}={value_text(v)}" for k, v in d.items())

    def grid_drive(self) -> dict[str, np.ndarray]:
        """gamma, omega, dc of each grid point (from its first case), NaN if it has no case."""
        out = {k: np.full(self.grid_points, np.nan) for k in ("gamma", "omega", "dc")}
        gi = self.case("grid_index").astype(int)
        for name in out:
            col = self.case(name)
            for c in range(self.n_cases - 1, -1, -1):
                if 0 <= gi[c] < self.grid_points:
                    out[name][gi[c]] = col[c]
        return out

    def cases_of(self, g: int, done_only: bool = True) -> np.ndarray:
        mask = self.case("grid_index").astype(int) == g
        if done_only:
            mask &= self.done
        return np.flatnonzero(mask)

    def case_label(self, c: int) -> str:
        g = int(self.case("grid_index")[c])
        return f"case {c}: {self.grid_label(g)}, replica {int(self.case('replica')[c])}"

    # -- aggregates ------------------------------------------------------
    def compute_aggregates(self) -> dict[str, np.ndarray]:
        """Per grid point statistics and checks over the done cases, like
        ComputeAggregates() in src/archive/aggregates.cpp (vibrobed.aggregates)."""
        from .aggregates import compute_aggregates

        return compute_aggregates(self)

    def stored_aggregates(self) -> dict[str, np.ndarray] | None:
        """/aggregates as written by the last finished sweep/resume/rerun, or
        None if they were never written (done = -1, the fill value)."""
        names = ("delta_z_mean", "delta_z_sd", "delta_z_sem", "delta_z_n", "I_mean", "I_sd", "I_sem", "I_n",
                 "done", "failed", "requested", "failure_fraction", "nonstationary", "delta_z_halves_p", "I_halves_p",
                 "memory_slope", "memory_slope_se", "memory_p", "flags") + LIMIT_AGGREGATES
        out = {k: np.asarray(self.read("aggregates/" + k)) for k in names}
        if out["done"].size and np.any(out["done"] < 0):
            return None
        out["source"] = "archive"
        return out

    def adaptive_decisions(self) -> list[dict] | None:
        """Adaptive campaigns: the last decision of each grid point (round,
        decision name, requested, done, failed, sems); None otherwise."""
        if self.adaptive_rounds <= 0:
            return None
        decision = np.asarray(self.read("adaptive/decision"))
        cols = {k: np.asarray(self.read("adaptive/" + k)) for k in ("requested", "done", "failed", "delta_z_sem",
                                                                     "I_sem")}
        out = []
        for g in range(self.grid_points):
            reached = np.flatnonzero(decision[:, g] >= 0)
            if not reached.size:
                out.append(None)
                continue
            r = int(reached[-1])
            out.append({"round": r, "decision": ADAPTIVE_DECISIONS.get(int(decision[r, g]), "?"),
                        **{k: v[r, g].item() for k, v in cols.items()}})
        return out

    def nonstationary_cases(self) -> list[dict]:
        """Done cases with a stationarity flag (docs/STATISTICS.md 1.4)."""
        flags = np.nan_to_num(self.case("stationarity_flags")).astype(int)
        out = []
        for c in np.flatnonzero(self.done & (flags != 0)):
            out.append({"case": int(c), "grid": self.grid_label(int(self.case("grid_index")[c])),
                        "replica": int(self.case("replica")[c]), "flags": stationarity_names(int(flags[c])),
                        "delta_z_drift_z": float(self.case("delta_z_drift_z")[c]),
                        "I_period_drift_z": float(self.case("I_period_drift_z")[c])})
        return out

    def modified_cases(self) -> list[int]:
        """Cases whose last attempt ran with a physics override (cases/modified)."""
        if self.schema_version < 2:
            return []
        return [int(c) for c in np.flatnonzero(np.nan_to_num(self.case("modified")) != 0)]

    def aggregates(self) -> dict[str, np.ndarray]:
        """Per grid point aggregates: /aggregates when written and consistent
        with the case rows (same done/failed counts), else computed from the
        done cases. The 'source' key says which ('archive' or 'computed')."""
        stored = self.stored_aggregates()
        computed = self.compute_aggregates()
        if stored is not None and np.array_equal(stored["done"], computed["done"]) and \
                np.array_equal(stored["failed"], computed["failed"]):
            return stored
        return computed

    # -- failures, attempts, runs, provenance ----------------------------
    def failures(self) -> list[dict]:
        """Failed cases, with reason, host, rank and step."""
        reason, host = self.case("reason"), self.case("host")
        rank, step = self.case("worker_rank"), self.case("fail_step")
        out = []
        for c in np.flatnonzero(self.has_status("failed")):
            out.append({"case": int(c), "grid": self.grid_label(int(self.case("grid_index")[c])),
                        "replica": int(self.case("replica")[c]), "reason": reason[c], "host": host[c],
                        "rank": int(rank[c]), "fail_step": int(step[c])})
        return out

    def unfinished(self) -> list[dict]:
        """Pending and running cases (running = interrupted or still going)."""
        s = self.status
        reason = self.case("reason")
        return [{"case": int(c), "status": self.status_name(s[c]), "grid": self.grid_label(int(self.case("grid_index")[c])),
                 "replica": int(self.case("replica")[c]), "reason": reason[c]}
                for c in np.flatnonzero(self.has_status("pending", "running"))]

    def attempts(self) -> list[dict]:
        ids = np.asarray(self.read("attempts/case_id"))
        cols = {k: self.read("attempts/" + k) for k in ("run", "outcome", "reason", "worker_rank", "host",
                                                        "start_time", "end_time", "wall_s", "write_s")
                if "attempts/" + k in self.h5}
        out = []
        for r in np.flatnonzero(ids >= 0):
            row = {"row": int(r), "case": int(ids[r])}
            for k, v in cols.items():
                val = v[r]
                row[k] = val if isinstance(val, str) else (float(val) if k.endswith(("time", "_s")) else int(val))
            row["outcome_name"] = ATTEMPT_OUTCOMES.get(row["outcome"], str(row["outcome"]))
            out.append(row)
        return out

    def runs(self) -> list[dict]:
        kinds = self.read("runs/kind")
        cols = {k: self.read("runs/" + k) for k in ("command", "start_time", "end_time", "ranks", "git_commit",
                                                    "exit_code", "setup_s", "finalise_s", "scheduler_busy_s")
                if "runs/" + k in self.h5}
        out = []
        for r, kind in enumerate(kinds):
            if not kind:
                continue
            row = {"row": r, "kind": kind}
            for k, v in cols.items():
                val = v[r]
                row[k] = val if isinstance(val, str) else (float(val) if k.endswith(("time", "_s")) else int(val))
            out.append(row)
        return out

    def provenance(self) -> dict[str, str]:
        out = {}
        if "provenance" in self.h5:
            for k, v in self.h5["provenance"].attrs.items():
                out[k] = _text(v) if not np.issubdtype(np.asarray(v).dtype, np.integer) else str(int(v))
        for name in PROVENANCE_TEXTS:
            out[name.split("/")[1]] = self.read(name) if name in self.h5 else ""
        return out

    # -- geometry ---------------------------------------------------------
    def _scene_keys(self) -> dict:
        if hasattr(self, "_scene_cache"):
            return self._scene_cache
        keys: dict = {}
        prov = self.provenance()
        if tomllib is not None:
            try:
                keys.update(_flatten(tomllib.loads(prov.get("scene_text", ""))))
            except (tomllib.TOMLDecodeError, TypeError):
                pass
            try:
                camp = tomllib.loads(prov.get("campaign_text", ""))
                keys.update(_flatten(camp.get("set", {})))
            except (tomllib.TOMLDecodeError, TypeError, AttributeError):
                pass
        self._scene_cache = keys
        return keys

    def scene_value(self, key: str, default=None):
        """A scene key ('section.key') as the base scene text and the campaign's
        [set] give it (not the axes or [[override]]); default if absent."""
        return self._scene_keys().get(key, default)

    def geometry(self, case_id: int | None = None) -> Geometry:
        """Vessel, tube and grain geometry (of one case if given: its axis values apply)."""
        geo = Geometry()
        keys = dict(self._scene_keys())
        keys["tube"] = any(k.startswith("tube.") for k in keys)
        if case_id is not None:
            params = np.asarray(self.case("params"), dtype=float).reshape(self.n_cases, -1)[case_id]
            for k, key in enumerate(self.axes):
                if key in _GEOMETRY_KEYS and k < params.size and np.isfinite(params[k]) and \
                        not isinstance(getattr(geo, _GEOMETRY_KEYS[key]), str):
                    keys[key] = float(params[k])
        for key, attr in _GEOMETRY_KEYS.items():
            if key in keys:
                default = getattr(geo, attr)
                try:
                    setattr(geo, attr, type(default)(keys[key]))
                except (TypeError, ValueError):
                    pass
        dc = self.case("dc")
        if case_id is not None:
            geo.tube = bool(np.isfinite(dc[case_id]))
            if geo.tube:
                geo.dc = float(dc[case_id])
        else:
            geo.tube = bool(np.any(np.isfinite(dc))) or keys["tube"]
        return geo


    # -- tables ---------------------------------------------------------
    def to_pandas(self, done_only: bool = False):
        """The cases as a pandas DataFrame (vibrobed.frames.cases_frame)."""
        from .frames import cases_frame

        return cases_frame(self, done_only=done_only)

    def to_xarray(self, done_only: bool = True):
        """The cases as an xarray Dataset with the axis keys and "replica" as
        dimensions (vibrobed.frames.cases_dataset)."""
        from .frames import cases_dataset

        return cases_dataset(self, done_only=done_only)

    def grid_frame(self):
        """One row per grid point: axis values, Γ/ω/Dc and the aggregates
        (vibrobed.frames.grid_frame)."""
        from .frames import grid_frame

        return grid_frame(self)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def value_text(v) -> str:
    """An axis value as a campaign file writes it: true/false, a string as is, a number compactly."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return v if isinstance(v, str) else format_number(v)


def open_archive(path: str, verify: bool = True) -> Archive:
    """Opens a vibrobed archive read-only (raises ArchiveError with a one-line
    message when it is missing, not HDF5, not an archive or too new). With
    `verify`, warns (CorruptRowsWarning) about committed case rows whose data no
    longer match their row checksum."""
    return Archive(path, verify=verify)
