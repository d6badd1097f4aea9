"""Memory and time of a computation, estimated before it starts (layer 3).

The one memory limit every command and study obeys is :func:`memory_limit`: the value of
the environment variable ``TRACKDECAY_MEMORY_LIMIT`` (``"8 GiB"``, ``"500 MB"`` or bytes),
else half the machine's memory. A computation whose estimate exceeds it is refused before it
starts with one line naming the setting, the estimate and the limit
(:func:`check_memory`); work that splits along the frequency axis is computed in pieces
that fit (:func:`frequency_chunks`), so that only its result must fit.

The estimates are upper bounds from the arrays the solvers hold (measured with
``tracemalloc`` on the reference track, then doubled):

- a rail field ``(n_freq, n_points)``: 16 bytes per value for the result, and while it is
  computed :data:`PERIODIC_BYTES_PER_VALUE` (periodic solver) or 16 bytes per value and
  attachment (truncated solver) with :data:`BYTES_PER_FREQUENCY` for each frequency;
- the truncated solver's dense system: three ``(n, n)`` complex matrices per frequency
  (system, factors, Green's functions) for ``n`` attachments.

Times are rough (:data:`SECONDS_PER_CUBED_UNKNOWN` for a dense solve); they are for warnings
only, never for refusing.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator

from trackdecay.errors import UserError

__all__ = [
    "BYTES_PER_FREQUENCY",
    "MEMORY_LIMIT_VARIABLE",
    "PERIODIC_BYTES_PER_VALUE",
    "SECONDS_PER_CUBED_UNKNOWN",
    "check_memory",
    "field_bytes",
    "format_bytes",
    "format_seconds",
    "frequency_chunks",
    "memory_limit",
    "truncated_seconds",
    "truncated_system_bytes",
]

#: Environment variable that sets the memory limit.
MEMORY_LIMIT_VARIABLE = "TRACKDECAY_MEMORY_LIMIT"
#: Bytes of one complex value.
COMPLEX_BYTES = 16
#: Working memory of the periodic solver per (frequency, point) of a field [bytes].
PERIODIC_BYTES_PER_VALUE = 256
#: Working memory per frequency of either solver, besides the field [bytes].
BYTES_PER_FREQUENCY = 16 * 2**10
#: Dense-solve time per frequency and cubed number of unknowns [s] (LAPACK on one core).
SECONDS_PER_CUBED_UNKNOWN = 2e-10
#: Share of the limit one piece of chunked work may take.
CHUNK_SHARE = 0.25


def format_bytes(n: float) -> str:
    """``n`` bytes as ``"6.7 GiB"``."""
    for unit, size in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def format_seconds(seconds: float) -> str:
    """A duration as ``"35 min"``, ``"3.2 h"`` or ``"12 s"``."""
    if seconds >= 2 * 86400:
        return f"{seconds / 86400:.2g} days"
    if seconds >= 2 * 3600:
        return f"{seconds / 3600:.2g} h"
    if seconds >= 120:
        return f"{seconds / 60:.0f} min"
    return f"{seconds:.0f} s"


def _physical_memory() -> int:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # not POSIX: assume a modest machine
        return 8 * 2**30


def memory_limit() -> int:
    """The memory a computation may use [bytes]: ``TRACKDECAY_MEMORY_LIMIT``, else half the
    physical memory.

    Raises
    ------
    UserError
        When the variable is set but is not an amount of memory.
    """
    text = os.environ.get(MEMORY_LIMIT_VARIABLE, "").strip()
    if not text:
        return _physical_memory() // 2
    try:
        value = float(text)
    except ValueError:
        from trackdecay.units import registry

        try:
            value = float(registry().Quantity(text).to("byte").magnitude)
        except Exception:
            raise UserError(
                f"{MEMORY_LIMIT_VARIABLE}={text!r} is not an amount of memory; give e.g. "
                "'8 GiB', '500 MB' or a number of bytes"
            ) from None
    if not math.isfinite(value) or value <= 0:
        raise UserError(f"{MEMORY_LIMIT_VARIABLE}={text!r} must be a positive amount of memory")
    return int(value)


def field_bytes(
    n_freq: int, n_points: int, method: str = "periodic", n_attachments: int = 0
) -> tuple[int, int]:
    """Memory of a rail field ``(n_freq, n_points)``: the result and the working memory.

    Parameters
    ----------
    n_freq, n_points : int
    method : {"periodic", "truncated"}
    n_attachments : int
        Truncated solver: supports and dampers of the supported zone.

    Returns
    -------
    result : int
        Bytes of the complex result.
    work_per_frequency : int
        Bytes held per frequency while it is computed (a chunk of ``m`` frequencies holds
        ``m`` times this).
    """
    result = COMPLEX_BYTES * n_freq * n_points
    if method == "truncated":
        per_value = COMPLEX_BYTES * (n_attachments + 8)
        work = per_value * n_points + truncated_system_bytes(n_attachments)
    else:
        work = PERIODIC_BYTES_PER_VALUE * n_points
    return result, work + BYTES_PER_FREQUENCY


def truncated_system_bytes(n_attachments: int) -> int:
    """Bytes of the truncated solver's dense system for one frequency (3 ``(n, n)``
    complex matrices)."""
    return 3 * COMPLEX_BYTES * n_attachments * n_attachments


def truncated_seconds(n_freq: int, n_attachments: int) -> float:
    """Rough time of ``n_freq`` dense solves with ``n_attachments`` unknowns [s]."""
    return n_freq * SECONDS_PER_CUBED_UNKNOWN * float(n_attachments) ** 3


def check_memory(estimate: float, setting: str, what: str, hint: str = "") -> None:
    """Refuse a computation whose memory ``estimate`` [bytes] exceeds :func:`memory_limit`.

    Parameters
    ----------
    estimate : float
        Bytes the computation needs.
    setting : str
        The setting(s) responsible, as the user wrote them (``"--n-supports 100000"``).
    what : str
        What needs the memory (``"the dense system of 100000 supports"``).
    hint : str
        What to change, appended to the message.

    Raises
    ------
    UserError
        One line: the setting, the estimate, the limit and how to change it.
    """
    limit = memory_limit()
    if estimate <= limit:
        return
    tail = f"; {hint}" if hint else ""
    raise UserError(
        f"{setting} needs about {format_bytes(estimate)} of memory for {what}, more than the "
        f"limit of {format_bytes(limit)} (set {MEMORY_LIMIT_VARIABLE} to change it){tail}"
    )


def frequency_chunks(
    n_freq: int,
    result_bytes: int,
    work_per_frequency: int,
    setting: str,
    what: str,
    hint: str = "",
) -> Iterator[slice]:
    """Pieces of a frequency axis whose working memory fits beside the whole result.

    Checks first (:func:`check_memory`) that the result and one frequency's working memory
    fit the limit; the pieces then take at most :data:`CHUNK_SHARE` of the limit each.

    Yields
    ------
    slice
        Consecutive pieces of ``range(n_freq)``.
    """
    check_memory(result_bytes + work_per_frequency, setting, what, hint)
    limit = memory_limit()
    room = min(limit * CHUNK_SHARE, limit - result_bytes)
    per = max(1, int(room // max(work_per_frequency, 1)))
    for start in range(0, n_freq, per):
        yield slice(start, min(start + per, n_freq))
