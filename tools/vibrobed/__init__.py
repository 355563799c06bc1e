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

from .archive import (DONE, FAILED, PENDING, RUNNING, STATUS_NAMES, Archive, ArchiveError, Geometry,
                      open_archive)

__version__ = "0.1.0"  # the C++ project's version (CMakeLists.txt)

open = open_archive  # noqa: A001 (vibrobed.open(path), like xarray.open_dataset)

__all__ = ["Archive", "ArchiveError", "Geometry", "open", "open_archive", "STATUS_NAMES", "PENDING", "RUNNING",
           "DONE", "FAILED", "__version__"]
