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

The tools (reader, render, export, client) are console commands of the package
(``commands.py``); importing it imports nothing heavy, so they can say what is missing.
"""

import importlib

_ESTIMATORS = ("binning", "continuum", "correlations", "hysteresis", "order", "powerlaw", "pressure",
               "timeseries")


def __getattr__(name):
    # ``rods_analysis.order`` and friends are imported on first use (they need numpy).
    if name in _ESTIMATORS:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
