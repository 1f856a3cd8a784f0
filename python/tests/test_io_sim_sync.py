"""Record files in and out, the simulator and the DTDoA engine (mirrors tests/io/jsonl_test.cpp,
csv_test.cpp, tests/sync/dtdoa_test.cpp)."""
import json

import numpy as np
import pytest

import uwbkit


def small_records():
    return {
        "range": {"t": np.array([0.0, 0.1]), "tag": ["T0", "T0"], "anchor": ["A0", "A1"],
                  "range_m": np.array([1.25, 2.5]), "sigma_m": np.array([0.1, np.nan])},
        "truth": {"t": np.array([0.05]), "id": ["T0"], "x": [1.0], "y": [2.0], "z": [0.5]},
        "rx": {"t": np.array([0.2]), "rx": ["T0"], "tx": ["A0"], "seq": np.array([7]),
               "tx_ticks": np.array([2**39 + 3]), "rx_ticks": np.array([12345]), "m_seq": np.array([6.0])},
        "position": {"t": np.array([0.3]), "id": ["T0"], "x": [1.0], "y": [2.0], "z": [0.5],
                     "cov": np.array([[0.01, 0, 0, 0.01, 0, 0.04]]), "status": ["ok"], "n_used": np.array([4])},
    }


@pytest.mark.parametrize("ext", ["jsonl"])
def test_write_read_round_trip(tmp_path, ext):
    path = tmp_path / f"walk.{ext}"
    uwbkit.write_records(str(path), small_records())
    back = uwbkit.read_records(str(path))
    assert sorted(back) == ["position", "range", "rx", "truth"]
    r = back["range"]
    np.testing.assert_array_equal(r["range_m"], [1.25, 2.5])
    assert r["sigma_m"][0] == 0.1 and np.isnan(r["sigma_m"][1]) and np.isnan(r["seq"]).all()
    assert back["rx"]["tx_ticks"][0] == 2**39 + 3 and back["rx"]["m_seq"][0] == 6.0
    np.testing.assert_array_equal(back["position"]["cov"], small_records()["position"]["cov"])
    # Time order across types in the file.
    ts = [json.loads(line)["t"] for line in path.read_text().splitlines()]
    assert ts == sorted(ts)


def test_csv_round_trip_one_type(tmp_path):
    path = tmp_path / "range.csv"
    uwbkit.write_records(str(path), {"range": small_records()["range"]})
    back = uwbkit.read_records(str(path))
    assert back["range"]["anchor"] == ["A0", "A1"]
    with pytest.raises(ValueError, match="one record type"):
        uwbkit.write_records(str(tmp_path / "x.csv"), small_records())


def test_record_errors_name_the_field(tmp_path):
    bad = small_records()
    del bad["range"]["range_m"]
    with pytest.raises(ValueError, match=r"^range\.range_m: missing column"):
        uwbkit.write_records(str(tmp_path / "a.jsonl"), bad)
    bad = small_records()
    bad["truth"]["speed"] = [1.0]
    with pytest.raises(ValueError, match=r"^truth\.speed: unknown field"):
        uwbkit.write_records(str(tmp_path / "a.jsonl"), bad)
    p = tmp_path / "b.jsonl"
    p.write_text('{"type": "range", "t": 0, "tag": "T", "anchor": "A", "range_m": "x"}\n')
    with pytest.raises(uwbkit.InputError) as e:
        uwbkit.read_records(str(p))
    assert e.value.field == "range_m" and e.value.line == 1 and "b.jsonl:1" in str(e.value)
    # Lenient: the bad line is skipped and counted in the reader's summary.
    p.write_text(p.read_text() + '{"type": "range", "t": 1, "tag": "T", "anchor": "A", "range_m": 2.0}\n')
    recs, summary = uwbkit.read_records(str(p), lenient=True, report=True)
    assert recs["range"]["range_m"].tolist() == [2.0] and "1 skipped" in summary, summary
    with pytest.raises(uwbkit.InputError, match="unknown extension"):
        uwbkit.read_records(str(tmp_path / "c.txt"))


def test_simulate_then_dtdoa(scenario):
    recs, site, stats = uwbkit.simulate(scenario("office-dtdoa.yaml"), seed=5, duration_s=2.0)
    assert "rx" in recs and "truth" in recs and stats["frames"] > 0
    assert len(site) >= 4 and "master" in site.roles
    out, counters = uwbkit.dtdoa(site, {"rx": recs["rx"]})
    pos = out["position"]
    assert counters["fixes"] == len(pos["t"]) > 0
    # Each fix against the truth of its tag nearest in time: decimetres, not metres.
    tr = recs["truth"]
    ids = np.asarray(tr["id"])
    err = []
    for t, i, x, y, z in zip(pos["t"], pos["id"], pos["x"], pos["y"], pos["z"]):
        k = np.flatnonzero(ids == i)
        j = k[np.argmin(np.abs(tr["t"][k] - t))]
        err.append(np.linalg.norm([x - tr["x"][j], y - tr["y"][j], z - tr["z"][j]]))
    assert np.median(err) < 0.5, np.median(err)


def test_site_and_bad_options(tmp_path):
    s = uwbkit.Site(["M", "A1", "A2", "A3"], np.eye(4, 3), roles=["master", "", "", ""])
    assert s.find("A2") == 2 and s.positions.shape == (4, 3)
    (tmp_path / "site.json").write_text(s.to_json())
    assert uwbkit.read_site(str(tmp_path / "site.json")).ids == s.ids
    with pytest.raises(ValueError, match="master"):
        uwbkit.dtdoa(s, {"rx": small_records()["rx"]}, master="nobody")
    with pytest.raises(ValueError, match="^ids: duplicate"):
        uwbkit.Site(["A", "A"], np.zeros((2, 3)))
