"""uwbkit: ultra-wideband positioning, the C++ library's Python face.

Every function here calls the C++ library (the same code as the `uwbkit` command line); arrays
are numpy float64, one row per problem. See docs/python.md and the stub _uwbkit.pyi for each
name's documentation.
"""
import numpy as _np

from ._uwbkit import (  # noqa: F401
    STATUS_NAMES,
    InputError,
    KalmanFilter,
    KalmanFilter2D,
    ParticleFilter,
    PreconditionError,
    Site,
    classical_mds,
    crlb,
    dop,
    dop_map,
    dtdoa,
    dtdoa_delta_study,
    dtdoa_moving_study,
    dtdoa_uncertainty_study,
    follow_baseline_study,
    follow_bias_study,
    follow_loop,
    follow_repeats_study,
    follow_tracking_study,
    multilaterate,
    procrustes,
    read_records,
    read_site,
    scalability_study,
    simulate,
    smacof,
    solve_tdoa,
    table35,
    table35_infra_error,
    table35_ranging,
    usable,
    way_table22,
    write_records,
)

__version__ = "0.1.0"


def status_names(status):
    """The names of solver status codes (an int array or one int), e.g. 'ok', 'degenerate-geometry'."""
    codes = _np.asarray(status)
    names = _np.asarray(STATUS_NAMES)
    return names[codes] if codes.ndim else str(names[int(codes)])
