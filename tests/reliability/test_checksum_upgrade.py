"""Archives from before the row checksums (schema version 2, main's archives of
this round) stay usable: verify says they have none, and extend, which writes a
schema-3 archive, gives the copied committed rows their checksums, so none is
reported as corrupt and the new rows are checked like any other."""

import shutil

import h5py
import numpy as np

import reliability_helpers as rh
import vibrobed.archive as va


def as_schema_2(path):
    """The archive as schema 2 wrote it: no cases/row_checksum."""
    with h5py.File(path, "r+") as f:
        del f["cases/row_checksum"]
        f.attrs.modify("schema_version", np.int64(2))


def test_schema_2_archive_is_unchecked_then_extended_with_checksums(reference, tmp_path):
    archive = tmp_path / "old.h5"
    shutil.copyfile(reference, archive)
    as_schema_2(archive)
    r = rh.vibrobed("verify", archive, cwd=tmp_path)
    assert r.code == rh.EXIT_BAD_INPUT and "has no row checksums" in r.err, r
    grown = rh.write_grid_campaign(tmp_path, "chaos", replicas=4)
    r = rh.vibrobed("extend", archive, grown, cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE, r
    with h5py.File(archive, "r") as f:
        assert int(f.attrs["schema_version"]) == va.SCHEMA_VERSION
        assert (f["cases/row_checksum"][()] != 0).all()  # every row committed, every row checksummed
    r = rh.vibrobed("verify", archive, cwd=tmp_path)
    assert r.code == rh.EXIT_DONE and "16 of 16 committed case rows match" in r.err, r
