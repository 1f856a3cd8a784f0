"""uwbkit.multilaterate / solve_tdoa / dop / crlb / dop_map against noise-free truth (mirrors
tests/solve/multilateration_test.cpp, tdoa_test.cpp and dop_test.cpp)."""
import numpy as np
import pytest

import uwbkit

SEED = 23  # every draw below; printed so a failure reproduces


def truth_points(n, seed=SEED):
    print(f"seed {seed}")
    rng = np.random.default_rng(seed)
    return np.column_stack([1 + 8 * rng.random(n), 1 + 8 * rng.random(n), 0.5 + 1.5 * rng.random(n)])


def test_multilaterate_noise_free_recovers_truth(anchors):
    p = truth_points(50)
    ranges = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    est, cov, status = uwbkit.multilaterate(anchors, ranges, sigma=0.1)
    assert est.shape == (50, 3) and cov.shape == (50, 3, 3) and status.shape == (50,)
    assert (status == 0).all(), uwbkit.status_names(status)
    np.testing.assert_allclose(est, p, atol=1e-9)
    # The covariance is the CRLB at the truth for a noise-free solve (J^T W J)^-1.
    crlb, st = uwbkit.crlb(anchors, p, sigma=0.1)
    np.testing.assert_allclose(cov, crlb, rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("solver", ["gn", "lm", "lls", "wls"])
def test_every_solver_recovers_truth(anchors, solver):
    p = truth_points(5)
    ranges = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    est, _, status = uwbkit.multilaterate(anchors, ranges, solver=solver)
    assert (status == 0).all()
    np.testing.assert_allclose(est, p, atol=1e-6)


def test_nan_is_a_missing_anchor(anchors):
    p = truth_points(3)
    ranges = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    ranges[0, 1] = np.nan  # five anchors left: still solved
    ranges[1, :3] = np.nan  # three anchors left: too few in 3-D
    est, cov, status = uwbkit.multilaterate(anchors, ranges)
    assert uwbkit.status_names(status).tolist() == ["ok", "too-few-measurements", "ok"]
    np.testing.assert_allclose(est[[0, 2]], p[[0, 2]], atol=1e-9)
    assert np.isfinite(est).all() and (cov[1] == 0).all()


def test_per_row_anchors_and_2d(anchors):
    p = truth_points(4)
    per_row = np.repeat(anchors[None], 4, axis=0)
    ranges = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    est, _, status = uwbkit.multilaterate(per_row, ranges)
    np.testing.assert_allclose(est, p, atol=1e-9)
    est2, cov2, st2 = uwbkit.multilaterate(anchors, ranges, dim=2, known_height_m=None)
    assert est2.shape == (4, 3) and (cov2[:, 2, :] == 0).all()
    est_h, _, st_h = uwbkit.multilaterate(anchors[:, :], ranges[:1], dim=2, known_height_m=float(p[0, 2]))
    assert st_h[0] == 0
    np.testing.assert_allclose(est_h[0], p[0], atol=1e-9)


def test_shape_and_dtype_errors_name_the_argument(anchors):
    ranges = np.ones((2, 6))
    with pytest.raises(ValueError, match="^ranges: expected shape"):
        uwbkit.multilaterate(anchors, ranges[:, :4])
    with pytest.raises(ValueError, match="^anchors: expected shape"):
        uwbkit.multilaterate(anchors[:, :2], ranges)
    with pytest.raises(ValueError, match="^sigma: expected shape"):
        uwbkit.multilaterate(anchors, ranges, sigma=np.ones(3))
    with pytest.raises(TypeError, match="^ranges: expected an array of float64"):
        uwbkit.multilaterate(anchors, np.array([["a"] * 6] * 2, dtype=object))
    with pytest.raises(ValueError, match="^dim: "):
        uwbkit.multilaterate(anchors, ranges, dim=4)
    with pytest.raises(ValueError, match="^solver: "):
        uwbkit.multilaterate(anchors, ranges, solver="newton")


def test_no_copy_inputs_accepted_in_other_layouts(anchors):
    # Fortran order and int dtypes are converted (a copy); the answer is the same.
    p = truth_points(3)
    ranges = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    a, _, _ = uwbkit.multilaterate(anchors, ranges)
    b, _, _ = uwbkit.multilaterate(np.asfortranarray(anchors), np.asfortranarray(ranges))
    np.testing.assert_array_equal(a, b)


def test_solve_tdoa_noise_free(anchors):
    p = truth_points(10)
    d = np.linalg.norm(p[:, None, :] - anchors[None], axis=2)
    ddiff = d - d[:, [0]]
    ddiff[:, 0] = np.nan
    est, cov, status = uwbkit.solve_tdoa(anchors, ddiff, reference=0, sigma=0.1)
    assert (status == 0).all(), uwbkit.status_names(status)
    np.testing.assert_allclose(est, p, atol=1e-7)
    with pytest.raises(ValueError, match="^reference: "):
        uwbkit.solve_tdoa(anchors, ddiff, reference=9)


def test_dop_and_map(anchors):
    dops, status = uwbkit.dop(anchors, np.array([[5.0, 5.0, 1.0]]))
    assert status[0] == 0 and dops.shape == (1, 4)
    h, v, pd, g = dops[0]
    assert pd == pytest.approx(np.hypot(h, v)) and g == pytest.approx(pd)
    m = uwbkit.dop_map(anchors, (0, 10), (0, 5), 1.0, z=1.0)
    assert m["x"].shape == (11,) and m["y"].shape == (6,) and m["pdop"].shape == (6, 11)
    # The map's cell equals the point call at the same place.
    i, j = 3, 5
    pt = np.array([[m["x"][j], m["y"][i], 1.0]])
    np.testing.assert_allclose(m["pdop"][i, j], uwbkit.dop(anchors, pt)[0][0, 2])
    crlb, st = uwbkit.crlb(anchors, pt, sigma=1.0)
    np.testing.assert_allclose(m["crlb_rms_m"][i, j], np.sqrt(np.trace(crlb[0])))
    t = uwbkit.dop_map(anchors, (0, 10), (0, 5), 1.0, z=1.0, kind="tdoa")
    assert (t["gdop"] >= t["pdop"] - 1e-12).all()
