"""EN 15461 decay-rate result and the ways to obtain it (layer 2).

The procedure itself is in :mod:`trackdecay.en15461.physics`; this module applies it.

- :func:`from_transfer_function`: narrow-band transfer functions measured at the EN 15461
  positions (mobility, receptance or accelerance).
- :func:`from_band_levels`: band magnitudes already averaged per one-third-octave band.
- :func:`virtual_measurement`: the same procedure applied to a model :class:`Track`.

Every path ends in :class:`EN15461Result`, which holds the decay rate per band, the floor
``DR_min``, the suitability and far-field flags of EN 15461, and the ISO 3095 limit.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import Bands, Base, bands_spanned, third_octave_bands
from trackdecay.decay_result import track_decay_rate
from trackdecay.en15461 import physics
from trackdecay.en15461.defaults import DEFAULT_FMAX, DEFAULT_FMIN, DEFAULT_LINES_PER_BAND
from trackdecay.model import Track
from trackdecay.noise import rail as rail_noise
from trackdecay.propagation import propagation
from trackdecay.response import MAX_SUPPORTS, Method, SolverInfo, TruncationWarning, displacement
from trackdecay.response import resolve_method as _resolve_method
from trackdecay.standards import DEFAULT_LIMITS, DIRECTIONS, DecayRateLimits, Direction

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes

#: Supports beyond the farthest EN 15461 position in the truncated model [bays].
SUPPORT_MARGIN_BAYS = 10


@dataclass(frozen=True)
class EN15461Result:
    """Track decay rate per one-third-octave band per EN 15461, with the ISO 3095 limit.

    A band flagged unsuitable (``DR < 2 DR_min`` or far-field drop < 10 dB) has a decay rate
    that is only an upper bound of the true one.

    Attributes
    ----------
    band : ndarray of float, shape (n_band,)
        Nominal mid-band frequencies [Hz].
    band_centre : ndarray of float, shape (n_band,)
        Exact mid-band frequencies [Hz].
    positions : ndarray of float, shape (n_pos,)
        Distances of the measurement positions from the response point [m].
    band_mean_square : ndarray of float, shape (n_band, n_pos)
        Band level ``<|A|^2>`` at each position, relative to the largest ``|A|^2`` of the
        data [-]: the decay rate depends on ratios only, and data in any unit (scaled by
        1e300 or 1e-300) stay within floating point.
    decay_rate : ndarray of float, shape (n_band,)
        EN 15461 decay rate [dB/m].
    far_field_drop : ndarray of float, shape (n_band,)
        Level drop from ``x_0`` to the farthest position [dB].
    direction : {"vertical", "lateral"}
    limits : DecayRateLimits
        The reference-track limits compared with (edition inside).
    sleeper_bay : float or None
        Sleeper bay of the track [m] (reported; the positions carry the geometry).
    label : str
        Legend text.
    source : str
        How the transfer functions were obtained (one line).
    solver : SolverInfo or None
        Virtual measurement: how the model was solved.
    extra : mapping of str to ndarray of float, shape (n_band,)
        Further per-band columns, e.g. ``tdr_paper_db_per_m`` or ``rail_noise_change_db``
        (see :func:`with_rail_noise_change`).
    notes : tuple of str
        Lines to show with the result (validity statements, single-number changes).
    rail_noise_change_a : float or None
        A-weighted single-number change of the rail-radiated sound [dB] from
        :func:`with_rail_noise_change`. Like ``rail_noise_change_db`` it holds only where the
        rail dominates the radiated noise (wheel and sleeper noise are not included).
    """

    band: NDArray[np.float64]
    band_centre: NDArray[np.float64]
    positions: NDArray[np.float64]
    band_mean_square: NDArray[np.float64]
    decay_rate: NDArray[np.float64]
    far_field_drop: NDArray[np.float64]
    direction: Direction = "vertical"
    limits: DecayRateLimits = DEFAULT_LIMITS
    sleeper_bay: float | None = None
    label: str = ""
    source: str = "measured"
    solver: SolverInfo | None = None
    extra: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    rail_noise_change_a: float | None = None

    def __post_init__(self) -> None:
        n = self.band.shape
        for name in ("band_centre", "decay_rate", "far_field_drop"):
            if getattr(self, name).shape != n:
                raise ValueError(f"EN15461Result.{name} must have shape {n} of band")
        if self.band_mean_square.shape != (self.band.size, self.positions.size):
            raise ValueError(
                "EN15461Result.band_mean_square must have shape (n_band, n_pos) = "
                f"{(self.band.size, self.positions.size)}, got {self.band_mean_square.shape}"
            )
        if self.direction not in DIRECTIONS:
            raise ValueError(
                f"EN15461Result.direction must be 'vertical' or 'lateral', got {self.direction!r}"
            )
        for key, value in self.extra.items():
            if np.shape(value) != n:
                raise ValueError(f"EN15461Result.extra[{key!r}] must have shape {n} of band")

    @property
    def floor(self) -> float:
        """``DR_min = 4.343 / x_max`` [dB/m]."""
        return physics.decay_rate_floor(self.positions)

    @property
    def above_floor(self) -> NDArray[np.bool_]:
        """``DR >= 2 DR_min``, shape (n_band,)."""
        return physics.above_floor(self.decay_rate, self.positions)

    @property
    def far_field_ok(self) -> NDArray[np.bool_]:
        """Far-field drop >= 10 dB, shape (n_band,)."""
        return physics.far_field_ok(self.far_field_drop)

    @property
    def suitable(self) -> NDArray[np.bool_]:
        """Both EN 15461 checks pass, shape (n_band,)."""
        return np.asarray(self.above_floor & self.far_field_ok)

    @property
    def limit(self) -> NDArray[np.float64]:
        """Minimum decay rate of the reference track [dB/m], NaN where none; (n_band,)."""
        return self.limits.limit(self.band, self.direction)

    @property
    def has_limit(self) -> NDArray[np.bool_]:
        """A limit is set for the band, shape (n_band,)."""
        return np.asarray(np.isfinite(self.limit))

    @property
    def meets_limit(self) -> NDArray[np.bool_]:
        """``DR >= limit`` (``False`` where no limit is set; see :attr:`has_limit`)."""
        lim = self.limit
        return np.asarray(np.isfinite(lim) & (self.decay_rate >= np.nan_to_num(lim)))

    def with_extra(
        self,
        notes: tuple[str, ...] = (),
        rail_noise_change_a: float | None = None,
        **columns: ArrayLike,
    ) -> EN15461Result:
        """A copy with more per-band columns and notes."""
        extra = dict(self.extra)
        extra.update({k: np.asarray(v, dtype=np.float64) for k, v in columns.items()})
        change = self.rail_noise_change_a if rail_noise_change_a is None else rail_noise_change_a
        return EN15461Result(
            self.band,
            self.band_centre,
            self.positions,
            self.band_mean_square,
            self.decay_rate,
            self.far_field_drop,
            self.direction,
            self.limits,
            self.sleeper_bay,
            self.label,
            self.source,
            self.solver,
            extra,
            self.notes + tuple(notes),
            change,
        )

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Decay rate per band on a log axis 0.01-100 dB/m with the limit (EN 15461 §9.2)."""
        from trackdecay.en15461.plot import plot_en15461

        return plot_en15461(self, ax=ax, **kwargs)

    def to_xarray(self) -> xr.Dataset:
        """The result as a Dataset over ``band`` (nominal [Hz]) and ``position`` [m]:
        ``decay_rate`` [dB/m], ``far_field_drop`` [dB], ``suitable``, ``limit`` [dB/m],
        ``meets_limit``, ``band_mean_square`` and every extra column; the direction, limits,
        floor, label, source, solver and notes as attributes."""
        import xarray as xr

        data: dict[str, Any] = {
            "decay_rate": ("band", self.decay_rate, {"units": "dB/m"}),
            "far_field_drop": ("band", self.far_field_drop, {"units": "dB"}),
            "suitable": ("band", self.suitable.astype(np.int8), {}),
            "limit": ("band", self.limit, {"units": "dB/m", "standard": self.limits.edition}),
            "meets_limit": ("band", self.meets_limit.astype(np.int8), {}),
            "band_mean_square": (("band", "position"), self.band_mean_square, {}),
        }
        for key, values in self.extra.items():
            data[key] = ("band", np.asarray(values, dtype=np.float64), {})
        attrs: dict[str, Any] = {
            "direction": self.direction,
            "limits": self.limits.edition,
            "floor_db_per_m": float(self.floor),
            "label": self.label,
            "source": self.source,
            "notes": "\n".join(self.notes),
        }
        if self.sleeper_bay is not None:
            attrs["sleeper_bay_m"] = float(self.sleeper_bay)
        if self.solver is not None:
            attrs["solver"] = self.solver.describe()
        if self.rail_noise_change_a is not None:
            attrs["rail_noise_change_a_db"] = float(self.rail_noise_change_a)
        return xr.Dataset(
            data,
            coords={
                "band": ("band", self.band, {"units": "Hz", "long_name": "nominal band"}),
                "band_centre": ("band", self.band_centre, {"units": "Hz"}),
                "position": ("position", self.positions, {"units": "m"}),
            },
            attrs=attrs,
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per band: index ``band_hz``; the columns of ``trackdecay en15461``
        (``decay_rate_db_per_m``, ``suitable``, ``far_field_drop_db``,
        ``iso3095_limit_db_per_m``, ``meets_limit``) and the extra columns."""
        import pandas as pd

        frame = pd.DataFrame(
            {
                "decay_rate_db_per_m": self.decay_rate,
                "suitable": self.suitable,
                "far_field_drop_db": self.far_field_drop,
                "iso3095_limit_db_per_m": self.limit,
                "meets_limit": self.meets_limit,
            },
            index=pd.Index(self.band, name="band_hz"),
        )
        for key, values in self.extra.items():
            frame[key] = np.asarray(values, dtype=np.float64)
        return frame


def relative(values: ArrayLike, what: str = "transfer") -> NDArray[Any]:
    """``values`` divided by their largest magnitude (see ``EN15461Result.band_mean_square``).

    Returns
    -------
    ndarray, shape of ``values``
    """
    a = np.asarray(values)
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"{what} must be finite and not all zero")
    return a / scale


def _result(
    bands: Bands,
    mean_square: NDArray[np.float64],
    positions: NDArray[np.float64],
    direction: Direction,
    limits: DecayRateLimits,
    sleeper_bay: float | None,
    label: str,
    source: str,
    solver: SolverInfo | None = None,
) -> EN15461Result:
    return EN15461Result(
        band=bands.nominal,
        band_centre=bands.centre,
        positions=positions,
        band_mean_square=mean_square,
        decay_rate=physics.decay_rate(mean_square, positions),
        far_field_drop=physics.far_field_drop(mean_square),
        direction=direction,
        limits=limits,
        sleeper_bay=sleeper_bay,
        label=label,
        source=source,
        solver=solver,
    )


def from_transfer_function(
    frequency: ArrayLike,
    transfer: ArrayLike,
    positions: ArrayLike,
    *,
    bands: Bands | None = None,
    fmin: float = DEFAULT_FMIN,
    fmax: float = DEFAULT_FMAX,
    base: Base = 10,
    direction: Direction = "vertical",
    limits: DecayRateLimits = DEFAULT_LIMITS,
    sleeper_bay: float | None = None,
    label: str = "",
    source: str = "measured transfer function",
) -> EN15461Result:
    """EN 15461 decay rate from narrow-band transfer functions.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Increasing line frequencies [Hz].
    transfer : array_like, shape (n_freq, n_pos)
        Transfer function (mobility, receptance or accelerance) at each position.
    positions : array_like, shape (n_pos,)
        Distances from the response point [m], from 0, increasing.
    bands : Bands, optional
        Bands to evaluate; default: those from ``fmin`` to ``fmax`` that the frequency axis
        spans (:func:`trackdecay.bands.bands_spanned`).
    fmin, fmax, base
        Nominal band range [Hz] and band system when ``bands`` is not given.
    direction, limits, sleeper_bay, label, source
        Stored on the result; the limit is looked up for ``direction``.

    Returns
    -------
    EN15461Result
        Arrays of shape (n_band,).
    """
    f = np.asarray(frequency, dtype=np.float64)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(np.diff(f) <= 0):
        raise ValueError("frequency must be a 1-D array of finite, strictly increasing lines")
    x = physics.check_positions(positions)
    chosen = bands if bands is not None else bands_spanned(f, fmin, fmax, base)
    if len(chosen) == 0:
        raise ValueError(
            f"no complete one-third-octave band from {fmin:g} to {fmax:g} Hz lies in the "
            f"frequency range {f.min():g}-{f.max():g} Hz"
        )
    ms = physics.band_mean_square(f, relative(transfer), chosen)
    if ms.shape[1] != x.size:
        raise ValueError(f"transfer has {ms.shape[1]} positions, positions has {x.size}")
    empty = np.isnan(ms[:, 0])
    if empty.any():
        raise ValueError(
            f"no frequency line inside the {chosen.nominal[empty][0]:g} Hz band; use a "
            "finer frequency axis or a narrower band range"
        )
    return _result(chosen, ms, x, direction, limits, sleeper_bay, label, source)


def from_band_levels(
    band: ArrayLike,
    level: ArrayLike,
    positions: ArrayLike,
    *,
    base: Base = 10,
    direction: Direction = "vertical",
    limits: DecayRateLimits = DEFAULT_LIMITS,
    sleeper_bay: float | None = None,
    label: str = "",
    source: str = "measured band levels",
) -> EN15461Result:
    """EN 15461 decay rate from band magnitudes.

    Parameters
    ----------
    band : array_like, shape (n_band,)
        Nominal mid-band frequencies [Hz], increasing.
    level : array_like, shape (n_band, n_pos)
        Band magnitude ``sqrt(<|A|^2>)`` of the transfer function (linear, > 0).
    positions : array_like, shape (n_pos,)
        Distances from the response point [m], from 0, increasing.

    Returns
    -------
    EN15461Result
    """
    nominal = np.asarray(band, dtype=np.float64)
    if nominal.ndim != 1 or nominal.size == 0 or np.any(np.diff(nominal) <= 0):
        raise ValueError("band must be a non-empty increasing 1-D array of nominal frequencies")
    full = third_octave_bands(float(nominal[0]), float(nominal[-1]), base)
    chosen = full.of_nominal(nominal)
    if len(chosen) != nominal.size:
        missing = sorted(set(nominal.tolist()) - set(chosen.nominal.tolist()))
        raise ValueError(f"{missing[0]:g} Hz is not a nominal one-third-octave frequency")
    magnitude = relative(np.asarray(level, dtype=np.float64), "level")
    x = physics.check_positions(positions)
    if magnitude.shape != (nominal.size, x.size):
        raise ValueError(
            f"level must have shape (n_band, n_pos) = {(nominal.size, x.size)}, "
            f"got {magnitude.shape}"
        )
    return _result(chosen, magnitude**2, x, direction, limits, sleeper_bay, label, source)


def band_lines(bands: Bands, lines_per_band: int = DEFAULT_LINES_PER_BAND) -> NDArray[np.float64]:
    """Frequency lines for a virtual measurement: ``lines_per_band`` mid-points of equal
    sub-intervals of every band (the band mean is then the mid-point rule of the band
    integral).

    Returns
    -------
    ndarray of float, shape (n_band * lines_per_band,)
    """
    if isinstance(lines_per_band, bool) or int(lines_per_band) != lines_per_band:
        raise ValueError(f"lines_per_band must be an integer >= 1, got {lines_per_band!r}")
    n = int(lines_per_band)
    if n < 1:
        raise ValueError(f"lines_per_band must be an integer >= 1, got {lines_per_band!r}")
    share = (np.arange(n) + 0.5) / n
    lines = bands.lower[:, None] + (bands.upper - bands.lower)[:, None] * share[None, :]
    return np.asarray(lines.ravel(), dtype=np.float64)


def model_supports(sleeper_bay: float, positions: NDArray[np.float64]) -> int:
    """Supports of the truncated model so that the zone reaches past the farthest position
    by :data:`SUPPORT_MARGIN_BAYS` on each side of the force."""
    reach = math.ceil(float(positions[-1]) / sleeper_bay) + SUPPORT_MARGIN_BAYS
    return 2 * reach + 1


def virtual_measurement(
    track: Track,
    *,
    fmin: float = DEFAULT_FMIN,
    fmax: float = DEFAULT_FMAX,
    base: Base = 10,
    lines_per_band: int = DEFAULT_LINES_PER_BAND,
    method: Method = None,
    tolerance: float = 0.01,
    limits: DecayRateLimits = DEFAULT_LIMITS,
    label: str | None = None,
    side_by_side: bool = False,
) -> EN15461Result:
    """EN 15461 applied to a model track ("virtual measurement"), vertical direction.

    The response point ``x_0`` is at mid-span; the 29 positions are ``x_0 + x_n`` with the
    EN 15461 grid of the track's bay. By reciprocity, exciting at ``x_n`` and measuring at
    ``x_0`` equals exciting at ``x_0`` and measuring at ``x_n``, so one unit force at
    ``x_0`` gives every transfer receptance.

    Truncated solver: the supported zone is centred on the force and reaches
    :data:`SUPPORT_MARGIN_BAYS` bays beyond the farthest position; if the point receptance
    misses ``tolerance`` the zone is lengthened (up to ``MAX_SUPPORTS``).

    With ``side_by_side`` the result also holds, in ``extra``:

    - ``tdr_paper_db_per_m``: the reference study's TDR (model.md §7,
      :func:`trackdecay.decay_result.track_decay_rate`, force at mid-span, same bands);
    - ``principal_wave_db_per_m``: the decay ``8.686 Re(mu) / period`` of the least
      attenuated Floquet wave (:func:`trackdecay.propagation.propagation`) at the same lines,
      reduced to a band value as EN 15461 would measure that wave alone
      (:func:`principal_wave_band_rate`, weights ``|A(x_0)|^2``).

    Returns
    -------
    EN15461Result
        Arrays of shape (n_band,); ``solver`` says how the model was solved.
    """
    bands = third_octave_bands(fmin, fmax, base)
    frequency = band_lines(bands, lines_per_band)
    positions = physics.position_grid(track.sleeper_bay)
    x0 = 0.5 * track.sleeper_bay
    solver = _resolve_method(track, method)
    if solver == "truncated":
        n = min(model_supports(track.sleeper_bay, positions), MAX_SUPPORTS)
        while True:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", TruncationWarning)
                field_ = displacement(
                    track,
                    frequency,
                    x0 + positions,
                    force_position="midspan",
                    method="truncated",
                    n_supports=n,
                    tolerance=tolerance,
                )
            short = [w for w in caught if issubclass(w.category, TruncationWarning)]
            if not short or n >= MAX_SUPPORTS:
                for w in caught:
                    warnings.warn(w.message, w.category, stacklevel=2)
                break
            n = min(MAX_SUPPORTS, 2 * ((n * 8 // 5) // 2) + 1)
    else:
        field_ = displacement(
            track, frequency, x0 + positions, force_position="midspan", method=method
        )
    ms = physics.band_mean_square(frequency, relative(field_.values), bands)
    name = track.name if label is None else label
    result = _result(
        bands,
        ms,
        positions,
        "vertical",
        limits,
        track.sleeper_bay,
        name,
        "virtual measurement (model receptance, force at mid-span)",
        field_.solver,
    )
    if not side_by_side:
        return result
    paper = track_decay_rate(track, "midspan", bands, method=method)
    waves = propagation(track, frequency)
    point_power = np.abs(field_.values[:, 0]) ** 2
    principal = principal_wave_band_rate(frequency, waves.decay_rate, point_power, bands)
    return result.with_extra(tdr_paper_db_per_m=paper.values, principal_wave_db_per_m=principal)


def principal_wave_band_rate(
    frequency: ArrayLike,
    rate: ArrayLike,
    point_power: ArrayLike,
    bands: Bands,
) -> NDArray[np.float64]:
    """Band value of a per-line single-wave decay rate, as EN 15461 would measure it.

    For one wave per line, ``|A(x, f)|^2 = |A(0, f)|^2 exp(-DR(f) x / 4.343)``, and EN 15461
    on a fine, long grid gives ``DR_band = sum |A0|^2 / sum (|A0|^2 / DR(f))``: the harmonic
    mean of the line rates weighted by the point response power.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
    rate : array_like, shape (n_freq,)
        Decay rate per line [dB/m], > 0.
    point_power : array_like, shape (n_freq,)
        ``|A(x_0)|^2`` per line (any unit).
    bands : Bands

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    r = np.asarray(rate, dtype=np.float64)
    p = np.asarray(point_power, dtype=np.float64)
    num = physics.band_mean_square(frequency, np.sqrt(p), bands)[:, 0]
    den = physics.band_mean_square(frequency, np.sqrt(p / r), bands)[:, 0]
    return np.asarray(num / den, dtype=np.float64)


def with_rail_noise_change(
    treated: EN15461Result,
    untreated: EN15461Result,
    rail_vibration_level: ArrayLike | None = None,
    what: str = "the treatment",
    spectrum_name: str = "flat rail vibration spectrum",
) -> EN15461Result:
    """``treated`` with the rail-noise change from the decay rates with and without treatment.

    Adds the per-band columns ``decay_rate_without_db_per_m``, ``suitable_without`` (1/0)
    and ``rail_noise_change_db = 10 lg(DR_without / DR_with)``
    (:func:`trackdecay.noise.rail.level_change`), the A-weighted single number
    (:func:`trackdecay.noise.rail.a_weighted_change`, flat rail vibration spectrum at the contact by
    default, each band weighted by the radiating rail length ``1 / DR_without``) as
    ``rail_noise_change_a``, and a note that the change **holds where the rail dominates the
    radiated noise**.

    Parameters
    ----------
    treated, untreated : EN15461Result
        The same bands, with and without the treatment.
    rail_vibration_level : array_like, shape (n_band,), optional
        Rail vibration level per band [dB]; default flat.
    what, spectrum_name : str
        Wording of the note.

    Returns
    -------
    EN15461Result
    """
    if not np.array_equal(treated.band, untreated.band):
        raise ValueError(
            f"the bands with and without {what} differ ({treated.band.size} and "
            f"{untreated.band.size} bands); give both over the same band range"
        )
    change = rail_noise.level_change(untreated.decay_rate, treated.decay_rate)
    total = rail_noise.a_weighted_change(
        change, treated.band_centre, rail_vibration_level, tdr_without=untreated.decay_rate
    )
    notes = (
        f"A-weighted rail-noise change with {what}: {total:+.1f} dB "
        f"({spectrum_name}, {treated.band[0]:g}-{treated.band[-1]:g} Hz)",
        rail_noise.VALIDITY,
    )
    return treated.with_extra(
        notes,
        total,
        decay_rate_without_db_per_m=untreated.decay_rate,
        suitable_without=untreated.suitable.astype(np.float64),
        rail_noise_change_db=change,
    )
