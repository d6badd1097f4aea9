"""Floquet propagation constants of a periodic track (layer 2, spec/periodic.md).

``propagation(track, frequency)`` returns the two Floquet waves that decay towards ``+x``,
the decay rate and wavenumber of the least-attenuated one, and the pass / stop bands of the
undamped track (``track.light_damping(0.0)``: every loss factor zero).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import periodic
from trackdecay.model import Track

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes

#: 20 log10(e): decay in dB per neper [dB/Np].
DB_PER_NEPER = 20 / np.log(10)
#: Attenuation per period [Np] above which the undamped principal wave is in a stop band.
STOP_BAND_THRESHOLD = 1e-7


@dataclass(frozen=True)
class Propagation:
    """Floquet waves of a periodic track.

    ``mu = -ln(lambda)`` per period: a Floquet wave varies as ``exp(-mu x / period)`` from
    period to period. ``Re(mu)`` is its attenuation [Np per period]; ``Im(mu)`` its phase
    change, folded into ``(-pi, pi]`` (first Brillouin zone): after folding, the wave that
    carries power towards ``+x`` may have either sign (e.g. in the second pass band).

    Attributes
    ----------
    frequency : ndarray of float, shape (n_freq,)
        Frequency [Hz].
    mu : ndarray of complex, shape (n_freq, 2)
        Propagation constants of the two ``+x``-decaying waves, sorted by ``Re(mu)``
        (principal wave first) [-].
    undamped_mu : ndarray of complex, shape (n_freq, 2)
        The same for the undamped track.
    period : float
        Period of the layout [m].
    label : str
        Legend text.
    """

    frequency: NDArray[np.float64]
    mu: NDArray[np.complex128]
    undamped_mu: NDArray[np.complex128]
    period: float
    label: str = ""

    def __post_init__(self) -> None:
        want = (self.frequency.size, 2)
        if self.frequency.ndim != 1 or self.mu.shape != want or self.undamped_mu.shape != want:
            raise ValueError(
                "Propagation.mu and undamped_mu must have shape (n_freq, 2), got "
                f"{self.mu.shape} and {self.undamped_mu.shape} for frequency {self.frequency.shape}"
            )

    @property
    def decay_rate(self) -> NDArray[np.float64]:
        """Decay rate of the principal wave ``8.686 Re(mu) / period`` [dB/m], (n_freq,)."""
        return np.asarray(DB_PER_NEPER * self.mu[:, 0].real / self.period, dtype=np.float64)

    @property
    def wavenumber(self) -> NDArray[np.float64]:
        """Wavenumber of the principal wave ``Im(mu) / period`` [rad/m], (n_freq,)."""
        return np.asarray(self.mu[:, 0].imag / self.period, dtype=np.float64)

    @property
    def stop_band(self) -> NDArray[np.bool_]:
        """``True`` where the undamped track has no propagating wave, shape (n_freq,)."""
        return np.asarray(self.undamped_mu[:, 0].real > STOP_BAND_THRESHOLD)

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Principal-wave decay rate against frequency, stop bands shaded; returns the axes."""
        from trackdecay import plotting

        return plotting.plot_propagation(self, ax=ax, **kwargs)

    def to_xarray(self) -> xr.Dataset:
        """The Floquet waves as a Dataset over ``frequency`` [Hz] and ``wave`` (1, 2):
        complex ``mu`` and ``undamped_mu``, the principal wave's ``decay_rate`` [dB/m] and
        ``wavenumber`` [rad/m], and ``stop_band`` (1 where the undamped track has none)."""
        import xarray as xr

        return xr.Dataset(
            {
                "mu": (("frequency", "wave"), self.mu, {"long_name": "-ln(lambda) per period"}),
                "undamped_mu": (("frequency", "wave"), self.undamped_mu, {}),
                "decay_rate": ("frequency", self.decay_rate, {"units": "dB/m"}),
                "wavenumber": ("frequency", self.wavenumber, {"units": "rad/m"}),
                "stop_band": ("frequency", self.stop_band.astype(np.int8), {}),
            },
            coords={
                "frequency": ("frequency", self.frequency, {"units": "Hz"}),
                "wave": ("wave", [1, 2]),
            },
            attrs={"period_m": float(self.period), "label": self.label},
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per frequency: index ``frequency_hz``; the columns of ``trackdecay
        dispersion`` (``decay_rate_db_per_m``, ``wavenumber_rad_per_m``, ``mu1_real``,
        ``mu1_imag``, ``mu2_real``, ``mu2_imag``, ``stop_band``)."""
        import pandas as pd

        return pd.DataFrame(
            {
                "decay_rate_db_per_m": self.decay_rate,
                "wavenumber_rad_per_m": self.wavenumber,
                "mu1_real": self.mu[:, 0].real,
                "mu1_imag": self.mu[:, 0].imag,
                "mu2_real": self.mu[:, 1].real,
                "mu2_imag": self.mu[:, 1].imag,
                "stop_band": self.stop_band.astype(np.int8),
            },
            index=pd.Index(self.frequency, name="frequency_hz"),
        )


def floquet_constants(track: Track, omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``mu`` of the two ``+x``-decaying Floquet waves, shape (n_freq, 2)."""
    positions, stiffness = track.cell_attachments(omega)
    solution = periodic.solve_floquet(
        track.rail.properties, omega, positions, stiffness, track.period
    )
    return solution.propagation_constants


def propagation(track: Track, frequency: ArrayLike) -> Propagation:
    """Floquet propagation constants of ``track`` (periodic.md).

    Parameters
    ----------
    track : Track
    frequency : array_like, shape (n_freq,)
        Frequencies [Hz], > 0.

    Returns
    -------
    Propagation
        ``mu`` and ``undamped_mu`` shape (n_freq, 2); ``decay_rate`` [dB/m],
        ``wavenumber`` [rad/m] and ``stop_band`` shape (n_freq,).
    """
    from trackdecay.response import as_frequency

    f = as_frequency(frequency)
    omega = 2 * np.pi * f
    return Propagation(
        frequency=f,
        mu=floquet_constants(track, omega),
        undamped_mu=floquet_constants(track.light_damping(0.0), omega),
        period=track.period,
        label=track.name,
    )
