#!/usr/bin/env python3
"""Writes tuples.jsonl: small hand-made canonical tuples (schemas/tuple.schema.json) for the export tests.

Deterministic (python3 standard library only); rerun to regenerate. 6 scenes x 3 tuples; the first four
scenes carry 4 rgb_front frames at 2 Hz (t = -1.5 ... 0 s) plus one rgb_left frame, the others none.
"""
import json
import os

DIGEST = "3f" * 32
CLASSES = [("keep_lane_keep_speed", "Keep the current lane and maintain speed.", 1, "maneuver"),
           ("change_left", "Change to the left lane.", 2, "maneuver"),
           ("stop", "Stop and wait.", 17, "modulation")]


def tuple_line(scene, k, with_frames):
    cid, text, no, group = CLASSES[k]
    path = [[round(2.0 * (i + 1) + 0.25 * k, 3), round(0.1 * k * (i + 1), 3)] for i in range(8)]
    speed = [round(8.0 - 0.5 * k * i, 2) for i in range(8)]
    yaw = [0.0] * 8
    sensors = []
    if with_frames:
        for i, t in enumerate([-1500000, -1000000, -500000, 0]):
            sensors.append({"channel": "rgb_front", "t_us": t, "path": f"{scene}/camera/rgb_front/{i:05d}.png"})
        sensors.append({"channel": "rgb_left", "t_us": 0, "path": f"{scene}/camera/rgb_left/00003.png"})
    executable = k != 1
    rec = {
        "format": "cfgen.tuple", "version": 1, "tuple_id": f"{scene}#{k}:{cid}", "scene_id": scene,
        "source": "native", "t0_us": 1000000 * (k + 1), "sensors": sensors, "ego_history": [], "route_prior": [],
        "prompt": f"Q: What should the ego vehicle do next in {scene}? (cue {k})",
        "instruction": {"text": text, "class_id": cid, "class_no": no, "group": group,
                        "maneuver": "follow", "modulation": "keep"},
        "origin": "reference" if k == 0 else "counterfactual",
        "path": path, "speed": speed, "yaw": yaw, "executable": executable,
        "fallback_used": not executable, "activation": "test",
        "candidate": {"path": path, "speed": speed, "yaw": yaw, "note": "hand-made", "kinematics": {}},
        "rules": [], "fallback": None, "thresholds_digest": DIGEST, "tool_version": "cfgen 0.1.0",
    }
    return json.dumps(rec, separators=(",", ":"))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    scenes = ["Town01_Route%02d_00040" % i for i in range(6)]
    with open(os.path.join(here, "tuples.jsonl"), "w") as f:
        for si, s in enumerate(scenes):
            for k in range(3):
                f.write(tuple_line(s, k, si < 4) + "\n")


if __name__ == "__main__":
    main()
