"""HDF5 structure fuzzer (issue 18, "attribute and dataset shapes checked before they
are read"): a real archive's structure is mutated, not its bytes - attributes
stored as arrays or with another type, datasets of the wrong shape or type,
datasets or groups missing or replaced by groups - one to three mutations an
input, drawn from a seeded generator. Each input goes through `vibrobed status`,
`verify`, `rerun --case 99999` and `resume` (these must validate it read-only
first) and the Python reader. Oracle: no crash, no hang; a refusal is exit 2 with
one line naming the file, and leaves the file's bytes and its directory as they
were; the reader raises ArchiveError or opens it.

    VIBROBED_H5FUZZ_INPUTS=400 VIBROBED_H5FUZZ_SEED=7 VIBROBED=build/src/app/vibrobed \\
        /usr/bin/python3 -m pytest -q tests/reliability/test_h5_structure_fuzz.py

runs more inputs (the default suite runs 16)."""

import os
import random
import shutil
import warnings

import h5py
import numpy as np
import pytest

import reliability_helpers as rh
import vibrobed.archive as va

INPUTS = int(os.environ.get("VIBROBED_H5FUZZ_INPUTS", "16"))
SEED = int(os.environ.get("VIBROBED_H5FUZZ_SEED", "20261218"))
ACCEPTED = {rh.EXIT_DONE, rh.EXIT_BAD_INPUT, rh.EXIT_SOME_FAILED, 5}  # 5: verify found corrupt rows


def _root_attribute(rng, f):
    name = rng.choice(sorted(f.attrs))
    value = f.attrs[name]
    kind = rng.choice(["array", "type", "delete", "huge", "negative", "empty"])
    del f.attrs[name]
    if kind == "array":
        f.attrs[name] = np.array([value] * rng.choice([0, 2, 5, 1000]))
    elif kind == "type":
        f.attrs[name] = rng.choice([np.float64(2.5), np.int64(3), b"text", np.array([1.0, 2.0])])
    elif kind == "huge":
        f.attrs[name] = np.int64(2**62) if rng.random() < 0.5 else b"x" * 100000
    elif kind == "negative":
        f.attrs[name] = np.int64(-rng.choice([1, 2**40]))
    elif kind == "empty":
        f.attrs[name] = h5py.Empty("f8")
    return f"root attribute {name}: {kind}"


def _datasets(f):
    names = []
    f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    return sorted(names)


def _dataset(rng, f):
    name = rng.choice(_datasets(f))
    ds = f[name]
    old = ds[()]
    attrs = dict(ds.attrs)
    kind = rng.choice(["delete", "group", "rows", "dims", "scalar", "float", "int", "string", "vlen", "attribute"])
    if kind == "attribute":
        if not attrs:
            kind = "delete"
        else:
            key = rng.choice(sorted(attrs))
            del ds.attrs[key]
            ds.attrs[key] = rng.choice([np.array([attrs[key]] * 3), np.float64(1.0), b""])
            return f"dataset {name}: attribute {key}"
    del f[name]
    if kind == "delete":
        return f"dataset {name}: deleted"
    if kind == "group":
        f.create_group(name)
        return f"dataset {name}: a group"
    arr = np.asarray(old)
    if kind == "rows":
        n = arr.shape[0] if arr.ndim else 1
        arr = np.resize(arr, (max(0, n + rng.choice([-n, -1, 1, 50])),) + arr.shape[1:])
    elif kind == "dims":
        arr = arr.reshape(arr.shape + (1,)) if rng.random() < 0.5 else arr.reshape(-1)[:1]
    elif kind == "scalar":
        arr = arr.reshape(-1)[0] if arr.size else np.float64(0)
    elif kind == "float":
        arr = np.zeros(arr.shape, dtype=np.float64)
    elif kind == "int":
        arr = np.zeros(arr.shape, dtype=rng.choice([np.int8, np.int64, np.uint64]))
    elif kind == "string":
        arr = np.full(arr.shape, b"abc", dtype="S3")
    if kind == "vlen":
        new = f.create_dataset(name, shape=arr.shape, dtype=h5py.string_dtype())
    else:
        new = f.create_dataset(name, data=arr)
    for k, v in attrs.items():
        new.attrs[k] = v
    return f"dataset {name}: {kind}"


def _group(rng, f):
    name = rng.choice(["cases", "grid", "attempts", "runs", "aggregates", "provenance"])
    if name in f:
        del f[name]
    return f"group {name}: deleted"


def mutate(path, rng):
    done = []
    with h5py.File(path, "r+") as f:
        for _ in range(rng.choice([1, 1, 2, 3])):
            mutation = rng.choices([_root_attribute, _dataset, _group], weights=[4, 6, 1])[0]
            done.append(mutation(rng, f))
    return done


def listing(directory):
    return sorted(p.name for p in directory.iterdir())


@pytest.mark.parametrize("index", range(INPUTS))
def test_structurally_damaged_archive_is_refused_cleanly(index, reference, tmp_path):
    rng = random.Random(SEED * 100003 + index)
    archive = tmp_path / "fuzzed.h5"
    shutil.copyfile(reference, archive)
    mutations = mutate(archive, rng)
    digest, before = rh.sha256(archive), listing(tmp_path)
    for args in (["status"], ["verify"], ["rerun", "--case", "99999"], ["resume"]):
        command = [args[0], archive, *args[1:]]
        # The MPI commands under mpirun: an MPI singleton that exits at once
        # sometimes dies in Open MPI's own progress thread after MPI_Finalize
        # (libevent calling an unloaded component; docs/RELIABILITY.md).
        ranks = 1 if args[0] in ("rerun", "resume") else None
        r = rh.vibrobed(*command, cwd=tmp_path, ranks=ranks, timeout=120)
        assert r.code in ACCEPTED, (mutations, r)
        for marker in ("terminate called", "Segmentation", "MPI_ABORT", "HDF5-DIAG", "filesystem_error"):
            assert marker not in r.err, (mutations, r)
        if r.code == rh.EXIT_BAD_INPUT:
            lines = r.vibrobed_lines()
            assert len(lines) == 1 and str(archive) in lines[0], (mutations, r)
            if args[0] in ("rerun", "resume"):
                assert rh.sha256(archive) == digest and listing(tmp_path) == before, (mutations, r)
        if args[0] == "resume" and r.code == rh.EXIT_DONE:  # accepted: it may have written; rebaseline
            digest, before = rh.sha256(archive), listing(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            with va.open_archive(str(archive)) as a:
                a.read("cases/status")
        except va.ArchiveError:
            pass
