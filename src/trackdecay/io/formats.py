"""The file formats of results (constants only: the command line reads them to build its
options without importing numpy)."""

#: Formats of :func:`trackdecay.io.write_dataset`.
FORMATS = ("csv", "json", "netcdf")
