"""vibrobed: read, tabulate and plot the archives of the vibrobed campaign runner.

    import vibrobed
    with vibrobed.open("quick.h5") as a:
        df = a.to_pandas()      # the cases, a column per axis key and per /cases column
        ds = a.to_xarray()      # dims: the campaign's axis keys and "replica"
        grid = a.grid_frame()   # the grid points and their aggregates

Figures: vibrobed.figures (delta_z, flow, series, snapshot), the HTML report:
vibrobed.report; console scripts vibrobed-report and vibrobed-plot. Studies
of the code itself (accuracy, scheduler model): vibrobed.studies.
"""

try:
    from .archive import Archive, ArchiveError, Geometry, open_archive
except ModuleNotFoundError as _e:  # this interpreter lacks a dependency: say which, and where to get it
    if _e.name not in ("numpy", "h5py"):
        raise
    import sys as _sys

    raise ModuleNotFoundError(f"vibrobed needs {_e.name}, which {_sys.executable} does not have: use Debian's "
                              f"/usr/bin/python3 (apt install python3-{_e.name}; tools/install_deps.sh) or "
                              f"pip install {_e.name} for this interpreter", name=_e.name) from None

__version__ = "0.1.0"  # the C++ project's version (CMakeLists.txt)

open = open_archive  # noqa: A001 (vibrobed.open(path), like xarray.open_dataset)

# Status codes are the archive's own (Archive.status_names, status_code("done")),
# read from the file: no table of them here.
__all__ = ["Archive", "ArchiveError", "Geometry", "open", "open_archive", "__version__"]
