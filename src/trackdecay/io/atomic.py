"""Files that appear whole or not at all: write to a temporary name, then rename (layer 3).

Every file the package writes goes through :func:`atomic_open` (text) or
:func:`atomic_write` (a writer that takes a path, e.g. NetCDF or a figure); the outputs of
one command go through one :func:`atomic_files` group, so that they appear together or not
at all (a figure that fails leaves no data file behind). A folder made by :mod:`tempfile`
is given the umask's permissions with :func:`publish` before it is renamed into place.

:func:`check_output_file` and :func:`check_output_folder` check a target before anything is
computed: its kind (a regular file, a folder: never a link, a device or a pipe, which a
rename would replace), the folders above it, and that the folder can be written in (by
creating and removing a file there, so permissions, read-only file systems and ACLs all
count). Each problem raises :class:`~trackdecay.errors.UserError` (exit status 2).
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO

from trackdecay.errors import UserError

__all__ = [
    "FileGroup",
    "atomic_files",
    "atomic_open",
    "atomic_write",
    "check_output_file",
    "check_output_folder",
    "publish",
    "save_figure",
]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def publish(path: str | os.PathLike[str]) -> None:
    """Give a file or folder made by ``tempfile`` the permissions of a plain ``open``/``mkdir``.

    ``tempfile`` makes files 0600 and folders 0700; the package's outputs get what the
    current umask gives (0644 / 0755 under the usual umask 022).

    Parameters
    ----------
    path : path
        File or folder to change.
    """
    target = Path(path)
    base = 0o777 if target.is_dir() else 0o666
    os.chmod(target, base & ~_umask())


# --------------------------------------------------------------------------------------------
# Checking targets before computing


def _lstat(path: Path) -> os.stat_result | None:
    try:
        return path.lstat()
    except FileNotFoundError:
        return None
    except NotADirectoryError:  # a file where a folder of the path should be
        return None


def _nearest_folder(path: Path, flag: str, name: str) -> Path:
    """The nearest existing folder above ``path``; a file in the way is an error."""
    parent = path.parent
    while _lstat(parent) is None and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise UserError(f"{flag} {name!r}: {str(parent)!r} is not a folder")
    return parent


def _probe(folder: Path, flag: str, name: str) -> None:
    """Create and remove a file in ``folder``: the only test of writability that counts
    permissions, ACLs and read-only file systems alike (also for root)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".trackdecay-probe.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise UserError(
            f"{flag} {name!r}: cannot write in {str(folder)!r}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(name: str | os.PathLike[str], flag: str = "-o", force: bool = False) -> Path:
    """Check an output file before computing.

    Refused: a symbolic link (also a dangling one), a folder, a device, pipe or socket (a
    rename would replace them by a regular file), an existing file without ``force``, a path
    through a file, a folder that cannot be written in.

    Parameters
    ----------
    name : path
        The target (not ``"-"``: standard output needs no check).
    flag : str
        The option that named it, for messages.
    force : bool
        An existing regular file may be replaced.

    Returns
    -------
    Path
    """
    path = Path(name)
    shown = str(name)
    info = _lstat(path)
    if info is not None:
        if stat.S_ISLNK(info.st_mode):
            what = "a symbolic link" + ("" if path.exists() else " to nothing")
            raise UserError(
                f"{flag} {shown!r} is {what}; give the path of a regular file (outputs replace "
                "their target, they do not write through links)"
            )
        if stat.S_ISDIR(info.st_mode):
            raise UserError(f"{flag} {shown!r} is a directory; give a file name")
        if not stat.S_ISREG(info.st_mode):
            raise UserError(
                f"{flag} {shown!r} is not a regular file (a device, pipe or socket); give a "
                "file name, or - for standard output"
            )
        if not force:
            raise UserError(f"{flag} {shown!r} exists; use --force to overwrite it")
    _probe(_nearest_folder(path, flag, shown), flag, shown)
    return path


def check_output_folder(name: str | os.PathLike[str], flag: str = "-o") -> Path:
    """Check an output folder before computing: it is a folder or does not exist yet, the
    path above it holds no file, and both it (if it exists) and the folder above it can be
    written in. Whether a non-empty folder may be used is the caller's rule.

    Returns
    -------
    Path
    """
    path = Path(name)
    shown = str(name)
    info = _lstat(path)
    if info is not None and not path.is_dir():
        raise UserError(f"{flag} {shown!r} exists and is not a folder")
    _probe(_nearest_folder(path, flag, shown), flag, shown)
    if info is not None:
        _probe(path, flag, shown)
    return path


# --------------------------------------------------------------------------------------------
# Writing


class FileGroup:
    """Files written together: each to a temporary name beside its target, all renamed into
    place by :meth:`~FileGroup.commit` once every one is complete, or all removed by
    :meth:`~FileGroup.discard`.

    Use it through :func:`atomic_files`.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []
        self._made: list[Path] = []

    def _stage(self, target: Path, suffix: str) -> Path:
        missing = []
        parent = target.parent
        while not parent.exists() and parent != parent.parent:
            missing.append(parent)
            parent = parent.parent
        target.parent.mkdir(parents=True, exist_ok=True)
        self._made += reversed(missing)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent)
        os.close(fd)
        self._staged.append((Path(tmp), target))
        return Path(tmp)

    @contextmanager
    def open(
        self, path: str | os.PathLike[str], mode: str = "w", encoding: str | None = "utf-8"
    ) -> Iterator[IO[str]]:
        """A temporary file for ``path`` (its folder is created when missing), opened with
        ``mode`` and ``encoding`` as for :func:`open` (newlines written as given)."""
        tmp = self._stage(Path(path), ".tmp")
        with open(
            tmp,
            mode,
            encoding=None if "b" in mode else encoding,
            newline=None if "b" in mode else "",
        ) as handle:
            yield handle

    def write(self, path: str | os.PathLike[str], writer: Callable[[Path], None]) -> None:
        """Call ``writer(tmp_path)`` for ``path``; the temporary file keeps the suffix of
        ``path`` (writers that pick a format from the suffix see the right one)."""
        target = Path(path)
        writer(self._stage(target, target.suffix))

    def commit(self) -> None:
        """Rename every temporary file over its target, in the order they were staged."""
        for tmp, _ in self._staged:
            publish(tmp)
        while self._staged:
            tmp, target = self._staged.pop(0)
            os.replace(tmp, target)
        self._made.clear()

    def discard(self) -> None:
        """Remove every temporary file not yet renamed, and the folders made for them."""
        for tmp, _ in self._staged:
            tmp.unlink(missing_ok=True)
        self._staged.clear()
        for folder in reversed(self._made):
            with suppress(OSError):
                folder.rmdir()
        self._made.clear()


@contextmanager
def atomic_files() -> Iterator[FileGroup]:
    """A :class:`FileGroup`: its files appear when the block ends normally, none of them on
    an exception (also Ctrl-C); the targets are left as they were.

    Example::

        with atomic_files() as files:
            write_dataset(ds, "out.csv", "csv", files)
            save_figure(fig, "out.png", files)
    """
    group = FileGroup()
    try:
        yield group
        group.commit()
    finally:
        group.discard()


@contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", encoding: str | None = "utf-8"
) -> Iterator[IO[str]]:
    """Open a temporary file beside ``path``; rename it over ``path`` on success only.

    Parameters
    ----------
    path : path
        The file to write; its folder is created when missing.
    mode, encoding : str
        As for :func:`open` (newlines are written as given).

    Yields
    ------
    file object
        The temporary file; on an exception (also Ctrl-C) it is removed and ``path`` is left
        as it was.
    """
    with atomic_files() as files, files.open(path, mode, encoding) as handle:
        yield handle


def atomic_write(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> None:
    """Call ``writer(tmp_path)`` and rename the result over ``path`` on success only.

    Parameters
    ----------
    path : path
        The file to write; the temporary file beside it keeps its suffix (writers that pick
        a format from the suffix see the right one).
    writer : callable
        Writes the whole file at the path it is given.
    """
    with atomic_files() as files:
        files.write(path, writer)


def save_figure(fig: object, path: str | os.PathLike[str], files: FileGroup | None = None) -> None:
    """Save a matplotlib figure atomically, in the format of the suffix, at 150 dpi.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path
        ``.png``, ``.svg`` or ``.pdf``.
    files : FileGroup, optional
        Write it as one of this group's files (it appears with the others).
    """
    target = Path(path)

    def write(tmp: Path) -> None:
        fig.savefig(tmp, format=target.suffix.lstrip(".") or "png", dpi=150)  # type: ignore[attr-defined]

    if files is None:
        atomic_write(target, write)
    else:
        files.write(target, write)
