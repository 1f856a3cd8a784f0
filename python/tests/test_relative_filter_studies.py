"""MDS / SMACOF / Procrustes, the Kalman and particle filters, and the study tables (mirrors
tests/relative/*, tests/filter/kalman_test.cpp, particle_test.cpp, tests/swarm/table35_test.cpp)."""
import numpy as np
import pytest

import uwbkit

SEED = 7


def ranges_of(p):
    return np.linalg.norm(p[:, None, :] - p[None], axis=2)


def points(n, d, seed=SEED):
    print(f"seed {seed}")
    return np.random.default_rng(seed).random((n, d)) * 10


@pytest.mark.parametrize("dim", [2, 3])
def test_mds_then_procrustes_recovers_the_map(dim):
    p = points(8, dim)
    q, stress, status = uwbkit.classical_mds(ranges_of(p), dim=dim)
    assert status == 0 and stress < 1e-12 and q.shape == (8, dim)
    R, t, rms, st = uwbkit.procrustes(q, p, allow_reflection=True)
    assert st == 0 and rms < 1e-9
    np.testing.assert_allclose(q @ R.T + t, p, atol=1e-9)


def test_smacof_with_missing_links():
    p = points(10, 2)
    d = ranges_of(p)
    w = np.ones_like(d) - np.eye(10)
    w[0, 9] = w[9, 0] = 0
    d[0, 9] = d[9, 0] = np.nan  # a missing link's range is ignored
    q, stress, iters, status = uwbkit.smacof(d, dim=2, weights=w)
    assert uwbkit.status_names(status) in ("ok", "max-iterations") and stress < 1e-8
    _, _, rms, _ = uwbkit.procrustes(q, p, allow_reflection=True)
    assert rms < 1e-4
    with pytest.raises(ValueError, match="^weights: expected shape"):
        uwbkit.smacof(d, weights=w[:3])


def test_kalman_filter_converges_on_fixes():
    kf = uwbkit.KalmanFilter(x0=np.zeros(6), P0=np.eye(6) * 10, q_m2ps3=0.01)
    for _ in range(50):
        assert kf.predict(0.1) == "ok"
        assert kf.update_position(np.array([1.0, 2.0, 0.5]), np.eye(3) * 0.01) == "accepted"
    np.testing.assert_allclose(kf.x[:3], [1, 2, 0.5], atol=1e-3)
    assert kf.P.shape == (6, 6) and np.allclose(kf.P, kf.P.T)
    assert kf.update_range(np.array([0.0, 0.0, 0.0]), np.linalg.norm([1, 2, 0.5]), 0.1) == "accepted"
    with pytest.raises(ValueError, match="^x0: expected shape"):
        uwbkit.KalmanFilter(x0=np.zeros(4), P0=np.eye(6))
    kf2 = uwbkit.KalmanFilter2D(x0=np.zeros(4), P0=np.eye(4))
    assert kf2.update_position(np.array([10.0, 0.0]), np.eye(2) * 1e-4) == "gated"


def test_particle_filter_on_ranges():
    anchors = np.array([[0, 0, 0.3], [10, 0, 3.0], [10, 10, 0.3], [0, 10, 3.0]])
    truth = np.array([4.0, 6.0, 1.0])
    pf = uwbkit.ParticleFilter(2000, SEED, mean=np.array([5.0, 5.0, 1.5]), cov=np.eye(3) * 4)
    for _ in range(10):
        pf.predict(0.1, 0.5)
        u = pf.update_ranges(anchors, np.linalg.norm(anchors - truth, axis=1), sigma_m=0.1)
        assert u["status"] in ("updated", "resampled")
    assert np.linalg.norm(pf.mean - truth) < 0.2
    assert pf.particles.shape == (2000, 3) and pf.weights.sum() == pytest.approx(1.0)


def test_table35_tables():
    a = uwbkit.table35_infra_error(mu_eta_m=0.0, sigma_eta_m=0.1, seed=1, trials=50)
    assert a["ground_error_m"].shape == (50, 2) and uwbkit.usable(a["status"]).all()
    # Trial k draws from its own seeded stream: a prefix repeats exactly, another seed differs.
    again = uwbkit.table35_infra_error(mu_eta_m=0.0, sigma_eta_m=0.1, seed=1, trials=5)
    np.testing.assert_array_equal(again["ground_error_m"], a["ground_error_m"][:5])
    other = uwbkit.table35_infra_error(seed=2, trials=5)
    assert not np.array_equal(other["ground_error_m"], again["ground_error_m"])
    b = uwbkit.table35_ranging(trials=2, epochs=10)
    assert b["uav_error_m"].shape[0] == 2 and b["uav_error_m"].shape[2] == 2
    with pytest.raises(ValueError, match="sigma_eta_m"):
        uwbkit.table35_infra_error(sigma_eta_m=-1.0, trials=1)


def test_way_table22():
    t = uwbkit.way_table22(seed=5, trials=40, sigma_rho_m=[0.0, 0.2])
    assert list(t["sigma_rho_m"]) == [0.0, 0.2] and list(t["trials"]) == [40, 40]
    assert t["mu_m"].shape == (2, 4, 2) and t["sd_m"].shape == (2, 4, 2)
    # Noise-free ranges map exactly; noise widens the errors; a seed repeats.
    assert np.abs(t["sd_m"][0]).max() < 1e-6 and t["sd_m"][1].min() > 0.01
    again = uwbkit.way_table22(seed=5, trials=40, sigma_rho_m=[0.0, 0.2])
    np.testing.assert_array_equal(again["sd_m"], t["sd_m"])
    with pytest.raises(ValueError, match="trials"):
        uwbkit.way_table22(trials=-1)


def test_scalability_study():
    t = uwbkit.scalability_study(seed=1, max_sim_tags=3, max_tags=100)
    schemes = set(t["scheme"])
    assert schemes == {"dtdoa", "utdoa", "twr"}
    sim = t["simulated"] == 1
    assert sim.any() and np.isfinite(t["rate_hz"][sim]).all() and np.isnan(t["rate_hz"][~sim]).all()
    # DTDoA's rate does not depend on the number of tags (tags only listen).
    d = np.array([s == "dtdoa" for s in t["scheme"]])
    assert np.ptp(t["analytic_rate_hz"][d]) == 0


def test_dtdoa_studies(scenario):
    u = uwbkit.dtdoa_uncertainty_study(scenario("lab-2.5.yaml"), seed=11, cycles=200)
    assert len(u["anchor"]) == u["propagation_sd_m"].shape[0] > 0
    assert (u["sim_clean_sd_m"] > 0).all() and isinstance(u["pass"], bool)
    d = uwbkit.dtdoa_delta_study(scenario("lab-2.5.yaml"), seed=3, cycles=50)
    assert len(d["case"]) == 6 and (d["fixes"] > 0).all()
    with pytest.raises(ValueError, match="cycles"):
        uwbkit.dtdoa_delta_study(scenario("lab-2.5.yaml"), cycles=0)


def test_follow_loop(scenario, tmp_path):
    # The leader-follower scenario, cut to 10 s.
    text = open(scenario("leader-follower.yaml")).read().replace("duration_s: 120", "duration_s: 10")
    path = tmp_path / "lf.yaml"
    path.write_text(text)
    r = uwbkit.follow_loop(str(path), seed=1)
    assert r["t"].shape[0] > 10 and r["uav_p"].shape == (r["t"].shape[0], 3)
    assert r["summary"]["n"] > 0 and np.isfinite(r["summary"]["track_rmse_m"])


def test_precondition_error_is_a_value_error():
    # A broken precondition of the C++ library (ParticleFilter::initialize: finite mean).
    with pytest.raises(uwbkit.PreconditionError, match="finite"):
        uwbkit.ParticleFilter(10, 1, mean=np.array([np.nan, 0, 0]), cov=np.eye(3))
    assert issubclass(uwbkit.PreconditionError, ValueError) and issubclass(uwbkit.InputError, ValueError)


def test_follow_and_swarm_tables():
    b = uwbkit.follow_baseline_study(seed=1, trials=130)
    assert b["baseline_m"].shape == (13,) and (b["nlls_usable"] > 0).all()
    assert b["lls_mean_error_m"][0] > b["lls_mean_error_m"][-1]  # a wider baseline helps
    bias = uwbkit.follow_bias_study(seed=1, trials=50)
    assert list(bias["bias_m"]) == [0.0, 0.05, 0.10, 0.15, 0.20]
    r = uwbkit.follow_repeats_study(seed=1, trials=20)
    assert list(r["fig38"]["n_rep"]) == [1, 25] and len(r["variants"]["name"]) == 15
    t = uwbkit.table35(seed=1, trials=4, epochs=5)
    assert set(t["part"]) == {"a", "b"} and (t["trials"] == 4).all()
    with pytest.raises(ValueError, match="trials"):
        uwbkit.follow_bias_study(trials=0)


def test_dtdoa_moving(scenario):
    m = uwbkit.dtdoa_moving_study(scenario("lab-2.5.yaml"), seed=3, cycles=50)
    assert len(m["channel"]) == 6 and set(m["channel"]) == {"ideal", "hanyang"}


def test_follow_tracking(scenario):
    t = uwbkit.follow_tracking_study(scenario("leader-follower.yaml"), leader="walker", runs=2, duration_s=12)
    assert t["steps"] > 0 and t["run_rmse_m"].shape == (2,) and np.isfinite(t["rmse_m"])
    with pytest.raises(ValueError, match="leader"):
        uwbkit.follow_tracking_study(scenario("leader-follower.yaml"), leader="nobody")
