"""Independent H∞ norm for tests: python-control's norm and a refined dense frequency sweep."""

import warnings

import control as ct
import numpy as np
import scipy.optimize


def gain(sys, omega):
    """σ̄ of python-control's frequency response at each ω (rad/s); ω = inf gives σ̄(D)."""
    if np.isinf(omega).any():
        return np.array([np.linalg.norm(sys.D, 2)])
    response = sys(1j * np.atleast_1d(omega), squeeze=False)
    return np.linalg.svd(response.transpose(2, 0, 1), compute_uv=False)[:, 0]


def independent_norm(sys):
    """max(python-control 0.10 ``norm(sys, "inf")``, refined dense sweep) of a stable system.

    The sweep covers 1e-4…1e4 rad/s (2000 points), 0 and the poles' frequencies, and each of
    its three highest points is refined by a bounded scalar search between its neighbours.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = float(ct.norm(sys, "inf"))
    poles = np.linalg.eigvals(sys.A) if sys.nstates else np.array([])
    grid = np.concatenate([[0.0], np.geomspace(1e-4, 1e4, 2000), np.abs(poles.imag)])
    grid = np.unique(grid)
    gains = gain(sys, grid)
    best = float(np.max(gains))
    for k in np.argsort(gains)[-3:]:
        low, high = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        if high > low:
            found = scipy.optimize.minimize_scalar(
                lambda w: -gain(sys, w)[0],
                bounds=(low, high),
                method="bounded",
                options={"xatol": 1e-12 * max(high, 1.0)},
            )
            best = max(best, -float(found.fun))
    return max(reference, best)
