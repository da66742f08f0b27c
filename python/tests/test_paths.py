"""Paths other than the circle from Python (issue 52): the new [task] keys through
Scenario.from_dict, the path sampled as arrays, pieces.csv as Results.pieces."""

import pytest

import cpharness

PICK = "scenarios/pick.toml"


def test_a_line_from_a_dict_is_sampled_and_swept_with_its_pieces(root, tmp_path):
    base = cpharness.load(PICK).to_dict()
    base["task"] = {
        "path": "segments",
        "start_m": [0.55, 0.10, 0.42],
        "segments": [{"line": True, "to_m": [0.55, 0.10, 0.32]}, {"line": True, "to_m": [0.50, -0.05, 0.42]}],
        "blend_radius_m": 0.02,
        "speed_m_s": 0.03,
        "accel_m_s2": [0.1, 0.2],
        "tool_axis": "fixed",
        "teaching_points": 4,
    }
    base["sweep"] = {"methods": ["cp", "diffik"], "layouts": ["none"], "modes": ["kinematic"]}
    sc = cpharness.Scenario.from_dict(base)
    task = sc.task
    assert task["path"] == "segments" and task["radius_m"] is None and task["normal"] is None
    # The legs' 0.1 m and 0.187 m, less what the 20 mm blend cuts off the 122 deg turn (30 mm).
    legs = 0.1 + (0.05**2 + 0.15**2 + 0.1**2) ** 0.5
    assert legs - 0.031 < task["length_m"] < legs - 0.029
    np = pytest.importorskip("numpy")
    samples = sc.sample_path(n=400)
    x = np.asarray(samples["position_m"])
    v = np.asarray(samples["velocity_m_s"])
    t = np.asarray(samples["t_s"])
    assert x.shape == (400, 3) and np.asarray(samples["rotation"]).shape == (400, 3, 3)
    # Rest to rest, and the positions differentiate to the velocities.
    assert np.linalg.norm(v[0]) == 0.0 and np.linalg.norm(v[-1]) < 1e-12
    numeric = np.gradient(x, t, axis=0)
    assert np.max(np.abs(numeric[5:-5] - v[5:-5])) < 2e-3
    results = cpharness.sweep(sc, out=tmp_path / "out")
    runs = results.runs
    assert set(runs["path"]) == {"segments"} and set(runs["accel_m_s2"]) == {0.1, 0.2}
    pieces = results.pieces
    assert list(pieces["kind"][:3]) == ["line", "blend", "line"]
    assert len(pieces) == 3 * len(runs)


def test_a_bad_path_from_a_dict_names_its_key(root):
    base = cpharness.load(PICK).to_dict()
    base["task"] = {"path": "line", "from_m": [0.5, 0, 0.3], "to_m": [0.5, 0.1, 0.3], "speed_m_s": 0.02}
    with pytest.raises(cpharness.HarnessError, match=r"\[task\] accel_m_s2: missing"):
        cpharness.Scenario.from_dict(base)
