"""Every file the package reads or writes, in one place (layer 3, below the command line).

- :mod:`trackdecay.io.atomic`: files that appear whole or not at all, one command's outputs
  together or not at all, and the checks of output targets before computing.
- :mod:`trackdecay.io.datasets`: Datasets as NetCDF (complex values split into ``_real`` /
  ``_imag``; :func:`read_study` reads a study back with them joined), tidy CSV and JSON.
- :mod:`trackdecay.io.measurements`: measured transfer functions and spectra (CSV).
"""

from __future__ import annotations

from trackdecay.io.atomic import (
    FileGroup,
    atomic_files,
    atomic_open,
    atomic_write,
    check_output_file,
    check_output_folder,
    publish,
    save_figure,
)
from trackdecay.io.datasets import (
    FORMATS,
    join_complex,
    load_dataset,
    read_study,
    save_dataset,
    split_complex,
    tidy_tables,
    write_columns,
    write_dataset,
)
from trackdecay.io.measurements import Measurement, read_measurement, read_rail_spectrum

__all__ = [
    "FORMATS",
    "FileGroup",
    "Measurement",
    "atomic_files",
    "atomic_open",
    "atomic_write",
    "check_output_file",
    "check_output_folder",
    "join_complex",
    "load_dataset",
    "publish",
    "read_measurement",
    "read_rail_spectrum",
    "read_study",
    "save_dataset",
    "save_figure",
    "split_complex",
    "tidy_tables",
    "write_columns",
    "write_dataset",
]
