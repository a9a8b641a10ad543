#!/usr/bin/env python3
"""Write the SYNTHETIC Bench2Drive test clips of tests/io/test_bench2drive*.cpp (stdlib only, byte-deterministic).

Modelled on ../../../../shared/data/bench2drive-synthetic/make_frames.py (same schema, same CARLA left-handed
world: x east, y south, yaw clockwise in degrees, rotation arrays [pitch, roll, yaw], half extents), but longer
and with tracks that start and end inside the clip. Invented data, not recorded in CARLA.

  Synthetic_Town99_Route7_Weather3/anno/00000..00059.json.gz   60 frames at 10 Hz (6.0 s)
    233 ego      lane -1 (y = 201.75), x0 = 190, v0 = 8 m/s, a = -0.5 m/s^2, yaw 0.12 deg
    241 vehicle  lead, x0 = 208, 7 m/s constant, brake NaN in every frame
    242 vehicle  leaves the file (beyond the save radius) after frame 39
    252 walker   appears at frame 10, walks north (yaw -90) at 1.3 m/s, speed field 0.0
    118 vehicle  static, parked on the shoulder, yaw 0.3 deg from world2vehicle
    261 light    red until frame 29, green from frame 30; trigger x 245..248, affects_ego
    271 stop sign on the side road
    300 prop     traffic cone (traffic_sign without trigger volume)
  Bad_Town99_Route8_Weather1/anno/00000..00006: frames 0 and 6 good, the others each broken in one way.

Usage: python3 make_clips.py [OUTDIR]   (default: the folder of this script)
"""
import gzip
import json
import math
import os
import sys

DT = 0.1
N = 60


def carla_matrix(loc, rot):
    pitch, roll, yaw = (math.radians(a) for a in rot)
    cy, sy, cp, sp, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    return [[cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr, loc[0]],
            [sy * cp, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr, loc[1]],
            [sp, -cp * sr, cp * cr, loc[2]], [0.0, 0.0, 0.0, 1.0]]


def rigid_inverse(m):
    r_t = [[m[j][i] for j in range(3)] for i in range(3)]
    t = [m[i][3] for i in range(3)]
    ti = [-sum(r_t[i][k] * t[k] for k in range(3)) for i in range(3)]
    return [r_t[0] + [ti[0]], r_t[1] + [ti[1]], r_t[2] + [ti[2]], [0.0, 0.0, 0.0, 1.0]]


def apply(m, p):
    return [sum(m[i][k] * p[k] for k in range(3)) + m[i][3] for i in range(3)]


def r6(v):
    if isinstance(v, list):
        return [r6(x) for x in v]
    if isinstance(v, float) and math.isfinite(v):
        return round(v, 6) + 0.0
    return v


def moving(x0, y0, z, yaw_deg, v0, acc, t):
    s = v0 * t + 0.5 * acc * t * t
    return [x0 + s * math.cos(math.radians(yaw_deg)), y0 + s * math.sin(math.radians(yaw_deg)), z], v0 + acc * t


def box(cls, aid, loc, rot, bbx, ext, extra_before=(), extra_after=(), w2=None):
    loc, rot = r6(loc), r6(rot)
    m = carla_matrix(loc, rot)
    out = {"class": cls}
    out.update(extra_before)
    out.update({"id": aid, "location": loc, "rotation": rot, "bbx_loc": bbx, "center": r6(apply(m, bbx)),
                "extent": ext})
    out.update(extra_after)
    if w2:
        out[w2] = r6(rigid_inverse(m))
    return out


def frame(i):
    t = i * DT
    eloc, ev = moving(190.0, 201.76, 0.0, 0.12, 8.0, -0.5, t)
    ego = box("ego_vehicle", "233", eloc, [-0.3, 0.2, 0.12], [-0.0063, 0.0, 0.7488], [2.4462, 0.9184, 0.7451],
              extra_after={"semantic_tags": [[14]], "speed": r6(ev), "brake": 0.0, "road_id": 12, "lane_id": -1},
              w2="world2ego")
    boxes = [ego]
    lloc, lv = moving(208.0, 201.70, 0.0, 0.05, 7.0, 0.0, t)
    boxes.append(box("vehicle", "241", lloc, [0.0, 0.0, 0.05], [0.0, 0.0, 0.69], [2.09, 0.99, 0.69],
                     extra_before={"state": "dynamic"},
                     extra_after={"type_id": "vehicle.audi.tt", "base_type": "car", "speed": r6(lv),
                                  "brake": float("nan"), "light_state": "NONE"}, w2="world2vehicle"))
    if i < 40:
        floc, fv = moving(170.0, 205.30, 0.0, -0.10, 9.5, 0.0, t)
        boxes.append(box("vehicle", "242", floc, [0.0, 0.0, -0.10], [0.0, 0.0, 0.65], [2.36, 0.95, 0.65],
                         extra_before={"state": "dynamic"},
                         extra_after={"type_id": "vehicle.ford.mustang", "base_type": "car", "speed": r6(fv),
                                      "brake": 0.0, "light_state": "NONE"}, w2="world2vehicle"))
    boxes.append(box("vehicle", "118", [204.5, 208.0, 0.0], [0.0, 0.0, 0.3], [0.0, 0.0, 0.72], [2.3, 0.95, 0.72],
                     extra_before={"state": "static"},
                     extra_after={"type_id": "/Game/Carla/Static/Car/SM_Sedan.SM_Sedan", "speed": 0.0, "brake": 1.0,
                                  "light_state": "NONE"}, w2="world2vehicle"))
    if i >= 10:
        wloc, _ = moving(246.2, 211.4, 0.95, -90.0, 1.3, 0.0, t - 1.0)
        boxes.append(box("walker", "252", wloc, [0.0, 0.0, -90.0], [0.0, 0.0, 0.0], [0.25, 0.25, 0.93],
                         extra_after={"type_id": "walker.pedestrian.0012", "speed": 0.0}, w2="world2ped"))
    boxes.append({"class": "traffic_light", "id": "261", "location": [249.3, 208.9, 5.6], "rotation": [0.0, 0.0, -90.0],
                  "center": [249.3, 208.9, 5.6], "extent": [0.19, 0.14, 0.44], "type_id": "traffic.traffic_light",
                  "state": 0 if i < 30 else 2, "affects_ego": True, "trigger_volume_location": [246.5, 203.5, 1.1],
                  "trigger_volume_rotation": [0.0, 0.0, 0.0], "trigger_volume_extent": [1.5, 3.4, 1.0]})
    boxes.append({"class": "traffic_sign", "id": "271", "location": [226.1, 188.7, 2.1], "rotation": [0.0, 0.0, 0.0],
                  "center": [226.1, 188.7, 2.1], "extent": [0.4, 0.03, 0.4], "type_id": "traffic.stop",
                  "affects_ego": False, "trigger_volume_location": [228.25, 189.0, 0.9],
                  "trigger_volume_rotation": [0.0, 0.0, 90.0], "trigger_volume_extent": [1.5, 1.6, 1.0]})
    boxes.append(box("traffic_sign", "300", [230.0, 207.5, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.3], [0.2, 0.2, 0.3],
                     extra_after={"type_id": "static.prop.constructioncone", "affects_ego": False}, w2="world2sign"))
    yaw = 0.12
    return {
        "x": r6(eloc[0] - 1.4 * math.cos(math.radians(yaw))), "y": r6(eloc[1] - 1.4 * math.sin(math.radians(yaw))),
        "throttle": 0.0, "steer": 0.0, "brake": 0.0, "reverse": False,
        "theta": r6(math.radians(yaw + 90.0) % (2 * math.pi)), "speed": r6(ev),
        "x_command_far": 250.0, "y_command_far": 201.75, "command_far": 3,
        "x_command_near": 220.0, "y_command_near": 201.75, "command_near": 4,
        "should_brake": False, "x_target": 250.0, "y_target": 201.75, "next_command": 3,
        "acceleration": [-0.5, 0.0, 9.81], "angular_velocity": [0.0, 0.0, -0.01],
        "bounding_boxes": boxes, "only_ap_brake": False,
    }


def write_gz(path, data):
    with open(path, "wb") as raw:
        with gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as gz:
            gz.write(data)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    good = os.path.join(root, "Synthetic_Town99_Route7_Weather3", "anno")
    os.makedirs(good, exist_ok=True)
    for i in range(N):
        write_gz(os.path.join(good, "%05d.json.gz" % i), json.dumps(frame(i), indent=4).encode())

    bad = os.path.join(root, "Bad_Town99_Route8_Weather1", "anno")
    os.makedirs(bad, exist_ok=True)
    text = [json.dumps(frame(i), indent=4) for i in range(7)]
    write_gz(os.path.join(bad, "00000.json.gz"), text[0].encode())
    whole = gzip.compress(text[1].encode(), mtime=0)
    with open(os.path.join(bad, "00001.json.gz"), "wb") as f:   # truncated gzip
        f.write(whole[: len(whole) // 2])
    # invalid JSON: a trailing comma after the last key (line 2 of the file)
    write_gz(os.path.join(bad, "00002.json.gz"), text[2].replace('"only_ap_brake": false', '"only_ap_brake": false,').encode())
    f3 = frame(3)
    del f3["bounding_boxes"][0]["location"]                       # missing key
    write_gz(os.path.join(bad, "00003.json.gz"), json.dumps(f3, indent=4).encode())
    f4 = frame(4)
    f4["bounding_boxes"][1]["speed"] = "fast"                     # wrong type
    write_gz(os.path.join(bad, "00004.json.gz"), json.dumps(f4, indent=4).encode())
    f5 = frame(5)
    f5["bounding_boxes"][3]["class"] = "spaceship"                 # unknown class
    write_gz(os.path.join(bad, "00005.json.gz"), json.dumps(f5, indent=4).encode())
    with open(os.path.join(bad, "00006.json"), "w") as f:          # plain .json is accepted too
        f.write(text[6])


if __name__ == "__main__":
    main()
