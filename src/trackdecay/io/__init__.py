"""Every file the package reads or writes, in one place (layer 3, below the command line).

- :mod:`trackdecay.io.atomic`: files that appear whole or not at all, one command's outputs
  together or not at all, and the checks of output targets before computing.
- :mod:`trackdecay.io.datasets`: Datasets as NetCDF (complex values split into ``_real`` /
  ``_imag``; :func:`read_study` reads a study back with them joined), tidy CSV and JSON.
- :mod:`trackdecay.io.measurements`: measured transfer functions and spectra (CSV).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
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
        write_csv,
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
    "write_csv",
    "write_dataset",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "FORMATS": "trackdecay.io.formats",
    "FileGroup": "trackdecay.io.atomic",
    "Measurement": "trackdecay.io.measurements",
    "atomic_files": "trackdecay.io.atomic",
    "atomic_open": "trackdecay.io.atomic",
    "atomic_write": "trackdecay.io.atomic",
    "check_output_file": "trackdecay.io.atomic",
    "check_output_folder": "trackdecay.io.atomic",
    "join_complex": "trackdecay.io.datasets",
    "load_dataset": "trackdecay.io.datasets",
    "publish": "trackdecay.io.atomic",
    "read_measurement": "trackdecay.io.measurements",
    "read_rail_spectrum": "trackdecay.io.measurements",
    "read_study": "trackdecay.io.datasets",
    "save_dataset": "trackdecay.io.datasets",
    "save_figure": "trackdecay.io.atomic",
    "split_complex": "trackdecay.io.datasets",
    "tidy_tables": "trackdecay.io.datasets",
    "write_columns": "trackdecay.io.datasets",
    "write_csv": "trackdecay.io.datasets",
    "write_dataset": "trackdecay.io.datasets",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
