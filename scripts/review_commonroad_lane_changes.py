#!/usr/bin/env python3
"""Cross-tabulates the lane-change labels of CommonRoad tuples against a simple occupancy check of the
target lane (docs/commonroad.md, "Review"). Usage:
  review_commonroad_lane_changes.py SCENES_DIR TUPLES.jsonl
For every counterfactual change/merge left/right tuple: the ego lane is the lane whose surface holds the ego
centre at t0 (heading within 45 deg); the target lane is its left/right neighbour (same direction); the
target lane is "occupied" when an agent's t0 centre lies in that lane within -15..+15 m of the ego along the
ego heading. Prints rejected/executable counts per occupancy and the rules that rejected them."""
import collections, json, math, os, sys

def inside(p, ring):
    x, y = p; c = False
    for i in range(len(ring)):
        (x1, y1), (x2, y2) = ring[i], ring[i - 1]
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c

def lane_ring(l):
    return [tuple(p) for p in l["left"]["polyline"]] + [tuple(p) for p in reversed(l["right"]["polyline"])]

def heading_of(l, p):
    cl = l["centerline"]; best = (1e18, 0.0)
    for a, b in zip(cl, cl[1:]):
        dx, dy = b[0] - a[0], b[1] - a[1]; L2 = dx * dx + dy * dy
        t = 0 if L2 == 0 else max(0, min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L2))
        d = math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])
        if d < best[0]: best = (d, math.atan2(dy, dx))
    return best[1]

def main(scenes_dir, tuples):
    scenes = {}
    for root, _, files in os.walk(scenes_dir):
        for f in files:
            if f.endswith(".json"):
                s = json.load(open(os.path.join(root, f))); scenes[s["id"]] = s
    table = collections.Counter(); rules = collections.defaultdict(collections.Counter)
    want = {"change_to_the_left_lane": "left", "merge_left": "left", "change_to_the_right_lane": "right", "merge_right": "right"}
    for line in open(tuples):
        t = json.loads(line)
        side = want.get(t["instruction"]["class_id"])
        if t["origin"] != "counterfactual" or side is None: continue
        s = scenes[t["scene_id"]]; h = s["ego"]["history"][-1]["pose"]; p = (h[0], h[1])
        lanes = {l["id"]: l for l in s["map"]["lanes"]}
        ego = [l for l in lanes.values() if inside(p, lane_ring(l)) and abs(math.remainder(heading_of(l, p) - h[2], 2 * math.pi)) < math.pi / 4]
        if not ego: occ = "no ego lane"
        else:
            nb = ego[0].get(side + "_neighbor")
            if not nb or not nb.get("same_direction", True) or nb["lane_id"] not in lanes: occ = "no target lane"
            else:
                ring = lane_ring(lanes[nb["lane_id"]]); occ = "free"
                for a in s["agents"]:
                    ts = a["trajectory"]["t_us"]; k = min(range(len(ts)), key=lambda i: abs(ts[i]))
                    q = a["trajectory"]["poses"][k]
                    lon = (q[0] - p[0]) * math.cos(h[2]) + (q[1] - p[1]) * math.sin(h[2])
                    if inside((q[0], q[1]), ring) and -15 <= lon <= 15: occ = "occupied"; break
        verdict = "executable" if t["executable"] else "rejected"
        table[(occ, verdict)] += 1
        if not t["executable"]:
            for r in t["rules"]:
                if r["verdict"] == "fail": rules[occ][r["rule"]] += 1; break
    for occ in ("occupied", "free", "no target lane", "no ego lane"):
        print(f"{occ:15s} rejected {table[(occ, 'rejected')]:4d}  executable {table[(occ, 'executable')]:4d}  first failing rule: {dict(rules[occ])}")

if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
