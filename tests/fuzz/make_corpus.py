#!/usr/bin/env python3
"""Writes the hand-made regression inputs of issue 23 into corpus/<target>/ (run once; the files are
checked in). Seeds from the shipped files are copied too. Inputs found by libFuzzer are added to the
same directories by scripts/fuzz.sh --merge."""
import json, os, shutil, struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
C = os.path.join(HERE, "corpus")


def put(target, name, data):
    d = os.path.join(C, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def seed(target, path):
    put(target, "seed_" + os.path.basename(path), open(os.path.join(ROOT, path), "rb").read())


# ---- task files ------------------------------------------------------------------------------------
seed("task_file", "examples/knot_tying/knot_tying.task.json")
seed("task_file", "examples/knot_tying/demonstration.task.json")
good_task = {"format": "fulcrum-task", "version": 1, "name": "t",
             "tasklets": [{"name": "a", "kind": "linear", "track": "left", "duration": [1, 2]},
                          {"name": "b", "kind": "force", "track": "right", "duration": [1, "inf"]}],
             "relations": ["a < b"]}
T = json.dumps(good_task)
put("task_file", "f1_number_overflow", T.replace('[1, 2]', '[1e400, 2]'))
put("task_file", "f1_format_number", T.replace('"fulcrum-task"', '7'))
put("task_file", "f1_name_array", T.replace('"name": "t"', '"name": [1]'))
put("task_file", "f1_kind_number", T.replace('"kind": "linear"', '"kind": 1'))
put("task_file", "f1_track_array", T.replace('"track": "left"', '"track": ["left"]'))
put("task_file", "f1_reference_number", T.replace('"track": "left",', '"track": "left", "reference": 3,'))
put("task_file", "f2_nested_100k_pre", T[:-1] + ', "pre": ' + "[" * 100000 + "]" * 100000 + "}")
put("task_file", "f2_nested_relation", T.replace('"a < b"', "[" * 50000 + "]" * 50000))
put("task_file", "f4_planner_12_on_one_track",
    json.dumps({"format": "fulcrum-task", "version": 1, "tasklets": [
        {"name": "t%d" % i, "kind": "linear", "track": "left", "duration": [1 + 0.1 * i, 9]} for i in range(12)]}))
put("task_file", "f4_planner_12_written_exclusions",
    json.dumps({"format": "fulcrum-task", "version": 1, "tasklets": [
        {"name": "t%d" % i, "kind": "linear", "track": "tr%d" % i, "duration": [1 + 0.1 * i, 9]} for i in range(12)],
        "relations": ["t%d != t%d" % (a, b) for a in range(12) for b in range(a + 1, 12)]}))
put("task_file", "f8_version_wraps", T.replace('"version": 1', '"version": 4294967297'))
put("task_file", "f8_version_float", T.replace('"version": 1', '"version": 1.0'))
put("task_file", "f9_long_relation", T.replace('"a < b"', '"a < ' + "x" * 100000 + '"'))
put("task_file", "duplicate_key", T.replace('"name": "t",', '"name": "t", "name": "u",'))
put("task_file", "invalid_utf8", T.replace('"name": "t"', '"name": "\xff"').encode("latin-1"))
put("task_file", "truncated", T[: len(T) // 2])
put("task_file", "empty", "")

# ---- system configuration --------------------------------------------------------------------------
seed("system_config", "examples/config/four_arm_gantry.json")
S = open(os.path.join(ROOT, "examples/config/four_arm_gantry.json")).read()
put("system_config", "f1_number_overflow", S.replace('"fulcrum": [', '"fulcrum": [1e400, ', 1))
put("system_config", "f1_name_number", S.replace('"name": "left"', '"name": 5', 1))
put("system_config", "f2_nested", S.replace('"arms":', '"x": ' + "{" * 1000 + ', "arms":', 1))
put("system_config", "f8_version_wraps", S.replace('"version": 1', '"version": 4294967297', 1))
put("system_config", "f9_no_endoscope", S.replace('"endoscope"', '"instrument"'))
put("system_config", "truncated", S[: len(S) // 3])

# ---- knowledge base --------------------------------------------------------------------------------
R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
kb = {"format": "fulcrum-knowledge", "version": 1,
      "general": {"limits": {"linear_velocity": 0.1, "linear_acceleration": 0.5, "linear_jerk": 5,
                             "angular_velocity": 1, "angular_acceleration": 5, "angular_jerk": "inf"},
                  "force_factor": 1.5, "min_force_threshold": 0.5, "rate": 100, "blend": 0.2, "hold": 0.3},
      "task": {"format": "fulcrum-task", "version": 1, "name": "k",
               "tasklets": [{"name": "a", "kind": "linear", "track": "left", "duration": [0.5, "inf"]}],
               "relations": []},
      "anchor": "site",
      "primitives": [{"tasklet": "a", "track": "left", "kind": "linear", "duration": 1.0, "gripper": "open",
                      "start": {"R": R, "p": [0, 0, 0]}, "end": {"R": R, "p": [0.01, 0, 0]}, "fit_rms": 0.0}]}
K = json.dumps(kb)
put("knowledge_base", "seed_minimal", K)
put("knowledge_base", "f1_number_overflow", K.replace('"rate": 100', '"rate": 1e400'))
put("knowledge_base", "f1_task_kind_number", K.replace('"kind": "linear", "track": "left", "duration": [0.5',
                                                       '"kind": 3, "track": "left", "duration": [0.5'))
put("knowledge_base", "f3_nested_20k_ignored_key", K[:-1] + ', "ignored": ' + "[" * 20000 + "]" * 20000 + "}")
put("knowledge_base", "f7_rate_1e308", K.replace('"rate": 100', '"rate": 1e308'))
put("knowledge_base", "f7_rate_1e9", K.replace('"rate": 100', '"rate": 1e9'))
put("knowledge_base", "f7_duration_1e300", K.replace('"duration": 1.0', '"duration": 1e300'))
put("knowledge_base", "f8_all_limits_inf", K.replace('0.1, "linear_acceleration": 0.5', '"inf", "linear_acceleration": "inf"')
    .replace('"angular_velocity": 1, "angular_acceleration": 5', '"angular_velocity": "inf", "angular_acceleration": "inf"'))
put("knowledge_base", "f8_duration_zero", K.replace('"duration": 1.0', '"duration": 0'))
put("knowledge_base", "f8_duration_negative", K.replace('"duration": 1.0', '"duration": -1'))
put("knowledge_base", "f8_force_factor_negative", K.replace('"force_factor": 1.5', '"force_factor": -1.5'))
put("knowledge_base", "f8_version_wraps", K.replace('"version": 1, "general"', '"version": 4294967297, "general"'))
put("knowledge_base", "f9_limit_300_digits", K.replace('"linear_velocity": 0.1', '"linear_velocity": -' + "9" * 300))
planar = json.loads(K)
planar["task"]["tasklets"][0]["kind"] = "2d"
p0 = planar["primitives"][0]
p0["kind"] = "2d"
p0["waypoints"] = [[0, 0, 0], [0.005, 0.002, 0], [0.01, 0, 0]]
p0["plane"] = {"origin": [0, 0, 0], "x": [1, 0.5, 0], "y": [0, 1, 0]}
put("knowledge_base", "f8_plane_not_orthonormal", json.dumps(planar))
p0["plane"] = {"origin": [0, 0, 0], "x": [1, 0, 0], "y": [0, 1, 0]}
put("knowledge_base", "seed_planar", json.dumps(planar))

# ---- boundary scorer -------------------------------------------------------------------------------
seed("boundary_scorer", "data/skill/jigsaws_boundary_scorer.json")
B = open(os.path.join(ROOT, "data/skill/jigsaws_boundary_scorer.json")).read()
put("boundary_scorer", "nested", "[" * 100000)
put("boundary_scorer", "number_overflow", B.replace('"threshold":', '"threshold": 1e400, "t2":', 1))

# ---- demonstration CSV -----------------------------------------------------------------------------
H = "# fulcrum demonstration v1\narm,t,x,y,z,qw,qx,qy,qz,jaw\n"
put("demonstration_csv", "seed_two_arms", H + "left,0,0.01,0,0.08,1,0,0,0,0.6\nright,0,0,0,0,1,0,0,0,0.5\n"
    "left,0.1,0.011,0,0.08,1,0,0,0,0.6\n")
put("demonstration_csv", "f8_hash_arm_name", H + " #left,0,0,0,0,1,0,0,0,0.5\n")
put("demonstration_csv", "f9_long_field", H + "left,0," + "1" * 100000 + ",0,0,1,0,0,0,0.5\n")
put("demonstration_csv", "many_fields", H + "left" + ",0" * 100000 + "\n")

# ---- JIGSAWS ---------------------------------------------------------------------------------------
row = " ".join(["0.1"] * 3 + ["1", "0", "0", "0", "1", "0", "0", "0", "1"] + ["0"] * 7) + " "
put("jigsaws_kinematics", "seed_two_frames", (" ".join([row] * 4) + "\n") * 2)
put("jigsaws_kinematics", "short_row", "0.1 0.2\n")
put("jigsaws_kinematics", "long_field", "1" * 100000 + "\n")
put("jigsaws_transcription", "seed", "1 40 G1 \n41 90 G12 \n91 150 G13 \n")
put("jigsaws_transcription", "f8_frame_int64_max", "1 9223372036854775807 G1\n")
put("jigsaws_transcription", "f8_frame_overflow", "1 99999999999999999999999 G1\n")
put("jigsaws_transcription", "f8_label_leading_zeros", "1 40 G0001\n")
put("jigsaws_transcription", "f8_label_G05", "1 40 G05\n")
put("jigsaws_transcription", "f8_label_G16", "1 40 G16\n")
put("jigsaws_transcription", "f9_long_line", "1 40 G" + "1" * 100000 + "\n")

# ---- Gmsh ------------------------------------------------------------------------------------------
m41 = ("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n"
       "0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n")
m22 = ("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n"
       "$Elements\n1\n1 4 2 7 1 1 2 3 4\n$EndElements\n")
put("gmsh", "seed_41", m41)
put("gmsh", "seed_22", m22)
put("gmsh", "f6_node_block_2pow31", m41.replace("3 1 0 4\n", "3 1 0 2147483648\n"))
put("gmsh", "f6_node_block_2pow41", m41.replace("3 1 0 4\n", "3 1 0 2199023255552\n"))
put("gmsh", "f6_node_block_minus1", m41.replace("3 1 0 4\n", "3 1 0 -1\n"))
put("gmsh", "f6_ntags_int_max", m22.replace("1 4 2 7 1 1 2 3 4", "1 4 2147483647 7 1 1 2 3 4"))
put("gmsh", "f8_physical_tag_4294967303", m22.replace("1 4 2 7 1 1 2 3 4", "1 4 2 4294967303 1 1 2 3 4"))
put("gmsh", "f9_version_4_100000000000001", m41.replace("4.1 0 8", "4.100000000000001 0 8"))
put("gmsh", "f9_coordinates_1e200", m22.replace("2 1 0 0", "2 1e200 0 0").replace("3 0 1 0", "3 0 1e200 0")
    .replace("4 0 0 1", "4 0 0 1e200"))
put("gmsh", "f9_long_line", m22.replace("1 4 2 7 1 1 2 3 4", "1 4 2 7 " + "1" * 100000))
put("gmsh", "node_count_minus1_22", m22.replace("$Nodes\n4\n", "$Nodes\n-1\n"))

# ---- camera_info -----------------------------------------------------------------------------------
seed("camera_info", "examples/config/endoscope_left.yaml")
Y = open(os.path.join(ROOT, "examples/config/endoscope_left.yaml")).read()
put("camera_info", "f8_duplicate_key", Y + "image_width: 99999\n")
put("camera_info", "f8_width_int_max", Y.replace("image_width:", "image_width: 2147483647\nold_width:", 1))
put("camera_info", "f9_nested_flow", "a: " + "[" * 100000 + "]" * 100000 + "\n")
put("camera_info", "f9_nested_block", "".join(" " * i + "k:\n" for i in range(300)))

# ---- MXT -------------------------------------------------------------------------------------------
pkt = bytearray(196)
struct.pack_into("<HHHH", pkt, 0, 1, 1, 1, 0)
put("mxt_decode", "seed_pose", bytes(pkt))
nan = bytearray(pkt)
struct.pack_into("<H", nan, 64, 1)  # monitor slot 0 typed pose ...
struct.pack_into("<f", nan, 68, float("nan"))  # ... holding NaN
put("mxt_decode", "f8_nan_in_monitor_pose", bytes(nan))
put("mxt_decode", "short", bytes(pkt[:100]))

# ---- teleop link -----------------------------------------------------------------------------------
put("teleop_receive", "f8_nan_clock", struct.pack("<d", float("nan")) + bytes([0x46, 1, 1, 1]) + bytes(200))
put("teleop_receive", "garbage", bytes(range(256)))
print("corpus written to", C)
