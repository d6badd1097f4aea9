"""The result of a pass-by change, :class:`NoiseChange`: per band the rolling-noise components
without and with a treatment, the rail-only and the total change, and their A-weighted single
numbers (layer 2; made by :meth:`trackdecay.noise.components.RollingNoise.change`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Printed beside every result.
VALIDITY = (
    "CNOSSOS-EU rolling noise (track + vehicle terms); the treatment changes the rail's share "
    "of the track term by 10 lg(TDR_without/TDR_with); wheel term unchanged"
)


@dataclass(frozen=True)
class NoiseChange:
    """Rolling-noise components and the pass-by change of a track treatment.

    Every per-band array has shape (n_band,) = (24,): the nominal bands 50 Hz - 10 kHz. Levels
    are sound power per metre of train [dB re 1 pW/m]; changes [dB], negative = quieter.

    Attributes
    ----------
    band, centre : ndarray of float
        Nominal and exact mid-band frequencies [Hz].
    treated : ndarray of bool
        Bands with decay rates; elsewhere the treatment is taken to change nothing.
    tdr_without, tdr_with : ndarray of float
        Decay rates [dB/m]; NaN outside ``treated``.
    rail_roughness, wheel_roughness : ndarray of float
        Roughness at ``lambda = v/f`` [dB re 1 um]; for a combined spectrum the combined
        roughness is ``rail_roughness`` and ``wheel_roughness`` is ``-inf``.
    contact_filter, effective_roughness : ndarray of float
        ``A_3`` [dB] and ``L_R,TOT`` [dB re 1 um] (CNOSSOS-EU Eq. (2.3.7)).
    track_level, vehicle_level, superstructure_level : ndarray of float
        The components without treatment (Eqs. (2.3.8)-(2.3.10)); the superstructure is
        ``-inf`` unless asked for.
    track_level_with : ndarray of float
        The track term with the treatment.
    total_level, total_level_with : ndarray of float
        Energy sum of the components without and with the treatment.
    rail_change : ndarray of float
        RAIL-ONLY change ``10 lg(TDR_without / TDR_with)``: the rail-radiated sound alone.
    track_change : ndarray of float
        Change of the track term (rail and sleepers) with the rail share of ``settings``.
    total_change : ndarray of float
        Change of the total rolling noise (track + vehicle): the pass-by change.
    total_change_limit : ndarray of float
        The total change if the track were silenced, ``-10 lg(1 + 10^((L_TR - L_VEH)/10))``:
        no track treatment goes below it.
    a_weighted_rail_change, a_weighted_total_change : float
        A-weighted single numbers of ``rail_change`` (weighted by the rail's level) and of
        ``total_change`` [dB].
    a_weighted_total_level, a_weighted_total_level_with : float
        A-weighted total rolling noise without and with [dB(A) re 1 pW/m].
    settings : dict
        Every input that shaped the result (speed, classes, tables, split, sum range).
    label : str
    """

    band: NDArray[np.float64]
    centre: NDArray[np.float64]
    treated: NDArray[np.bool_]
    tdr_without: NDArray[np.float64]
    tdr_with: NDArray[np.float64]
    rail_roughness: NDArray[np.float64]
    wheel_roughness: NDArray[np.float64]
    contact_filter: NDArray[np.float64]
    effective_roughness: NDArray[np.float64]
    track_level: NDArray[np.float64]
    vehicle_level: NDArray[np.float64]
    superstructure_level: NDArray[np.float64]
    track_level_with: NDArray[np.float64]
    total_level: NDArray[np.float64]
    total_level_with: NDArray[np.float64]
    rail_change: NDArray[np.float64]
    track_change: NDArray[np.float64]
    total_change: NDArray[np.float64]
    total_change_limit: NDArray[np.float64]
    a_weighted_rail_change: float
    a_weighted_total_change: float
    a_weighted_total_level: float
    a_weighted_total_level_with: float
    settings: dict[str, Any] = field(default_factory=dict)
    label: str = ""

    #: Per-band arrays, in the column order of :meth:`to_xarray` and the CSV output.
    PER_BAND = (
        "tdr_without",
        "tdr_with",
        "rail_roughness",
        "wheel_roughness",
        "contact_filter",
        "effective_roughness",
        "track_level",
        "vehicle_level",
        "superstructure_level",
        "total_level",
        "track_level_with",
        "total_level_with",
        "rail_change",
        "track_change",
        "total_change",
        "total_change_limit",
    )

    def __post_init__(self) -> None:
        n = self.band.shape
        for name in ("centre", "treated", *self.PER_BAND):
            if getattr(self, name).shape != n:
                raise ValueError(
                    f"NoiseChange.{name} must have the shape {n} of band, got "
                    f"{getattr(self, name).shape}"
                )

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Component levels per band without and with the treatment; returns the axes."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.plot_pass_by_levels(self, ax=ax, **kwargs)

    def plot_change(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Rail-only and total change per band with the limit; returns the axes."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.plot_pass_by_change(self, ax=ax, **kwargs)

    def figure(self) -> Figure:
        """Both panels, levels above and changes below, in a new figure."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.pass_by_figure(self)

    def summary(self) -> dict[str, Any]:
        """The single numbers and settings as plain JSON-ready data (NaN/inf as None)."""
        treated = self.band[self.treated]

        def number(value: float) -> float | None:
            return float(value) if math.isfinite(value) else None

        return {
            "a_weighted_total_change_db": number(self.a_weighted_total_change),
            "a_weighted_rail_change_db": number(self.a_weighted_rail_change),
            "a_weighted_total_level_without_db": number(self.a_weighted_total_level),
            "a_weighted_total_level_with_db": number(self.a_weighted_total_level_with),
            "sign": "negative = quieter",
            "rail_change_is": "rail-radiated sound only, 10 lg(TDR_without/TDR_with)",
            "total_change_is": "total rolling noise (track + vehicle terms, CNOSSOS-EU)",
            "treated_bands_hz": [float(treated[0]), float(treated[-1])],
            **self.settings,
            "validity": VALIDITY,
        }

    def to_xarray(self) -> xr.Dataset:
        """Every per-band array as a variable over ``band_hz``, the single numbers and
        settings as attributes."""
        import xarray as xr

        units = {"tdr_without": "dB/m", "tdr_with": "dB/m"}
        data = {
            name: (("band_hz",), getattr(self, name), {"units": units.get(name, "dB")})
            for name in self.PER_BAND
        }
        data["treated"] = (("band_hz",), self.treated.astype(np.int8), {})
        attrs = {
            k: (v if isinstance(v, (int, float, str)) else str(v))
            for k, v in self.summary().items()
            if v is not None
        }
        return xr.Dataset(
            data,
            coords={
                "band_hz": ("band_hz", self.band, {"units": "Hz", "long_name": "nominal band"}),
                "centre_hz": ("band_hz", self.centre, {"units": "Hz"}),
            },
            attrs=attrs,
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per band: index ``band_hz``; ``centre_hz``, ``treated`` and every
        per-band array (:attr:`PER_BAND`)."""
        import pandas as pd

        frame = pd.DataFrame(
            {"centre_hz": self.centre, "treated": self.treated},
            index=pd.Index(self.band, name="band_hz"),
        )
        for name in self.PER_BAND:
            frame[name] = getattr(self, name)
        return frame
