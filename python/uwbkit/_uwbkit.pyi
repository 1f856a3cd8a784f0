"""uwbkit: ultra-wideband positioning (the C++ library's Python face).

This stub is the one source of the module's documentation: the build turns its docstrings into
the extension's own (python/stub_docs.py), so help(uwbkit.multilaterate) and this file agree.

Conventions: arrays are numpy float64, one row per problem, C order (other layouts and dtypes are
converted; a C-contiguous float64 array is read in place). Positions are site-frame metres
(`p_world`). A solver status is an int8 code per row: STATUS_NAMES[code] is its name ("ok",
"max-iterations", "degenerate-geometry", "too-few-measurements", "diverged", "invalid-input",
"stalled", "inconsistent", "not-rigid", "ambiguous-flip"); usable(status) is true for ok and max-iterations. A result is never
NaN: an unsolved row has the anchors' centroid and a zero covariance. Bad arguments raise
ValueError / TypeError whose message starts with the argument's name; bad files raise InputError.
"""
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
I8 = npt.NDArray[np.int8]
Records = Dict[str, Dict[str, Any]]

STATUS_NAMES: Tuple[str, ...]

class InputError(ValueError):
    """Bad external input (a record, site or scenario file): the message is
    "file:line: field: rule"; attributes file, line (1-based, 0 for the whole file), field, rule
    and kind (a short category such as "non-finite" or "unknown-field", docs/formats.md)."""
    file: str
    line: int
    field: str
    rule: str
    kind: str

class PreconditionError(ValueError):
    """A documented precondition of the C++ library was broken (an argument outside its
    domain that the binding did not check first); the message names the check."""

def usable(status: ArrayLike) -> npt.NDArray[np.bool_]:
    """True where a status code's estimate may be used: ok and max-iterations (not stalled,
    not inconsistent). Same shape as `status`."""

class Site:
    """The anchors of a site: ids, positions (m, 3) in metres, optional roles ("master")."""
    def __init__(self, ids: Sequence[str], positions: ArrayLike, roles: Optional[Sequence[str]] = None) -> None:
        """A site from anchor ids, their positions (m, 3) [m] and optional roles (one per id,
        "" for none). Ids must be unique."""
    @property
    def ids(self) -> List[str]:
        """Anchor ids in site order."""
    @property
    def positions(self) -> F64:
        """Anchor positions (m, 3) [m], a copy."""
    @property
    def roles(self) -> List[str]:
        """Anchor roles ("" where none)."""
    def find(self, id: str) -> int:
        """Index of the anchor `id`, or -1."""
    def to_json(self) -> str:
        """The site as a site file (JSON; docs/formats.md)."""
    def __len__(self) -> int:
        """Number of anchors."""

def read_site(path: Union[str, PathLike]) -> Site:
    """Reads a site file ({"anchors": [{"id", "x", "y", "z", ...}]}); InputError naming the
    line and field on a bad one."""

def read_records(path: Union[str, PathLike], lenient: bool = False, report: bool = False) -> Records:
    """Reads a record file by its extension: .jsonl (also .json, .ndjson: any record types) or
    .csv (one type, from the file name: range.csv, walk.range.csv).

    Returns {type: {field: column}} with one entry per record type present. Numbers are float64
    arrays, integers int64 arrays, ids lists of str; an absent optional number is NaN (optional
    integers such as seq or tx3 are float64: exact below 2**53). imu vectors are (n, 3),
    position cov (n, 6) in record order xx, xy, xz, yy, yz, zz, cir re/im/mag lists of arrays,
    rx payload fields extra float64 columns. Strict by default (InputError at the first bad
    line); lenient=True skips bad lines and counts them. report=True returns (records, summary)
    with the reader's one-line summary.

    Example:
        recs = uwbkit.read_records("walk.jsonl")
        r = recs["range"]; r["range_m"][r["anchor"] == "A0"]
    """

def write_records(path: Union[str, PathLike], records: Records) -> None:
    """Writes records given as read_records returns them ({type: {field: column}}) to `path`
    by its extension: .jsonl (every type, merged in time order) or .csv (one type only).
    A missing required column, an unknown field, a non-finite required number or a column of
    the wrong length is a ValueError naming "type.field"."""

def multilaterate(anchors: ArrayLike, ranges: ArrayLike, sigma: ArrayLike = 0.1, dim: int = 3,
                  known_height_m: Optional[float] = None, solver: str = "gn",
                  max_iterations: int = 20) -> Tuple[F64, F64, I8]:
    """Position from ranges to known anchors, one problem per row (thesis eqs. (3.3)-(3.5),
    (3.11)-(3.13)).

    anchors: (m, 3) shared by every row, or (n, m, 3) one set per row [m].
    ranges: (n, m) [m]; NaN where an anchor was not heard.
    sigma: range standard deviation [m]: a scalar, (m,) per anchor or (n, m) per range.
    dim: 3 solves x, y, z; 2 solves x, y (planar, or z fixed at known_height_m).
    solver: "gn" Gauss-Newton from the linear start (default), "lm" Levenberg-Marquardt,
        "lls" linear LS (3.4), "wls" weighted linear LS (3.11).
    Returns (p_world (n, 3), cov (n, 3, 3) [m^2], status (n,) int8 codes of STATUS_NAMES).
    The covariance is (J^T W J)^-1 at the estimate, zero where the status is not usable.
    The solves run in C++ with the GIL released.

    Example:
        p, cov, status = uwbkit.multilaterate(anchors, ranges, sigma=0.1)
        good = uwbkit.usable(status)
    """

def solve_tdoa(anchors: ArrayLike, ddiff: ArrayLike, reference: int = 0, sigma: ArrayLike = 0.1,
               dim: int = 3, known_height_m: Optional[float] = None,
               max_iterations: int = 20) -> Tuple[F64, F64, I8]:
    """Position from range differences (TDoA) against one reference anchor, one problem per
    row: Chan's closed form, then Gauss-Newton with the correlated covariance of differences
    that share the reference.

    anchors: (m, 3) [m]. ddiff: (n, m), ddiff[k, j] = d(p_k, anchor j) - d(p_k, anchor
    reference) [m]; the reference's column is ignored; NaN where missing. sigma: per-anchor
    arrival sigma [m], scalar or (m,). Returns (p_world (n, 3), cov (n, 3, 3), status (n,))."""

def dop(anchors: ArrayLike, points: ArrayLike, kind: str = "range", dim: int = 3,
        known_height_m: Optional[float] = None) -> Tuple[F64, I8]:
    """Dilution of precision at points (thesis eqs. (3.7)-(3.9)): returns ((n, 4) columns hdop,
    vdop, pdop, gdop, status (n,)). kind "range" (ranging; gdop == pdop) or "tdoa" (a clock
    column: gdop includes it). points (n, 3) [m]."""

def crlb(anchors: ArrayLike, points: ArrayLike, sigma: Optional[ArrayLike] = None,
         kind: str = "range", dim: int = 3,
         known_height_m: Optional[float] = None) -> Tuple[F64, I8]:
    """Cramer-Rao lower bound of the position at points: ((n, 3, 3) [m^2], status (n,)).
    sigma: per-anchor range (or arrival, for "tdoa") sigma [m], scalar or (m,); None: 1."""

def dop_map(anchors: ArrayLike, x_range: Tuple[float, float], y_range: Tuple[float, float],
            step: float, z: float = 0.0, kind: str = "range", sigma: Optional[ArrayLike] = None,
            dim: int = 3, known_height_m: Optional[float] = None) -> Dict[str, Any]:
    """A planning map over a grid at height z: {"x": (nx,), "y": (ny,), and (ny, nx) grids
    "hdop", "vdop", "pdop", "gdop", "crlb_rms_m" (sqrt(trace CRLB) with the given sigma),
    "status"}. Grid from min to max (inclusive where the step lands).

    Example:
        m = uwbkit.dop_map(anchors, (0, 20), (0, 10), 0.25, z=1.0)
        plt.pcolormesh(m["x"], m["y"], m["pdop"])
    """

def classical_mds(ranges: ArrayLike, dim: int = 2,
                  weights: Optional[ArrayLike] = None) -> Tuple[F64, float, int]:
    """Classical (Torgerson) MDS of an (n, n) range matrix (thesis eqs. (2.3)-(2.7)): returns
    (points (n, dim) centred, up to an isometry; raw stress [m^2]; status code). With weights
    (n, n; 0 = missing link) the missing ranges are completed by shortest paths first."""

def smacof(ranges: ArrayLike, dim: int = 2, weights: Optional[ArrayLike] = None,
           init: Optional[ArrayLike] = None, max_iterations: int = 300, restarts: int = 8,
           seed: int = 1, check_rigidity: bool = True) -> Tuple[F64, float, int, int]:
    """Metric MDS by stress majorization over the present links (weights (n, n), 0 = missing;
    a missing link's range may be NaN). Starts from init (n, dim) or the classical solution;
    with missing links also from `restarts` seeded random starts. Returns (points (n, dim),
    raw stress [m^2], iterations, status code)."""

def procrustes(src: ArrayLike, dst: ArrayLike, weights: Optional[ArrayLike] = None,
               allow_reflection: bool = False) -> Tuple[F64, F64, float, int]:
    """Rigid alignment of src onto dst (both (n, 2) or (n, 3), row i matching row i): the R,
    t minimising sum w_i |dst_i - (R src_i + t)|^2 (thesis eq. (2.11); allow_reflection for
    MDS maps, which carry an arbitrary flip). Returns (R (d, d), t (d,), weighted RMS residual
    [m], status code); aligned = src @ R.T + t."""

class KalmanFilter:
    """Constant-velocity extended Kalman filter in 3-D: state [x, y, z, vx, vy, vz], white
    acceleration of density q_m2ps3 [m^2/s^3] (exact discretisation), chi-square gate with the
    re-open rule (docs/filters.md). Each call is one library step and returns its status name."""
    def __init__(self, x0: ArrayLike, P0: ArrayLike, q_m2ps3: float = 1.0,
                 gate_probability: float = 0.999, gate: bool = True) -> None:
        """Starts at state x0 (6,) with covariance P0 (6, 6)."""
    def predict(self, dt_s: float) -> str:
        """Time update over dt_s [s]: "ok" or "invalid-input"."""
    def update_position(self, z: ArrayLike, cov: ArrayLike) -> str:
        """A position fix z (3,) with covariance cov (3, 3) [m^2]: "accepted", "gated",
        "reopened", "degenerate-innovation" or "invalid-input"."""
    def update_range(self, anchor: ArrayLike, range_m: float, sigma_m: float = 0.1,
                     height_m: float = 0.0) -> str:
        """A two-way range to anchor (3,) with sigma_m [m] (EKF linearised at the prior);
        status names as update_position. height_m: the tag's fixed z (2-D filter only)."""
    @property
    def x(self) -> F64:
        """The state (6,), a copy."""
    @property
    def P(self) -> F64:
        """The state covariance (6, 6), a copy."""

class KalmanFilter2D:
    """KalmanFilter in the plane: state [x, y, vx, vy]; z (2,), cov (2, 2)."""
    def __init__(self, x0: ArrayLike, P0: ArrayLike, q_m2ps3: float = 1.0,
                 gate_probability: float = 0.999, gate: bool = True) -> None:
        """Starts at state x0 (4,) with covariance P0 (4, 4)."""
    def predict(self, dt_s: float) -> str:
        """Time update over dt_s [s]: "ok" or "invalid-input"."""
    def update_position(self, z: ArrayLike, cov: ArrayLike) -> str:
        """A position fix z (2,) with covariance cov (2, 2) [m^2]; status name."""
    def update_range(self, anchor: ArrayLike, range_m: float, sigma_m: float = 0.1,
                     height_m: float = 0.0) -> str:
        """A range to anchor (3,) from the tag at fixed height height_m [m]; status name."""
    @property
    def x(self) -> F64:
        """The state (4,), a copy."""
    @property
    def P(self) -> F64:
        """The state covariance (4, 4), a copy."""

class ParticleFilter:
    """Sequential importance resampling over 3-D positions (thesis 2.4.1): particles move by
    the random walk (2.27) and are weighted by the Gaussian likelihood of ranges (2.28); log
    weights, a collapse guard and systematic resampling below resample_threshold * n ESS.
    Seeded: a run repeats from its seed."""
    def __init__(self, particles: int, seed: int, mean: ArrayLike, cov: ArrayLike,
                 resample_threshold: float = 0.5) -> None:
        """`particles` draws from N(mean (3,), cov (3, 3))."""
    def predict(self, dt_s: float, sigma_mps: float) -> None:
        """Random walk: every particle moves by N(0, (sigma_mps^2 dt_s) I)."""
    def update_ranges(self, anchors: ArrayLike, ranges: ArrayLike, sigma_m: float = 0.1) -> Dict[str, Any]:
        """Weights by the ranges (m,) to anchors (m, 3) (NaN: not heard). Returns {"status":
        "updated" | "resampled" | "collapse-flattened" | "collapse-reinitialised", "ess",
        "log_evidence", "invalid_likelihoods"}."""
    @property
    def mean(self) -> F64:
        """Weighted mean (3,)."""
    @property
    def covariance(self) -> F64:
        """Weighted covariance (3, 3)."""
    @property
    def particles(self) -> F64:
        """The particles (n, 3), a copy."""
    @property
    def weights(self) -> F64:
        """The normalised weights (n,), a copy."""
    @property
    def ess(self) -> float:
        """Effective sample size 1 / sum w^2."""

def dtdoa(site: Union[Site, str, PathLike], records: Records, master: Optional[str] = None,
          emit_tdoa: bool = False, track: bool = False, dim: int = 3,
          known_height_m: Optional[float] = None) -> Tuple[Records, Dict[str, int]]:
    """The DTDoA engine (thesis 2.5; docs/dtdoa.md) over rx records: every tag's pipeline
    (clock sync from the anchors' relays, eq. (2.46) differences, TDoA solve, gates) on the
    records' "rx" columns (other types are ignored). Returns (records with "position" (and
    "tdoa" with emit_tdoa), counters {"frames", "cycles", "differences", "fixes",
    "rejected_fixes", "too_few"}). master: the master's id (default: the site's anchor with
    role master). track: the optional constant-velocity tracking filter.

    Example:
        recs, site, _ = uwbkit.simulate("scenarios/office-dtdoa.yaml", duration_s=5)
        out, counters = uwbkit.dtdoa(site, recs)
    """

def simulate(scenario: Union[str, PathLike], seed: Optional[int] = None,
             duration_s: Optional[float] = None) -> Tuple[Records, Site, Dict[str, int]]:
    """Runs a scenario file (YAML, docs/scenarios.md) through the radio simulator: returns
    (every record it writes, truth included, as columns; the site of its fixed anchors with
    the master marked; counters of frames, receptions and losses). seed and duration_s
    override the file's."""

def table35_infra_error(mu_eta_m: float = 0.0, sigma_eta_m: float = 0.1, seed: int = 1,
                        trials: int = 1000) -> Dict[str, Any]:
    """Thesis Table 3.5 (a), uncertain infrastructure positions: the ground entity's DTDoA fix
    error per trial with the UAVs' broadcast positions drawn N(mu_eta [1, 1], sigma_eta^2 I).
    Returns {"ground_error_m": (trials, 2), "status": (trials,)}; trial k draws from its own
    seeded stream."""

def table35_ranging(mu_rho_m: float = 0.0, sigma_rho_m: float = 0.1, seed: int = 1,
                    trials: int = 100, epochs: int = 60) -> Dict[str, Any]:
    """Thesis Table 3.5 (b), uncertain ranges: a swarm mission with ranging errors
    N(mu_rho, sigma_rho^2) for `epochs` epochs. Returns {"uav_error_m": (trials, q, 2),
    "ground_error_m": (trials, 2), "ground_status", "infra_status", "swaps"} at the last epoch."""

def follow_loop(scenario: Union[str, PathLike], seed: Optional[int] = None,
                t_from: float = 0.0) -> Dict[str, Any]:
    """The closed leader-follower loop of thesis 3.1 on a scenario (e.g.
    scenarios/leader-follower.yaml): per step "t", "uav_p" (n, 3), "leader_p" (n, 3),
    "uav_p_leader" (KF estimate in the UAV frame, (n, 2)), "true_uav_p_leader",
    "fix_uav_p_leader", "fix_status", "tracking", "true_distance_m", and "summary" (n,
    track_rmse_m, track_p95_m, fix_rmse_m, distance_mean_m, stopped_fraction over t >= t_from)."""

def way_table22(seed: int = 1, trials: int = 1000,
                sigma_rho_m: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """Thesis Table 2.2 (WAY, section 2.2.3; docs/studies.md): `trials` random layouts of four
    static nodes and a walking node 0 per sigma_rho (default 0, 0.1, 0.2, 0.3, 0.4 m), mapped by
    WAY and scored in node 0's frame. Returns one row per sigma_rho as columns: "sigma_rho_m",
    "trials", "usable", "wrong_flip", "degenerate", "no_turn" (n,), "mu_m" and "sd_m" (n, 4, 2:
    per static node, along s and u [m]), "frame_rms_m" (n, 4). The same table as
    `uwbkit study way-montecarlo --seed S --trials N`."""

def scalability_study(seed: int = 1, max_sim_tags: int = 10000, max_tags: float = 1e6,
                      blink_rate_hz: float = 10.0) -> Dict[str, Any]:
    """Channel capacity of DTDoA, UTDoA and TWR (thesis 2.5.3; docs/studies.md): the analytic
    laws for N tags up to max_tags and the simulated rate and airtime for N up to max_sim_tags.
    Columns, one row per N and scheme: "n_tags", "scheme" (list of "dtdoa", "utdoa", "twr"),
    "simulated" (0/1), "rate_hz", "min_tag_rate_hz", "occupancy" (NaN where not simulated),
    "analytic_rate_hz", "analytic_occupancy", "frames", "collisions". As
    `uwbkit study scalability`."""

def dtdoa_uncertainty_study(scenario: Union[str, PathLike], seed: int = 1, cycles: int = 5000,
                            tolerance: float = 0.25) -> Dict[str, Any]:
    """Thesis Tables 2.8 and 2.9 (docs/studies.md): per anchor, the DTDoA difference's sd in a
    clean simulation against the propagated uncertainty model (sync/dtdoa_uncertainty.hpp) on a
    DTDoA scenario (e.g. scenarios/lab-2.5.yaml; its tags are replaced by the test points).
    Columns: "anchor" (list), "sim_clean_sd_m", "propagation_sd_m", "deviation" (relative),
    "thesis_247_sd_m", "sim_hanyang_sd_m", "hanyang_bias_m", "crlb_m2", "n_clean"; and "pass"
    (every |deviation| <= tolerance). As `uwbkit study dtdoa-uncertainty`."""

def dtdoa_delta_study(scenario: Union[str, PathLike], seed: int = 1,
                      cycles: int = 5000) -> Dict[str, Any]:
    """The DTDoA slot-length study (docs/studies.md): fix errors with 3 ms and 16 ms slots on a
    clean channel, the Hanyang channel and with a clock skew walk. Columns, six rows: "case"
    (list), "slot_s", "skew_walk_ppm", "fixes", "sd_x_m", "sd_y_m", "p50_m", "p99_m" (2-D error
    quantiles, type 7). As `uwbkit study dtdoa-delta`."""

def follow_baseline_study(seed: int = 1, trials: int = 52000, height_m: float = 1.5,
                          min_distance_m: float = 2.0, max_distance_m: float = 4.0) -> Dict[str, Any]:
    """Thesis Fig. 3.6 (docs/studies.md): the leader fix's error against the anchor baseline b
    (13 values 0.1-0.5 m, the trials split over them), LLS (3.4) and NLLS (3.5) on the same draws.
    Columns, one row per b: "baseline_m", and per estimator ("lls_", "nlls_") "trials", "usable",
    "mean_error_m", "rms_error_m", "p50_m", "p95_m", "r_xx_m2", "r_xy_m2", "r_yy_m2"; and the
    checks "mean_decreases", "nlls_below_lls". As `uwbkit study follow-baseline`."""

def follow_bias_study(seed: int = 1, trials: int = 4000, baseline_m: float = 0.2,
                      height_m: float = 1.5, min_distance_m: float = 2.0,
                      max_distance_m: float = 4.0) -> Dict[str, Any]:
    """Thesis Fig. 3.7: the leader fix's error with an uncompensated bias beta = 0-20 cm on every
    radio, `trials` per bias. Columns "bias_m" and the per-estimator columns of
    follow_baseline_study. As `uwbkit study follow-bias`."""

def follow_repeats_study(seed: int = 1, trials: int = 4000, baseline_m: float = 0.2,
                         height_m: float = 1.5, min_distance_m: float = 2.0,
                         max_distance_m: float = 4.0) -> Dict[str, Any]:
    """Thesis Fig. 3.8 and the Kalman filter's R: {"fig38": columns for N_rep 1 and 25 ("n_rep"
    and the per-estimator columns of follow_baseline_study), "variants": the 15 "what gives the
    thesis's R" cases ("name", "n_rep", "nlls_..." columns), "trace_ratio" (NLLS trace R at
    N_rep 1 over 25), "thesis_distance_m"}. As `uwbkit study follow-repeats`."""

def table35(seed: int = 1, trials: int = 5000, epochs: int = 60) -> Dict[str, Any]:
    """Thesis Table 3.5 whole (docs/swarm.md): its 16 cases, (a) uncertain infrastructure
    positions and (b) uncertain ranges. Columns, one row per case and entity: "part" ("a"/"b"),
    "entity" ("T" or "p1".."p6"), "mu_mm", "sigma_mm", "usable", "trials", "mean_x_mm",
    "mean_y_mm", "sd_x_mm", "sd_y_mm"; and the checks "bias_moves_fix", "precision_unchanged",
    "wider_with_sigma_rho". As `uwbkit study swarm-montecarlo`."""

def dtdoa_moving_study(scenario: Union[str, PathLike], seed: int = 1,
                       cycles: int = 5000) -> Dict[str, Any]:
    """Thesis Table 2.10 (docs/studies.md): a moving tag's DTDoA fix error against its truth at
    the cycle's first reception, their mean and its last, for the ideal and the Hanyang channel
    by direction of travel. Columns, six rows: "channel", "direction", "fixes", "first_mu_x_m",
    "mean_mu_x_m", "last_mu_x_m", "sd_x_m", "sd_y_m". As `uwbkit study dtdoa-moving`."""

def follow_tracking_study(scenario: Union[str, PathLike], leader: str = "path", seed: int = 1,
                          runs: int = 8, duration_s: float = 120.0) -> Dict[str, Any]:
    """Thesis Fig. 3.10 (docs/studies.md): the closed leader-follower loop's KF tracking error,
    `runs` runs with seeds seed, seed + 1, ... of one leader: "path" (the scenario's), "walker"
    or "walker-retreat" (a random walker, the UAV retreating when it comes closer). Returns
    {"steps", "mean_m", "sd_m" (per axis), "rmse_m", "p95_m", "distance_mean_m",
    "distance_p5_m", "distance_p95_m", "run_rmse_m" (runs,)}. One row of
    `uwbkit study follow-tracking`, which runs the three leaders."""
