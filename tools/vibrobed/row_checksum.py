"""Row checksums of a vibrobed archive (cases/row_checksum, docs/ARCHIVE.md
"Row checksums"): FNV-1a 64 over the row index (int64, little-endian) and the
row's stored bytes in each dataset the checksum's attribute 'columns' lists, in
that order. The list comes from the file, so a column added later is covered
without a copy of the schema here."""

from __future__ import annotations

import numpy as np

ROW_CHECKSUM = "cases/row_checksum"
_FNV_OFFSET = np.uint64(14695981039346656037)
_FNV_PRIME = np.uint64(1099511628211)


def _fnv1a_rows(state: np.ndarray, data: np.ndarray) -> None:
    """Feeds each row of `data` (uint8, [rows, bytes]) into that row's FNV-1a state, in place."""
    for j in range(data.shape[1]):
        np.bitwise_xor(state, data[:, j], out=state)
        np.multiply(state, _FNV_PRIME, out=state)


def _stored_bytes(col, n: int) -> np.ndarray:
    """The dataset's rows as stored, [n, bytes] of uint8. Read with the file's own
    type: h5py's default conversion of fixed-length strings would zero the bytes
    after the first NUL, hiding damage there."""
    import h5py

    if not col.shape or col.shape[0] != n:
        raise ValueError(f"dataset '{col.name}' does not have one row per case")
    arr = np.empty(col.shape, dtype=col.dtype)
    if arr.size:
        col.id.read(h5py.h5s.ALL, h5py.h5s.ALL, arr, mtype=col.id.get_type())
    if arr.dtype.kind in "iuf":
        arr = arr.astype(arr.dtype.newbyteorder("<"), copy=False)
    return np.ascontiguousarray(arr).reshape(n, -1).view(np.uint8).reshape(n, -1)


def corrupt_rows(h5, n_cases: int, status: np.ndarray, text, committed_codes: tuple[int, ...]) -> list[int]:
    """Committed (done or failed) cases whose row no longer matches its checksum, and
    uncommitted ones that carry one (their status was damaged). [] for an archive
    without checksums or with a covered column missing or not a dataset (the reader
    says which)."""
    import h5py

    def is_dataset(name: str) -> bool:  # a group in a dataset's place is damage, not data
        return name in h5 and isinstance(h5.get(name), h5py.Dataset)

    if not is_dataset(ROW_CHECKSUM):
        return []
    ds = h5[ROW_CHECKSUM]
    columns = [c for c in text(ds.attrs["columns"]).split("\n") if c] if "columns" in ds.attrs else []
    if not all(is_dataset(name) for name in columns):
        return []
    state = np.full(n_cases, _FNV_OFFSET, dtype=np.uint64)
    _fnv1a_rows(state, np.arange(n_cases, dtype="<i8").view(np.uint8).reshape(n_cases, 8))
    for name in columns:
        _fnv1a_rows(state, _stored_bytes(h5[name], n_cases))
    stored = np.asarray(ds[()], dtype=np.uint64)
    if stored.shape != (n_cases,):
        raise ValueError(f"dataset '{ROW_CHECKSUM}' does not have one row per case")
    committed = np.isin(status, committed_codes)
    bad = np.where(committed, state != stored, stored != 0)
    return [int(c) for c in np.nonzero(bad)[0]]
