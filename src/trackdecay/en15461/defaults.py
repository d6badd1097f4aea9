"""Defaults of the EN 15461 virtual measurement, without the model: the command line reads
them to build its options (constants only)."""

#: Default band range [Hz, nominal] (EN 15461: at least 100 Hz - 5 kHz).
DEFAULT_FMIN = 100.0
DEFAULT_FMAX = 5000.0
#: Default number of frequency lines per band in a virtual measurement.
DEFAULT_LINES_PER_BAND = 32
