"""Statistical estimators for the rods study (MODEL.md §9).

Modules, one concept each:

- ``timeseries``   transient removal; time averages with block-averaging errors.
- ``binning``      histogram PDFs on linear and logarithmic bins.
- ``order``        PDF of the nematic order Q(t), its secondary maximum Q*, laminar periods.
- ``powerlaw``     Clauset–Shalizi–Newman power-law fits, bootstrap p-value, likelihood ratios.
- ``pressure``     local pressure PDFs, tensile fraction, binned power-law fits.
- ``correlations`` Pearson correlations per constant-μ stage; stage segmentation.
- ``hysteresis``   per-stage averages of a μ cycle; up/down branches paired by μ.
- ``continuum``    closed-form continuum references (stress profile, uniform-z pressure PDF).

Everything takes plain numpy arrays (times in simulation units, stresses in the engine's units)
and returns small frozen dataclasses or named tuples; nothing reads files.
"""

from . import binning, continuum, correlations, hysteresis, order, powerlaw, pressure, timeseries

__all__ = [
    "binning",
    "continuum",
    "correlations",
    "hysteresis",
    "order",
    "powerlaw",
    "pressure",
    "timeseries",
]
