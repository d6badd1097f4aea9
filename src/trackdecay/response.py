"""Receptance and rail displacement of a :class:`Track`, and the results they return.

:func:`receptance` returns a :class:`Receptance`, :func:`displacement` a :class:`WaveField`,
both with a :class:`SolverInfo` saying how they were computed (layer 2: results live beside
the functions that make them). The functions compose the layer-1 solvers with the layer-2
track objects; they hold no physics.

Positions along the rail are distances from a support [m]. Every :class:`Track` is periodic,
so a position is reduced modulo the period before solving (exactly: ``fmod``), and a
position is accepted within :data:`~trackdecay.positions.POSITION_LIMIT` of the origin, where
a double still places it to 1e-10 m (beyond, the period's own rounding error,
``2^-53 |x| / P`` periods, moves it by more).

The exact periodic solution of a track on a frequency grid does not depend on the force
position: :func:`solve_track` solves it once (and keeps the last few solutions), and
:class:`TrackSolution` answers receptances and fields for any force position from it.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import periodic, truncated
from trackdecay.model import Track
from trackdecay.positions import BAY_FRACTION, NAMED_POSITIONS, POSITION_LIMIT, NamedPosition

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes

#: A force or response position: a name, or a distance from a support [m].
Position = NamedPosition | float
Method = Literal["truncated", "periodic"] | None
#: How the named positions read in a legend and in a sentence.
_POSITION_TEXT = dict(
    zip(
        NAMED_POSITIONS,
        (("mid-span", "at mid-span"), ("above sleeper", "above a sleeper")),
        strict=True,
    )
)


def position_text(label: str, sentence: bool = False) -> str:
    """How a position reads in a legend or caption.

    Parameters
    ----------
    label : str
        A named position or a :func:`position_label`.
    sentence : bool
        The words after "force" in a sentence ("force at mid-span", "force above a sleeper")
        instead of a legend entry ("mid-span", "above sleeper", "0.15 m from a support").

    Returns
    -------
    str
    """
    if label in _POSITION_TEXT:
        return _POSITION_TEXT[label][int(sentence)]
    if label.endswith(" m"):
        return f"{'at ' if sentence else ''}{label} from a support"
    return label


#: Default target relative error of the truncated receptance.
DEFAULT_TOLERANCE = 0.01
#: First number of supports tried when N is chosen from the tolerance.
INITIAL_SUPPORTS = 41
#: Largest number of supports the automatic choice will use.
MAX_SUPPORTS = 401
#: Number of solved tracks :func:`solve_track` keeps.
SOLUTION_CACHE_SIZE = 16


@dataclass(frozen=True)
class SolverInfo:
    """How a response was computed."""

    method: str
    """``"truncated"`` (Green's function, model.md §5) or ``"periodic"`` (Floquet)."""
    n_supports: int | None = None
    """Truncated method: largest number of supports used (``None`` for periodic)."""
    tolerance: float | None = None
    """Truncated method: target relative truncation error of the receptance [-]."""
    error_estimate: float | None = None
    """Truncated method: largest relative error of the point receptance against the exact
    periodic solution, over frequency [-]."""
    n_supports_chosen: bool = False
    """Truncated method: ``True`` when N was chosen from the tolerance, not given."""

    def describe(self) -> str:
        """One line for reports and CSV headers."""
        if self.method != "truncated":
            return f"{self.method} (exact infinite periodic track)"
        how = "chosen from tolerance" if self.n_supports_chosen else "fixed"
        return (
            f"truncated, N = {self.n_supports} supports ({how}), tolerance {self.tolerance:g},"
            f" truncation error <= {self.error_estimate:.2g}"
        )


@dataclass(frozen=True)
class Receptance:
    """Point (or transfer) receptance of the rail.

    Attributes
    ----------
    frequency : ndarray of float, shape (n_freq,)
        Frequency [Hz].
    values : ndarray of complex, shape (n_freq,)
        Receptance ``w(x_R) / F`` [m/N].
    position : float
        Force (and response) position from a support [m].
    position_label : str
        ``"midspan"``, ``"above_sleeper"`` or the position in m.
    solver : SolverInfo
    label : str
        Legend text for plots.
    """

    frequency: NDArray[np.float64]
    values: NDArray[np.complex128]
    position: float
    position_label: str
    solver: SolverInfo
    label: str = ""

    def __post_init__(self) -> None:
        if self.values.shape != self.frequency.shape or self.frequency.ndim != 1:
            raise ValueError(
                "Receptance.values must have the shape (n_freq,) of frequency, "
                f"got {self.values.shape} and {self.frequency.shape}"
            )

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|alpha|`` [m/N], shape (n_freq,)."""
        return np.abs(self.values)

    @property
    def phase(self) -> NDArray[np.float64]:
        """Phase [rad], shape (n_freq,)."""
        return np.angle(self.values)

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Magnitude on log axes; returns the axes."""
        from trackdecay import plotting

        return plotting.plot_receptance(self, ax=ax, **kwargs)

    def to_xarray(self) -> xr.Dataset:
        """The receptance as a Dataset: complex ``receptance`` [m/N] over ``frequency``
        [Hz]; the position and the solver as attributes."""
        import xarray as xr

        return xr.Dataset(
            {"receptance": ("frequency", self.values, {"units": "m/N", "long_name": "w/F"})},
            coords={"frequency": ("frequency", self.frequency, {"units": "Hz"})},
            attrs={
                "position_m": float(self.position),
                "position": self.position_label,
                "solver": self.solver.describe(),
                "label": self.label,
            },
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per frequency: index ``frequency_hz``; columns ``real``, ``imag`` [m/N]
        (the CSV of ``trackdecay receptance``), ``magnitude`` [m/N], ``phase_deg``."""
        import pandas as pd

        return pd.DataFrame(
            {
                "real": self.values.real,
                "imag": self.values.imag,
                "magnitude": self.magnitude,
                "phase_deg": np.degrees(self.phase),
            },
            index=pd.Index(self.frequency, name="frequency_hz"),
        )


@dataclass(frozen=True)
class WaveField:
    """Rail displacement along the rail for a unit force.

    Attributes
    ----------
    frequency : ndarray of float, shape (n_freq,)
        Frequency [Hz].
    x : ndarray of float, shape (n_x,)
        Positions along the rail from a support [m].
    values : ndarray of complex, shape (n_freq, n_x)
        ``w(x) / F`` [m/N].
    force_position : float
        Where the force acts [m].
    solver : SolverInfo
    """

    frequency: NDArray[np.float64]
    x: NDArray[np.float64]
    values: NDArray[np.complex128]
    force_position: float
    solver: SolverInfo

    def __post_init__(self) -> None:
        if self.values.shape != (self.frequency.size, self.x.size):
            raise ValueError(
                f"WaveField.values must have shape (n_freq, n_x) = "
                f"{(self.frequency.size, self.x.size)}, got {self.values.shape}"
            )

    def snapshots(self, index: int = 0, n: int = 7) -> NDArray[np.float64]:
        """``Re(w(x) exp(i omega t))`` at ``t = j T / 12``, ``j = 0 .. n-1`` (model.md §8).

        Returns
        -------
        ndarray of float, shape (n, n_x) [m/N]
        """
        phase = np.exp(1j * 2 * np.pi * np.arange(n) / 12)
        return np.real(self.values[index][None, :] * phase[:, None])

    def plot(self, ax: Axes | None = None, index: int = 0, **kwargs: Any) -> Axes:
        """Snapshots ``t = 0 .. 6T/12`` of the field at ``frequency[index]``."""
        from trackdecay import plotting

        return plotting.plot_wave_field(self, ax=ax, index=index, **kwargs)

    def to_xarray(self) -> xr.Dataset:
        """The field as a Dataset: complex ``displacement`` [m/N] over ``frequency`` [Hz]
        and ``x`` [m]; the force position and the solver as attributes."""
        import xarray as xr

        return xr.Dataset(
            {
                "displacement": (
                    ("frequency", "x"),
                    self.values,
                    {"units": "m/N", "long_name": "w(x)/F"},
                )
            },
            coords={
                "frequency": ("frequency", self.frequency, {"units": "Hz"}),
                "x": ("x", self.x, {"units": "m", "long_name": "position from a support"}),
            },
            attrs={
                "force_position_m": float(self.force_position),
                "solver": self.solver.describe(),
            },
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per frequency and position: index ``(frequency_hz, x_m)``; columns
        ``real``, ``imag`` [m/N]."""
        import pandas as pd

        index = pd.MultiIndex.from_product([self.frequency, self.x], names=["frequency_hz", "x_m"])
        return pd.DataFrame(
            {"real": self.values.real.ravel(), "imag": self.values.imag.ravel()}, index=index
        )


class TruncationWarning(UserWarning):
    """The truncated model's supported zone is too short for the requested tolerance."""


def check_distance(name: str, value: float) -> float:
    """``value`` [m] if finite and within :data:`~trackdecay.positions.POSITION_LIMIT`, else
    ``ValueError``."""
    if not math.isfinite(value) or abs(value) > POSITION_LIMIT:
        raise ValueError(
            f"{name} must be a finite distance in m within +-{POSITION_LIMIT:g} m of a support "
            f"(a double no longer resolves a position modulo the period beyond), got {value!r}"
        )
    return value


def resolve_position(track: Track, position: Position) -> tuple[float, str]:
    """Position along the rail [m] from a support, and its label.

    Raises ``ValueError`` for an unknown name or a distance that is not finite or lies beyond
    :data:`~trackdecay.positions.POSITION_LIMIT`.
    """
    named = ", ".join(map(repr, NAMED_POSITIONS))
    if isinstance(position, str):
        if position in BAY_FRACTION:
            return BAY_FRACTION[position] * track.sleeper_bay, position
        raise ValueError(f"position must be {named} or a distance in m, got {position!r}")
    try:
        x = float(position)
    except (TypeError, ValueError):
        raise ValueError(f"position must be {named} or a distance in m, got {position!r}") from None
    return check_distance("position", x), f"{x:g} m"


def reduced_position(track: Track, x: float) -> float:
    """``x mod track.period`` in ``[0, period)`` [m] (exact): the same point of the layout."""
    return float(periodic.reduce_position(x, track.period))


def as_frequency(frequency: ArrayLike) -> NDArray[np.float64]:
    """Validated 1-D frequency array [Hz]: finite and > 0."""
    f = np.atleast_1d(np.asarray(frequency, dtype=np.float64))
    if f.ndim != 1 or f.size == 0:
        raise ValueError(f"frequency must be a non-empty 1-D array [Hz], got shape {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        bad = f[~np.isfinite(f) | (f <= 0)][0]
        raise ValueError(f"frequency must be finite and > 0 Hz, got {float(bad):g}")
    return f


def resolve_method(track: Track, method: Method) -> str:
    """The solver used for ``method`` (``None``: the default for this track)."""
    if method is None:
        # every Track is periodic (supports every bay, dampers repeating every period)
        return "periodic"
    if method not in ("truncated", "periodic"):
        raise ValueError(f"method must be 'truncated', 'periodic' or None, got {method!r}")
    return method


@dataclass(frozen=True)
class _Truncated:
    response: NDArray[np.complex128]
    info: SolverInfo


def truncation_error(
    track: Track, omega: NDArray[np.float64], force_position: float, point: NDArray[np.complex128]
) -> NDArray[np.float64]:
    """Relative truncation error of a truncated point receptance, per frequency [-].

    ``|alpha_N / alpha - 1|`` against the exact infinite-track receptance ``alpha`` of the
    periodic solver (every :class:`Track` is periodic). An a-priori estimate from the wave
    amplitude at the ends of the supported zone was tried first and rejected: near the
    pinned-pinned resonance the resonance amplifies the end reflections and that estimate was
    ten times too optimistic (``benchmarks/truncation_calibration.py``).

    Parameters
    ----------
    omega : ndarray, shape (n_freq,)
        Angular frequency [rad/s].
    point : ndarray of complex, shape (n_freq,)
        Truncated point receptance at ``force_position`` [m/N].

    Returns
    -------
    ndarray of float, shape (n_freq,)
    """
    exact = _solve_floquet(track, omega)
    return np.asarray(
        np.abs(point / periodic.receptance(exact, force_position) - 1), dtype=np.float64
    )


def _next_supports(n: int) -> int:
    """Next N of the automatic choice: about 1.5 times longer, odd."""
    return 2 * ((3 * n) // 4) + 1


def _truncated(
    track: Track,
    omega: NDArray[np.float64],
    force_position: float,
    response_positions: NDArray[np.float64],
    n_supports: int | None,
    tolerance: float,
) -> _Truncated:
    """Truncated solve, choosing N per frequency from the tolerance when not given."""
    probe = np.concatenate([[force_position], response_positions])

    def run(idx: NDArray[np.intp], n: int) -> tuple[NDArray[np.complex128], NDArray[np.float64]]:
        pos, stiff, _ = track.truncated_attachments(omega[idx], n, force_position)
        sol = truncated.solve(track.rail.properties, omega[idx], pos, stiff, force_position, probe)
        err = truncation_error(track, omega[idx], force_position, sol.response[:, 0])
        return sol.response[:, 1:], err

    if n_supports is not None:
        if (
            isinstance(n_supports, bool)
            or not isinstance(n_supports, (int, np.integer))
            or n_supports < 2
        ):
            raise ValueError(f"n_supports must be an integer >= 2, got {n_supports!r}")
        response, err = run(np.arange(omega.size), int(n_supports))
        worst = float(np.max(err))
        if worst > tolerance:
            bad = int(np.argmax(err))
            warnings.warn(
                f"n_supports={n_supports} is too short for tolerance {tolerance:g}: truncation "
                f"error {worst:.2g} at {omega[bad] / (2 * np.pi):.1f} Hz",
                TruncationWarning,
                stacklevel=4,
            )
        return _Truncated(
            response, SolverInfo("truncated", int(n_supports), tolerance, worst, False)
        )

    response = np.empty((omega.size, response_positions.size), dtype=np.complex128)
    error = np.full(omega.size, np.inf)
    todo = np.arange(omega.size)
    n = INITIAL_SUPPORTS
    used = n
    while todo.size:
        part, err = run(todo, n)
        response[todo] = part
        error[todo] = err
        used = n
        left = err > tolerance
        if not left.any():
            break
        if n >= MAX_SUPPORTS:
            bad = todo[left][int(np.argmax(err[left]))]
            warnings.warn(
                f"n_supports reached its cap {MAX_SUPPORTS} before tolerance {tolerance:g}: "
                f"truncation error {error[bad]:.2g} at {omega[bad] / (2 * np.pi):.1f} Hz",
                TruncationWarning,
                stacklevel=4,
            )
            break
        n = min(MAX_SUPPORTS, _next_supports(n))
        todo = todo[left]
    return _Truncated(response, SolverInfo("truncated", used, tolerance, float(error.max()), True))


def _check_tolerance(tolerance: float) -> float:
    tol = float(tolerance)
    if not math.isfinite(tol) or not 0 < tol < 1:
        raise ValueError(f"tolerance must be in (0, 1), got {tolerance!r}")
    return tol


def receptance(
    track: Track,
    frequency: ArrayLike,
    position: Position = "midspan",
    method: Method = None,
    n_supports: int | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> Receptance:
    """Point receptance ``w(x_F) / F`` of the track (model.md §6).

    Parameters
    ----------
    track : Track
    frequency : array_like, shape (n_freq,)
        Frequencies [Hz], > 0.
    position : "midspan", "above_sleeper" or float
        Force and response position; a float is the distance from a support [m].
    method : "truncated", "periodic" or None
        Solver; ``None`` picks the default for the track.
    n_supports : int, optional
        Truncated method: number of supports. ``None`` chooses it per frequency so that the
        truncation error (against the exact periodic solution) is below ``tolerance``, trying
        N = 41, 61, 91, ... up to ``MAX_SUPPORTS``; a fixed N too short for the
        tolerance gives a :class:`TruncationWarning`.
    tolerance : float
        Target relative error of the truncated receptance [-].

    Returns
    -------
    Receptance
        ``values`` shape (n_freq,) [m/N].
    """
    x, label = resolve_position(track, position)
    field = displacement(
        track,
        frequency,
        [x],
        force_position=position,
        method=method,
        n_supports=n_supports,
        tolerance=tolerance,
    )
    return Receptance(
        frequency=field.frequency,
        values=field.values[:, 0],
        position=x,
        position_label=label,
        solver=field.solver,
        label=track.name,
    )


def displacement(
    track: Track,
    frequency: ArrayLike,
    x: ArrayLike,
    force_position: Position = "midspan",
    method: Method = None,
    n_supports: int | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> WaveField:
    """Rail displacement ``w(x) / F`` at many points for a force anywhere.

    Parameters
    ----------
    track : Track
    frequency : array_like, shape (n_freq,)
        Frequencies [Hz].
    x : array_like, shape (n_x,)
        Positions along the rail, measured from a support [m].
    force_position : "midspan", "above_sleeper" or float
        Where the unit force acts.
    method, n_supports, tolerance
        As for :func:`receptance`; the tolerance applies to the point receptance.

    Returns
    -------
    WaveField
        ``values`` shape (n_freq, n_x) [m/N].
    """
    f = as_frequency(frequency)
    xs = np.atleast_1d(np.asarray(x, dtype=np.float64))
    if xs.ndim != 1 or not np.all(np.isfinite(xs)):
        raise ValueError("x must be a 1-D array of finite positions [m]")
    if xs.size and np.max(np.abs(xs)) > POSITION_LIMIT:
        check_distance("x", float(xs[np.argmax(np.abs(xs))]))
    x_force, _ = resolve_position(track, force_position)
    tol = _check_tolerance(tolerance)
    solver = resolve_method(track, method)
    # the same point of the layout near the origin; response points keep their distance
    local = reduced_position(track, x_force)
    offsets = xs - x_force
    if solver == "truncated":
        omega = 2 * np.pi * f
        result = _truncated(track, omega, local, local + offsets, n_supports, tol)
        return WaveField(f, xs, result.response, x_force, result.info)
    return solve_track(track, f).displacement(xs, force_position)


@dataclass(frozen=True)
class TrackSolution:
    """The exact periodic solution of a track on a frequency grid (:func:`solve_track`).

    Answers point receptances and rail fields for any force position without solving again
    (the Floquet waves do not depend on the force).
    """

    track: Track
    frequency: NDArray[np.float64]
    """Frequencies [Hz], shape (n_freq,)."""
    floquet: periodic.FloquetSolution

    def point_response(self, force_position: Position) -> periodic.PointResponse:
        """The layer-1 response to a unit force at ``force_position``."""
        x_force, _ = resolve_position(self.track, force_position)
        return periodic.point_response(self.floquet, reduced_position(self.track, x_force))

    def receptance(self, position: Position = "midspan") -> Receptance:
        """Point receptance ``w(x_F) / F`` at ``position`` (model.md §6); ``values`` (n_freq,)."""
        x, label = resolve_position(self.track, position)
        return Receptance(
            frequency=self.frequency,
            values=self.point_response(position).receptance,
            position=x,
            position_label=label,
            solver=SolverInfo("periodic"),
            label=self.track.name,
        )

    def displacement(self, x: ArrayLike, force_position: Position = "midspan") -> WaveField:
        """Rail displacement ``w(x) / F`` [m/N] at positions ``x`` from a support [m], shape
        (n_freq, n_x)."""
        xs = np.atleast_1d(np.asarray(x, dtype=np.float64))
        x_force, _ = resolve_position(self.track, force_position)
        response = self.point_response(force_position)
        offsets = xs - x_force
        if xs.size and np.all(offsets == 0):
            values = np.repeat(response.receptance[:, None], xs.size, axis=1)
        else:
            values = periodic.field(response, offsets)
        return WaveField(self.frequency, xs, values, x_force, SolverInfo("periodic"))


def _solve_floquet(track: Track, omega: NDArray[np.float64]) -> periodic.FloquetSolution:
    positions, stiffness = track.cell_attachments(omega)
    return periodic.solve_floquet(track.rail.properties, omega, positions, stiffness, track.period)


@functools.lru_cache(maxsize=SOLUTION_CACHE_SIZE)
def _cached_solution(track: Track, frequency: bytes) -> TrackSolution:
    f = np.frombuffer(frequency, dtype=np.float64).copy()
    f.flags.writeable = False
    return TrackSolution(track, f, _solve_floquet(track, 2 * np.pi * f))


def solve_track(track: Track, frequency: ArrayLike) -> TrackSolution:
    """The exact periodic solution of ``track`` at ``frequency`` [Hz] (periodic.md).

    The last :data:`SOLUTION_CACHE_SIZE` solutions are kept (tracks compare by value): a
    study that asks for several positions, or the receptance and then the field, of one
    track on one grid solves it once.

    Returns
    -------
    TrackSolution
    """
    f = as_frequency(frequency)
    return _cached_solution(track, np.ascontiguousarray(f).tobytes())


def clear_solution_cache() -> None:
    """Forget the solutions kept by :func:`solve_track`."""
    _cached_solution.cache_clear()
