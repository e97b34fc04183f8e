"""fulcrum.io: the system configuration file and JIGSAWS recordings into arrays."""
import numpy as np
import pytest

import fulcrum
from fulcrum import io
from fulcrum import kinematics as k


def test_system_config_round_trip_and_the_shipped_file(source_dir):
    c = k.SystemConfig.paper_default()
    text = io.system_config_json(c)
    back = io.parse_system_config(text, "back.json")
    for a, b in zip(back.arms, c.arms):  # every number equal; poses through degrees to rounding
        assert a.name == b.name and a.tool == b.tool
        assert np.abs(a.T_world_base - b.T_world_base).max() < 1e-15
        assert np.array_equal(a.port_axis, b.port_axis) and np.array_equal(a.home[0], b.home[0])
        assert a.robot.name == b.robot.name and np.array_equal(a.robot.rated_speed, b.robot.rated_speed)
    shipped = io.load_system_config(str(source_dir / "examples/config/four_arm_gantry.json"))
    assert [a.name for a in shipped.arms] == [a.name for a in c.arms]
    for a, b in zip(shipped.arms, c.arms):
        assert np.abs(a.T_world_base - b.T_world_base).max() < 1e-15
        assert np.array_equal(a.trocar.fulcrum, b.trocar.fulcrum)


def test_system_config_errors_name_file_line_and_field():
    with pytest.raises(fulcrum.InvalidInput) as e:
        io.parse_system_config('{"format": "fulcrum-system", "version": 2, "arms": []}', "g.json")
    assert str(e.value).startswith("g.json:1:") and "version" in str(e.value)
    with pytest.raises(fulcrum.InvalidInput):
        io.load_system_config("/nonexistent/gantry.json")


def write_jigsaws(path, frames):
    rows = []
    for f in range(frames):
        row = []
        for block in range(4):
            pos = [0.01 * f, 0.001 * block, 0.1]
            R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
            row += pos + R + [0.0, 0.0, 0.0] + [0.0, 0.0, 0.0] + [0.1 * block]
        rows.append(" ".join(f"{v:.6f}" for v in row))
    path.write_text("\n".join(rows) + "\n")


def test_jigsaws_kinematics_and_transcription(tmp_path):
    kin = tmp_path / "Knot_Tying_B001.txt"
    write_jigsaws(kin, 40)
    d = io.read_jigsaws_kinematics(str(kin))
    assert d["time"].shape == (40,) and d["rate"] == 30.0
    sl = d["slave_left"]
    assert sl["position"].shape == (40, 3) and sl["rotation"].shape == (40, 3, 3) and sl["gripper"].shape == (40,)
    assert sl["position"][10, 0] == pytest.approx(0.1)
    assert d["slave_right"]["gripper"][0] == pytest.approx(0.3)
    tr = tmp_path / "Knot_Tying_B001.transcription.txt"
    tr.write_text("1 20 G1\n21 40 G12\n")
    assert io.read_jigsaws_transcription(str(tr), "Knot_Tying") == [(1, 20, "G1"), (21, 40, "G12")]
    tr.write_text("1 20 G5\n")
    with pytest.raises(fulcrum.InvalidInput, match="G5 is not a gesture of Knot_Tying"):
        io.read_jigsaws_transcription(str(tr), "Knot_Tying")
    bad = tmp_path / "bad.txt"
    bad.write_text("1 2 3\n")
    with pytest.raises(fulcrum.InvalidInput, match=r"bad.txt:1"):
        io.read_jigsaws_kinematics(str(bad))


def test_real_jigsaws_recordings_when_present(source_dir):
    folder = source_dir.parent / "shared/data/jigsaws/Knot_Tying"
    if not (folder / "transcriptions").exists():
        pytest.skip(f"{folder} not found: the real JIGSAWS recordings are outside this checkout")
    trials = io.find_jigsaws_trials(str(folder))
    assert len(trials) >= 4 and {t["subject"] for t in trials} >= {"B", "C", "D", "E"}
    t = trials[0]
    d = io.read_jigsaws_kinematics(t["kinematics"])
    g = io.read_jigsaws_transcription(t["transcription"], t["task"])
    n = d["time"].shape[0]
    assert g[-1][1] <= n and np.isfinite(d["slave_left"]["position"]).all()
