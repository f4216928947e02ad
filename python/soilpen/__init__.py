"""soilpen: penetration of a mine imitator into soft soil, its detonator cap and reliability.

The C++ library behind the `soilpen` command line, from Python:

    import soilpen
    soil = soilpen.Soil.from_file("data/soils/dry_loose_sand.toml")
    imitator = soilpen.Imitator.from_file("data/imitators/trainer.toml")
    model = soilpen.Model(imitator, soil.law())
    model.solve(45.0, 80.0)["depth_m"]            # the fields of `simulate --format json`
    model.depths([35, 45, 57], [[45], [60], [80]])  # NumPy broadcasting, threads

Errors: soilpen.InputError (a ValueError with .file, .line, .key, .expected) for bad input,
soilpen.NumericalError (a RuntimeError) when a solver fails. soilpen.openturns connects a
reliability spec to OpenTURNS.
"""
from ._soilpen import (  # noqa: F401
    CapLimitState,
    Imitator,
    InputError,
    Law,
    LimitState,
    Model,
    NumericalError,
    Soil,
    __version__,
    fit_penetration,
    form,
    function_limit_state,
    importance_sampling,
    law,
    monte_carlo,
    subset,
    table,
)
