"""Defaults of the pass-by change (CNOSSOS-EU classes), without the model: the command
line reads them to build its options (layer 2, constants only)."""

#: Default train speed [m/s] (130 km/h).
DEFAULT_SPEED = 130.0 / 3.6
#: Default track class: mono-block concrete sleeper, medium rail pad (Table G-3 "M/M").
DEFAULT_TRACK_CLASS = "M/M"
#: Default wheel diameter [m].
DEFAULT_WHEEL_DIAMETER = 0.92
#: Default wheel load [N] (the contact-filter column of Table G-2 for common wheels).
DEFAULT_WHEEL_LOAD = 50e3
#: Default rail roughness class (Table G-1: average network) and wheel brake type (disc).
DEFAULT_RAIL_ROUGHNESS = "M"
DEFAULT_WHEEL_ROUGHNESS = "n"
#: Default axles per metre of train [1/m]: 4 axles per 20 m vehicle. It shifts every
#: component level by the same amount, so no change depends on it.
DEFAULT_AXLES_PER_METRE = 0.2
