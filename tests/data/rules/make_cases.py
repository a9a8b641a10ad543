#!/usr/bin/env python3
"""Writes the data-driven rule test cases tests/data/rules/<rule>/<case>.json.

Every case holds a minimal native scene (docs/scene-format.md), a cfgen.trajectory candidate, an optional
intent and thresholds override, and an `expected` block whose values are derived analytically below.

The base road (all lanes run from x = -50 to x = 150):
    y =  8.75  ---------------- road_edge ----------------
               l3  (travel -x)           centre y = 7.0
    y =  5.25  ================ double_solid =============
               l2  (travel +x)           centre y = 3.5
    y =  1.75  - - - - - - - -  dashed  - - - - - - - - -
               l1  (travel +x)           centre y = 0.0      ego starts here, heading +x
    y = -1.75  ---------------- road_edge ----------------
Ego footprint 4.8 x 2.0 m, reference point 1.0 m behind the box centre: with the reference point at (x, y)
the box spans [x - 1.4, x + 3.4] x [y - 1, y + 1] and the front bumper is at x + 3.4.

Run from the repository root: python3 tests/data/rules/make_cases.py
"""
import copy
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
REF_TO_FRONT = 3.4
REF_TO_REAR = 1.4


def lane(lid, y, direction, left_marking, right_marking, neighbors=None):
    xs = (-50.0, 150.0) if direction > 0 else (150.0, -50.0)
    half = 1.75
    # left/right looking along the travel direction
    yl = y + half * direction
    yr = y - half * direction
    d = {"id": lid, "type": "driving",
         "centerline": [[xs[0], y], [xs[1], y]],
         "left": {"polyline": [[xs[0], yl], [xs[1], yl]], "marking": left_marking},
         "right": {"polyline": [[xs[0], yr], [xs[1], yr]], "marking": right_marking}}
    d.update(neighbors or {})
    return d


def base_scene(sid, ego_x=0.0, ego_y=0.0, ego_v=10.0, ego_yaw=0.0):
    hist = []
    for i, t in enumerate((-1500000, -1000000, -500000, 0)):
        dt = t * 1e-6
        hist.append({"t_us": t, "pose": [ego_x + ego_v * dt * math.cos(ego_yaw), ego_y + ego_v * dt * math.sin(ego_yaw),
                                         ego_yaw], "speed_mps": ego_v})
    return {
        "format": "cfgen.scene", "version": 1, "id": sid,
        "ego": {"footprint": {"length_m": 4.8, "width_m": 2.0, "ref_to_center_m": 1.0}, "history": hist},
        "route": {"polyline": [[-50.0, 0.0], [150.0, 0.0]], "lane_ids": []},
        "map": {
            "lanes": [
                lane("l1", 0.0, +1, "dashed", "road_edge", {"left_neighbor": {"lane_id": "l2", "same_direction": True}}),
                lane("l2", 3.5, +1, "double_solid", "dashed", {"right_neighbor": {"lane_id": "l1", "same_direction": True}}),
                lane("l3", 7.0, -1, "double_solid", "road_edge"),
            ],
            "drivable": [{"outer": [[-50.0, -1.75], [150.0, -1.75], [150.0, 8.75], [-50.0, 8.75]]}],
        },
        "agents": [],
    }


def agent(aid, cls, x, y, yaw, v, length=4.5, width=1.8):
    return {"id": aid, "class": cls, "length_m": length, "width_m": width,
            "state": {"pose": [x, y, yaw], "speed_mps": v}}


def traj_from(fn, step_us=100000, horizon_us=4000000):
    """fn(t_s) -> (x, y, yaw, v) of the reference point."""
    ts, poses, vs = [], [], []
    for t in range(0, horizon_us + 1, step_us):
        x, y, yaw, v = fn(t * 1e-6)
        ts.append(t)
        poses.append([x, y, yaw])
        vs.append(v)
    return {"format": "cfgen.trajectory", "version": 1, "t_us": ts, "poses": poses, "speed_mps": vs}


def straight(x0, y0, v, yaw=0.0, vy=0.0):
    return traj_from(lambda t: (x0 + v * t * math.cos(yaw), y0 + v * t * math.sin(yaw) + vy * t, yaw, v))


def braking(x0, v0, a, y0=0.0):
    t_stop = v0 / a

    def f(t):
        te = min(t, t_stop)
        return (x0 + v0 * te - 0.5 * a * te * te, y0, 0.0, max(0.0, v0 - a * t))
    return traj_from(f)


def stop_at(x0, v0, stop_front_x):
    """Constant deceleration from v0 so that the front bumper stops exactly at stop_front_x."""
    s = stop_front_x - (x0 + REF_TO_FRONT)
    return braking(x0, v0, v0 * v0 / (2 * s)), v0 * v0 / (2 * s)


CASES = []


def case(rule, name, description, scene, trajectory, expected, intent=None, thresholds=None):
    c = {"description": description, "scene": scene, "trajectory": trajectory}
    if intent:
        c["intent"] = intent
    if thresholds:
        c["thresholds"] = thresholds
    e = {"rule": rule}
    e.update(expected)
    c["expected"] = e
    CASES.append((rule, name, c))


def first_time(traj, pred):
    for t, p, v in zip(traj["t_us"], traj["poses"], traj["speed_mps"]):
        if pred(p, v):
            return t
    return None


# ---------------------------------------------------------------- safety.clearance (0.50 m)
R = "safety.clearance"
s = base_scene("clearance_pass"); s["agents"] = [agent("lead", "vehicle", 30.0, 0.0, 0.0, 10.0)]
case(R, "pass", "lead car 24.35 m ahead at the same speed", s, straight(0, 0, 10),
     {"verdict": "pass", "measured": 30.0 - 2.25 - REF_TO_FRONT, "tolerance": 1e-6, "first_violation_us": None})
s = base_scene("clearance_fail"); s["agents"] = [agent("side", "vehicle", 0.0, 1.0 + 0.3 + 0.9, 0.0, 10.0)]
case(R, "fail", "car alongside in l2 with a 0.30 m gap", s, straight(0, 0, 10),
     {"verdict": "fail", "measured": 0.3, "tolerance": 1e-6, "first_violation_us": 0})
for gap, verdict, nm in ((0.49, "fail", "just_outside"), (0.51, "pass", "just_inside")):
    s = base_scene("clearance_" + nm); s["agents"] = [agent("side", "vehicle", 0.0, 1.0 + gap + 0.9, 0.0, 10.0)]
    case(R, nm, "car alongside with a %.2f m gap" % gap, s, straight(0, 0, 10),
         {"verdict": verdict, "measured": gap, "tolerance": 1e-6, "first_violation_us": 0 if verdict == "fail" else None})
s = base_scene("clearance_static_contact"); s["agents"] = [agent("cone", "static_obstacle", 30.0, 0.0, 0.0, 0.0, 0.5, 0.5)]
case(R, "static_contact", "drives into a cone: static obstacles count for contact", s, straight(0, 0, 10),
     {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9,
      "first_violation_us": int(round((29.75 - REF_TO_FRONT) / 10 * 1e6)), "first_violation_tolerance_us": 2000})
# Reactive follower vs log replay: the logged follower keeps 10 m/s and would drive into the stopping ego.
s = base_scene("clearance_reactive"); s["agents"] = [agent("follower", "vehicle", -1.4 - 20.0 - 2.25, 0.0, 0.0, 10.0)]
case(R, "reactive_follower", "ego stops at 4 m/s^2, follower 20 m behind reacts (IDM): no contact", s, braking(0, 10, 4),
     {"verdict": "pass"})
case(R, "log_replay_rear_contact", "the same under log replay: the follower's rear contact is not the ego's fault", s,
     braking(0, 10, 4), {"verdict": "pass"}, thresholds={"reactive": {"enabled": 0}})
# A cyclist crossing at 50 m/s overlaps the ego only for t in (1.212, 1.288) s: between the 1.0/1.5 s samples and
# between the 1.2/1.3 s dense states, where it is 0.6 m away. Only the swept test catches it.
s = base_scene("clearance_tunnelling")
s["agents"] = [agent("fast_cyclist", "cyclist", 13.5, -62.5, math.pi / 2, 50.0, 1.8, 0.6)]
case(R, "tunnelling", "cyclist crossing the ego path between two samples is caught", s, straight(0, 0, 10),
     {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9,
      "first_violation_us": int(round((1.25 - 1.9 / 50) * 1e6)), "first_violation_tolerance_us": 2000})
s = base_scene("clearance_na")
case(R, "not_applicable", "no agents", s, straight(0, 0, 10), {"verdict": "not_applicable"})
# No distance is counted while the ego stands (|v| <= clearance.stationary_speed_mps): a pedestrian walking past
# a standing ego 0.30 m away is the pedestrian's doing; a contact with a standing ego still counts.
s = base_scene("clearance_standing_passed", ego_v=0.0)
s["agents"] = [agent("ped", "pedestrian", -5.0, 1.0 + 0.3 + 0.25, 0.0, 1.4, 0.5, 0.5)]
case(R, "standing_ego_passed", "the ego stands throughout; a pedestrian walks past 0.30 m away", s, straight(0, 0, 0),
     {"verdict": "not_applicable", "measured": None, "first_violation_us": None})
s = base_scene("clearance_stops_then_passed")
s["agents"] = [agent("passing", "vehicle", -20.0, 1.0 + 0.3 + 0.9, 0.0, 10.0)]
case(R, "stopped_ego_passed", "the ego stops at 8 m/s^2 (1.25 s); then a car passes in l2 0.30 m away", s,
     braking(0, 10, 8), {"verdict": "pass", "first_violation_us": None})
s = base_scene("clearance_standing_contact", ego_v=0.0)
s["agents"] = [agent("oncoming", "vehicle", 15.0, 0.0, math.pi, 10.0)]
case(R, "standing_ego_contact", "the ego stands; an oncoming car (replayed from its log, not a follower) drives "
     "into it: a stopped-ego contact, recorded but not the ego's fault (nuPlan), so nothing is counted", s,
     straight(0, 0, 0), {"verdict": "not_applicable"})
s = base_scene("clearance_moving_contact", ego_v=1.0)
s["agents"] = [agent("oncoming", "vehicle", 15.0, 0.0, math.pi, 10.0)]
case(R, "moving_ego_contact", "the same oncoming car into an ego creeping at 1 m/s: the contact counts", s,
     straight(0, 0, 1.0), {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9})

# ---------------------------------------------------------------- safety.ttc (1.50 s)
R = "safety.ttc"
# The ego brakes at 8 m/s^2 behind a stopped car; the minimum TTC is at t = 0: gap / 10 m/s rounded UP to the step.
def ttc_scene(name, gap):
    s = base_scene("ttc_" + name)
    s["agents"] = [agent("stopped", "vehicle", REF_TO_FRONT + gap + 2.25, 0.0, 0.0, 0.0)]
    return s
case(R, "pass", "stopped car 29.5 m ahead, ego braking", ttc_scene("pass", 29.5), braking(0, 10, 8),
     {"verdict": "pass", "measured": 3.0, "tolerance": 1e-6, "first_violation_us": None})
case(R, "fail", "stopped car 11.5 m ahead at 10 m/s", ttc_scene("fail", 11.5), braking(0, 10, 8),
     {"verdict": "fail", "measured": 1.2, "tolerance": 1e-6, "first_violation_us": 0})
case(R, "just_outside", "TTC 1.45 s (step 0.05 s)", ttc_scene("just_outside", 14.25), braking(0, 10, 8),
     {"verdict": "fail", "measured": 1.45, "tolerance": 1e-6, "first_violation_us": 0},
     thresholds={"ttc": {"step_s": 0.05}})
case(R, "just_inside", "TTC 1.55 s (step 0.05 s)", ttc_scene("just_inside", 15.25), braking(0, 10, 8),
     {"verdict": "pass", "measured": 1.55, "tolerance": 1e-6, "first_violation_us": None},
     thresholds={"ttc": {"step_s": 0.05}})
s = base_scene("ttc_behind_own_lane"); s["agents"] = [agent("follower", "vehicle", -20.0, 0.0, 0.0, 14.0)]
case(R, "behind_own_lane", "a faster car behind in the ego lane never counts", s, straight(0, 0, 10),
     {"verdict": "pass", "measured": None, "first_violation_us": None})
# Lane change l1 -> l2 with a fast car approaching from behind in l2.
s = base_scene("ttc_lane_change_rear"); s["agents"] = [agent("rear_l2", "vehicle", -12.0, 3.5, 0.0, 18.0)]
case(R, "lane_change_rear", "car approaching from behind in the target lane counts", s,
     traj_from(lambda t: (10 * t, min(3.5, 3.5 * t / 2.0), 0.0, 10.0)),
     {"verdict": "fail", "first_violation_us": 1000000}, intent={"target_lane_id": "l2"})
s = base_scene("ttc_na")
case(R, "not_applicable", "no agents", s, straight(0, 0, 10), {"verdict": "not_applicable"})
# A standing ego drives into no one: a car coming the wrong way down l1 would meet it after 0.9 s, but no TTC
# is taken while the ego stands (clearance judges the contact).
s = base_scene("ttc_stationary", ego_v=0.0); s["agents"] = [agent("oncoming", "vehicle", 15.0, 0.0, math.pi, 10.0)]
case(R, "stationary_ego", "the ego stands; an oncoming car's projection crosses it", s, straight(0, 0, 0),
     {"verdict": "pass", "measured": None, "first_violation_us": None})
s = base_scene("ttc_moving_oncoming", ego_v=0.5); s["agents"] = [agent("oncoming", "vehicle", 15.0, 0.0, math.pi, 10.0)]
case(R, "creeping_ego", "the same at 0.5 m/s: TTC counts", s, straight(0, 0, 0.5),
     {"verdict": "fail", "first_violation_us": 0})

# An agent alongside in l2 drifts towards l1 at t0 (2 m/s sideways) and straightens out again in its log (at most
# 0.6 m sideways). Projected at constant velocity from t0 (nuPlan's TTC) it enters the ego's lane within 1 s; its
# logged boxes (NAVSIM's TTC, the default) never come near the ego.
def drifting_agent():
    ts, poses, vs = [], [], []
    for t in range(0, 4000001, 100000):
        tt = t * 1e-6
        y = 3.5 - 0.6 * (1.0 - math.exp(-tt / 0.3))
        dy = -2.0 * math.exp(-tt / 0.3)
        ts.append(t)
        poses.append([3.0 + 10.0 * tt, y, math.atan2(dy, 10.0)])
        vs.append(math.hypot(10.0, dy))
    return {"id": "drifter", "class": "vehicle", "length_m": 4.5, "width_m": 1.8,
            "trajectory": {"t_us": ts, "poses": poses, "speed_mps": vs}}
s = base_scene("ttc_drift_logged"); s["agents"] = [drifting_agent()]
case(R, "logged_agent_straightens", "a car drifting towards the ego lane at t0 straightens out in its log", s,
     straight(0, 0, 10), {"verdict": "pass", "measured": None, "first_violation_us": None})
s = base_scene("ttc_drift_constant_velocity"); s["agents"] = [drifting_agent()]
case(R, "constant_velocity_agent_drifts", "the same car projected at constant velocity from t0 (nuPlan's TTC)", s,
     straight(0, 0, 10), {"verdict": "fail", "first_violation_us": 0}, thresholds={"ttc": {"logged_agents": 0}})

# ---------------------------------------------------------------- safety.follower_braking (4.05 m/s^2)
# A follower in l1 behind the ego (logged: constant speed) reacts with IDM once the ego is in its corridor
# ahead (here from t0) and can only be slower than its log. follower_braking() below is an independent
# re-implementation of docs/rules.md "Reactive followers" for this straight-road layout, giving the expected
# measurement.
R = "safety.follower_braking"
IDM = dict(s0=1.0, T=1.5, a=1.0, b=2.0, delta=4.0)


def idm_accel(v, v0, gap, lead_v, T):
    free = 1.0 - (v / v0) ** IDM["delta"]
    if gap is None:
        return IDM["a"] * free
    s_star = IDM["s0"] + max(0.0, v * T + v * (v - lead_v) / (2.0 * math.sqrt(IDM["a"] * IDM["b"])))
    g = max(gap, IDM["s0"])
    return IDM["a"] * (free - (s_star / g) ** 2)


def follower_braking(traj, f_front0, v_f):
    """Ego on y = 0 (reference point, centre 1 m ahead, half length 2.4), follower on y = 0 with its front bumper
    at f_front0 at t0, logged at constant v_f. Returns the strongest ego-induced deceleration (0 when none)."""
    dt = 0.1
    n = len(traj["t_us"])
    s_log = [v_f * k * dt for k in range(n)]
    v_log = [v_f] * n
    x_c0 = f_front0 - 2.25
    ego_c = [p[0] + 1.0 for p in traj["poses"]]
    ego_v = traj["speed_mps"]
    def lead(k, s):  # (ahead, gap, lead speed)
        s_rear = ego_c[k] - 2.4 - x_c0
        s_front = ego_c[k] + 2.4 - x_c0
        if not s_front > s:
            return False, 0.0, 0.0
        return True, s_rear - (s + 2.25), ego_v[k]
    k0 = next(k for k in range(n) if lead(k, s_log[k])[0])
    vmax = [0.0] * n
    for k in range(n - 1, -1, -1):
        vmax[k] = max(v_log[k], vmax[k + 1] if k + 1 < n else 0.0)
    desired = lambda k: max(1.0, 1.3 * vmax[k])
    s, v = s_log[k0], v_log[k0]
    T = IDM["T"]
    if k0 == 0 and v > 0.1:
        _, g0, lv0 = lead(0, s)
        free0 = 1.0 - (v / desired(0)) ** IDM["delta"]
        closing = v * (v - lv0) / (2.0 * math.sqrt(IDM["a"] * IDM["b"]))
        T = min(max((max(g0, IDM["s0"]) * math.sqrt(max(0.0, free0)) - IDM["s0"] - closing) / v, 0.0), IDM["T"])
    worst = 0.0
    for k in range(k0, n - 1):
        ahead, gap, lv = lead(k, s)
        a = idm_accel(v, desired(k), gap if ahead else None, lv, T)
        vn = max(0.0, v + a * dt)
        sn = s + 0.5 * (v + vn) * dt
        if sn >= s_log[k + 1] - 1e-6:
            sn, vn = s_log[k + 1], min(vn, v_log[k + 1])
        elif ahead:
            worst = max(worst, -(vn - v) / dt)
        s, v = sn, vn
    return worst


def follower_scene(name, gap, v):
    # ego rear bumper at x = -1.4; the follower's front bumper `gap` behind it
    s = base_scene("follow_" + name, ego_v=v)
    s["agents"] = [agent("follower", "vehicle", -1.4 - gap - 2.25, 0.0, 0.0, v)]
    return s


def follower_case(nm, desc, gap, v, traj, verdict, thresholds=None):
    m = follower_braking(traj, -1.4 - gap, v)
    exp = {"verdict": verdict, "measured": m, "tolerance": 1e-6}
    if verdict == "pass":
        exp["first_violation_us"] = None
    case(R, nm, desc + " (expected %.3f m/s^2)" % m, follower_scene(nm, gap, v), traj, exp, thresholds=thresholds)
    return m


m_pass = follower_case("pass", "10 m/s, follower 20 m behind, ego stops at 3 m/s^2", 20.0, 10.0, braking(0, 10, 3), "pass")
assert 0.0 < m_pass < 4.05, m_pass
m_fail = follower_case("fail", "15 m/s, follower 10 m behind, ego brakes at 8 m/s^2", 10.0, 15.0, braking(0, 15, 8), "fail")
assert m_fail > 4.05, m_fail
m_b = follower_braking(braking(0, 12, 5), -1.4 - 15.0, 12.0)
follower_case("just_inside", "bound set 0.01 above the measured value", 15.0, 12.0, braking(0, 12, 5), "pass",
              thresholds={"reactive": {"max_follower_decel_mps2": round(m_b + 0.01, 6)}})
follower_case("just_outside", "bound set 0.01 below the measured value", 15.0, 12.0, braking(0, 12, 5), "fail",
              thresholds={"reactive": {"max_follower_decel_mps2": round(m_b - 0.01, 6)}})
case(R, "keeps_speed", "the ego keeps 10 m/s with the follower 20 m behind: nothing reacts",
     follower_scene("keep", 20.0, 10.0), straight(0, 0, 10), {"verdict": "not_applicable"})
case(R, "close_follower_expert", "a follower 0.6 s behind at 15 m/s, the ego keeps its speed: its demonstrated "
     "headway asks nothing of it", follower_scene("close", 9.0, 15.0), straight(0, 0, 15), {"verdict": "not_applicable"})
case(R, "log_replay", "pure log replay: nothing reacts", follower_scene("replay", 10.0, 15.0), braking(0, 15, 8),
     {"verdict": "not_applicable"}, thresholds={"reactive": {"enabled": 0}})
case(R, "not_applicable", "no follower", base_scene("follow_na"), braking(0, 10, 2), {"verdict": "not_applicable"})

# ---------------------------------------------------------------- map.drivable_area (0.20 m)
R = "map.drivable_area"
case(R, "pass", "centred in l1: 0.75 m to the road edge", base_scene("drivable_pass"), straight(0, 0, 10),
     {"verdict": "pass", "measured": 0.75, "tolerance": 1e-6, "first_violation_us": None})
case(R, "fail", "ego 0.75 m over the right road edge", base_scene("drivable_fail", ego_y=-1.5), straight(0, -1.5, 10),
     {"verdict": "fail", "measured": -0.75, "tolerance": 1e-6, "first_violation_us": 0})
for c_m, verdict, nm in ((0.19, "fail", "just_outside"), (0.21, "pass", "just_inside")):
    y = -1.75 + 1.0 + c_m
    case(R, nm, "%.2f m from the road edge" % c_m, base_scene("drivable_" + nm, ego_y=y), straight(0, y, 10),
         {"verdict": verdict, "measured": c_m, "tolerance": 1e-6, "first_violation_us": 0 if verdict == "fail" else None})
s = base_scene("drivable_na"); s["map"]["drivable"] = []
case(R, "not_applicable", "no drivable polygons", s, straight(0, 0, 10), {"verdict": "not_applicable"})

# ---------------------------------------------------------------- map.solid_boundary (touching fails)
R = "map.solid_boundary"
case(R, "pass", "centred in l1", base_scene("solid_pass"), straight(0, 0, 10),
     {"verdict": "pass", "measured": 0.75, "tolerance": 1e-6, "first_violation_us": None})
# Ego in l2 sliding left at 0.5 m/s (yaw 0): its left edge reaches the double solid line y = 5.25 at t = 1.5 s.
case(R, "fail", "drifts across the double solid line", base_scene("solid_fail", ego_y=3.5),
     traj_from(lambda t: (10 * t, 3.5 + 0.5 * t, 0.0, 10.0)),
     {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": 1500000,
      "first_violation_tolerance_us": 2000})
case(R, "just_outside", "touches the road edge (distance 0)", base_scene("solid_touch", ego_y=-0.75),
     straight(0, -0.75, 10), {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": 0})
case(R, "just_inside", "0.01 m from the road edge", base_scene("solid_near", ego_y=-0.74), straight(0, -0.74, 10),
     {"verdict": "pass", "measured": 0.01, "tolerance": 1e-6, "first_violation_us": None})
def mixed_scene(name, ego_y):
    s = base_scene(name, ego_y=ego_y)
    s["map"]["lanes"][0]["left"]["marking"] = "solid_dashed"   # solid on the left (l2) side
    s["map"]["lanes"][1]["right"]["marking"] = "solid_dashed"
    return s
case(R, "mixed_allowed", "l1 -> l2 across solid_dashed: dashed on the l1 side", mixed_scene("solid_mixed_ok", 0.0),
     traj_from(lambda t: (10 * t, 3.5 * t / 4.0, 0.0, 10.0)),
     {"verdict": "pass", "measured": 0.75, "tolerance": 1e-6})
case(R, "mixed_forbidden", "l2 -> l1 across solid_dashed: solid on the l2 side", mixed_scene("solid_mixed_bad", 3.5),
     traj_from(lambda t: (10 * t, 3.5 - 3.5 * t / 4.0, 0.0, 10.0)),
     {"verdict": "fail", "measured": 0.0, "tolerance": 1e-9})
s = base_scene("solid_na")
for l in s["map"]["lanes"]:
    l["left"]["marking"] = "dashed"; l["right"]["marking"] = "dashed"
case(R, "not_applicable", "no forbidden boundaries", s, straight(0, 0, 10), {"verdict": "not_applicable"})

# ---------------------------------------------------------------- traffic.wrong_way (5.0 m)
R = "traffic.wrong_way"
for v, verdict, nm in ((1.0, "pass", "pass"), (1.225, "pass", "just_inside"), (1.275, "fail", "just_outside")):
    case(R, nm, "heading +x in l3 (travel -x) at %.3f m/s for 4 s" % v, base_scene("wrong_" + nm, ego_y=7.0, ego_v=v),
         straight(0, 7.0, v), {"verdict": verdict, "measured": 4 * v, "tolerance": 1e-6,
                               "first_violation_us": 4000000 if verdict == "fail" else None})
case(R, "fail", "9 m/s against l3 (0.9 m per 0.1 s: 5.4 m > 5 m at 0.6 s)", base_scene("wrong_fail", ego_y=7.0, ego_v=9.0),
     straight(0, 7.0, 9.0), {"verdict": "fail", "measured": 36.0, "tolerance": 1e-6, "first_violation_us": 600000})
case(R, "reversing", "reversing 8.4 m along l1 travels against it (5.04 m > 5 m at 2.4 s)",
     base_scene("wrong_reverse", ego_v=0.0), traj_from(lambda t: (-2.1 * t, 0.0, 0.0, -2.1)),
     {"verdict": "fail", "measured": 8.4, "tolerance": 1e-6, "first_violation_us": 2400000})
case(R, "same_direction", "driving along l1", base_scene("wrong_ok"), straight(0, 0, 10),
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9})
s = base_scene("wrong_bidir", ego_y=7.0); s["map"]["lanes"][2]["bidirectional"] = True
case(R, "bidirectional", "a bidirectional lane never counts", s, straight(0, 7.0, 10),
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9})
case(R, "not_applicable", "never inside a lane", base_scene("wrong_na", ego_y=-20.0), straight(0, -20.0, 10),
     {"verdict": "not_applicable"})

# ---------------------------------------------------------------- traffic.stop_line (1.0 m)
R = "traffic.stop_line"
STOP_X = 30.0
def stop_scene(name, states=None, control="signal", ego_x=15.0, ego_v=6.0):
    s = base_scene(name, ego_x=ego_x, ego_v=ego_v)
    sl = {"id": "sl1", "line": [[STOP_X, -1.75], [STOP_X, 1.75]], "lane_ids": ["l1"], "control": control}
    if control == "signal":
        sl["signal_id"] = "tl1"
        s["map"]["signals"] = [{"id": "tl1", "states": states if states is not None else
                                [{"t_us": -1000000, "state": "red"}], "controlled_lanes": ["l1"]}]
    s["map"]["stop_lines"] = [sl]
    return s
for dist, verdict, nm in ((1.1, "pass", "just_inside"), (0.9, "fail", "just_outside"), (3.0, "pass", "pass")):
    tr, a = stop_at(15.0, 6.0, STOP_X - dist)
    fv = first_time(tr, lambda p, v: STOP_X - (p[0] + REF_TO_FRONT) < 1.0) if verdict == "fail" else None
    case(R, nm, "red light, stops %.1f m before the line" % dist, stop_scene("stop_" + nm), tr,
         {"verdict": verdict, "measured": dist, "tolerance": 1e-6, "first_violation_us": fv})
tr = straight(15.0, 0.0, 10.0)
# 11.6 m before the line at 10 m/s the ego needs 12.3 m to stop at stop_line.stopping_decel_mps2 (4.05): it could
# not have stopped before the margin, so the violation begins where it crosses the line.
case(R, "fail", "runs the red light at 10 m/s", stop_scene("stop_fail", ego_v=10.0), tr,
     {"verdict": "fail", "measured": STOP_X - (15.0 + 40.0 + REF_TO_FRONT), "tolerance": 1e-6,
      "first_violation_us": first_time(tr, lambda p, v: STOP_X - (p[0] + REF_TO_FRONT) < 0.0)})
case(R, "green", "green light: no stop required", stop_scene("stop_green", [{"t_us": -1000000, "state": "green"}],
     ego_v=10.0), tr, {"verdict": "pass", "measured": None, "first_violation_us": None})
case(R, "unknown", "unknown signal state counts as red", stop_scene("stop_unknown", [], ego_v=10.0), tr,
     {"verdict": "fail", "measured": STOP_X - (15.0 + 40.0 + REF_TO_FRONT), "tolerance": 1e-6})
case(R, "yellow_too_late", "yellow, 11.6 m at 10 m/s needs 4.3 m/s^2 > 3: treated as green",
     stop_scene("stop_yellow_late", [{"t_us": -500000, "state": "yellow"}], ego_v=10.0), tr,
     {"verdict": "pass", "measured": None})
tr6 = straight(15.0, 0.0, 6.0)
case(R, "yellow_can_stop", "yellow, 11.6 m at 6 m/s needs 1.55 m/s^2 <= 3: treated as red",
     stop_scene("stop_yellow_stop", [{"t_us": -500000, "state": "yellow"}]), tr6,
     {"verdict": "fail", "measured": STOP_X - (15.0 + 24.0 + REF_TO_FRONT), "tolerance": 1e-6})
case(R, "red_turns_green", "red until 1.0 s then green: crossing at 1.9 s is fine (minimum over [0, 1.0] in continuous time)",
     stop_scene("stop_red_green", [{"t_us": -1000000, "state": "red"}, {"t_us": 1000000, "state": "green"}]), tr6,
     {"verdict": "pass", "measured": STOP_X - (15.0 + 6.0 * 1.0 + REF_TO_FRONT), "tolerance": 1e-6})
# A stop the ego cannot make before the margin: 1.02 m before a red line at 0.66 m/s it needs 0.054 m at 4.05 m/s^2
# (stop_line.stopping_decel_mps2), so it may keep 0.966 m. Braking at 4.5 m/s^2 it stops 0.972 m before: passes;
# braking at 2 m/s^2 it stops 0.911 m before: fails (it could have stopped 5.5 cm earlier).
for a, verdict, nm in ((4.5, "pass", "unavoidable_margin"), (2.0, "fail", "avoidable_margin")):
    x0 = STOP_X - 1.02 - REF_TO_FRONT
    case(R, nm, "red, 1.02 m before the line at 0.66 m/s, brakes at %.1f m/s^2" % a,
         stop_scene("stop_" + nm, ego_x=x0, ego_v=0.66), braking(x0, 0.66, a),
         {"verdict": verdict, "measured": 1.02 - 0.66 * 0.66 / (2 * a), "tolerance": 1e-6})
# An ego that stands within the margin (SUMO stops with the bumper at the line) and does not move forward passes.
case(R, "stopped_at_line", "red for the whole horizon, ego stopped with its bumper on the line: passes, gap 0 recorded",
     stop_scene("stop_at_line", ego_x=STOP_X - REF_TO_FRONT, ego_v=0.0), straight(STOP_X - REF_TO_FRONT, 0.0, 0.0),
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": None})
case(R, "creep", "red, ego starts 0.5 m before the line and creeps 0.3 m: fails (moved forward within the margin)",
     stop_scene("stop_creep", ego_x=STOP_X - 0.5 - REF_TO_FRONT, ego_v=0.075),
     straight(STOP_X - 0.5 - REF_TO_FRONT, 0.0, 0.075),
     {"verdict": "fail", "measured": 0.2, "tolerance": 1e-6,
      # level = min(1.0, 0.5 - 1 mm): below it from t = 1/75 s, inside the first dense interval.
      "first_violation_us": 100000})
# Oblique line: the left front corner (y = -1) crosses while the bumper midpoint stays 4.9 cm before the line.
OA, OB = (STOP_X - 0.3, -1.75), (STOP_X + 0.3, 1.75)
def oblique_gap(q):
    ux, uy = OB[0] - OA[0], OB[1] - OA[1]
    n = math.hypot(ux, uy)
    nx, ny = uy / n, -ux / n
    return (OA[0] - q[0]) * nx + (OA[1] - q[1]) * ny
s = stop_scene("stop_oblique")
s["map"]["stop_lines"][0]["line"] = [list(OA), list(OB)]
tr_ob, _ = stop_at(15.0, 6.0, STOP_X - 0.05)
front = STOP_X - 0.05
case(R, "oblique_corner", "oblique red line, margin 0: the bumper corner crosses, the midpoint (gap %.4f m) does not"
     % oblique_gap((front, 0.0)), s, tr_ob,
     {"verdict": "fail", "measured": min(oblique_gap((front, 1.0)), oblique_gap((front, -1.0))), "tolerance": 1e-9},
     thresholds={"stop_line": {"min_stop_distance_m": 0.0}})
# A 0.1 s red phase [0.25, 0.35) holding one dense state (0.3 s, where the bumper is exactly on the line): the ego
# creeps 1.5 cm across during it. Only the continuous-time gap sees the motion (0.75 cm before -> 0.75 cm across).
V_CREEP = 0.15
x_creep = STOP_X - (0.0075 + V_CREEP * 0.25) - REF_TO_FRONT
case(R, "short_red_creep", "red for 0.1 s between green phases, 1.5 cm creep across the line during it",
     stop_scene("stop_short_red", [{"t_us": -1000000, "state": "green"}, {"t_us": 250000, "state": "red"},
                                   {"t_us": 350000, "state": "green"}], ego_x=x_creep, ego_v=V_CREEP),
     straight(x_creep, 0.0, V_CREEP),
     {"verdict": "fail", "measured": -0.0075, "tolerance": 1e-9, "first_violation_us": 300000})
# Stop sign: stop 1.1 m before, wait, then go.
def stop_and_go(x0, v0, stop_front_x, t_go):
    s_ = stop_front_x - (x0 + REF_TO_FRONT)
    a = v0 * v0 / (2 * s_)
    t_stop = v0 / a

    def f(t):
        if t <= t_stop:
            return (x0 + v0 * t - 0.5 * a * t * t, 0.0, 0.0, v0 - a * t)
        if t <= t_go:
            return (x0 + s_, 0.0, 0.0, 0.0)
        return (x0 + s_ + 0.5 * 2.0 * (t - t_go) ** 2, 0.0, 0.0, 2.0 * (t - t_go))
    return traj_from(f)
tr_go = stop_and_go(22.0, 4.0, STOP_X - 1.1, 2.2)
def stop_sign_measured(tr):
    """min front distance before the line up to and including the first stopped state (|v| <= 0.3, d > 0)."""
    m = float("inf")
    for p, v in zip(tr["poses"], tr["speed_mps"]):
        d = STOP_X - (p[0] + REF_TO_FRONT)
        m = min(m, d)
        if abs(v) <= 0.3 and d > 0:
            break
    return m
case(R, "stop_sign_ok", "stop sign: full stop ~1.1 m before, then go across", stop_scene("stop_sign_ok",
     control="stop_sign", ego_x=22.0, ego_v=4.0), tr_go,
     {"verdict": "pass", "measured": stop_sign_measured(tr_go), "tolerance": 1e-6})
case(R, "stop_sign_rolling", "stop sign: rolls through at 6 m/s", stop_scene("stop_sign_roll", control="stop_sign"), tr6,
     {"verdict": "fail", "measured": STOP_X - (15.0 + 24.0 + REF_TO_FRONT), "tolerance": 1e-6})
s = stop_scene("stop_other_lane", ego_v=10.0)
s["ego"] = base_scene("x", ego_x=15.0, ego_y=3.5)["ego"]
case(R, "not_applicable", "red line in l1 only; ego passes it in l2", s, straight(15.0, 3.5, 10.0),
     {"verdict": "not_applicable"})

# ---------------------------------------------------------------- traffic.blocked_lane (15 m, 0.60 m)
# The rule judges candidates that enter another lane (docs/rules.md): here the intent's target lane l2, which
# the standing ego never reaches, so the reference is its front bumper at the last state (x = 3.4) projected
# on l2. Obstacles in the ego's own lane l1 are clearance's and TTC's business: not applicable.
R = "traffic.blocked_lane"
def parked(aid, rear_x, y):
    return agent(aid, "vehicle", rear_x + 2.25, y, 0.0, 0.0)
stay = straight(0.0, 0.0, 0.0)
to_l2 = {"target_lane_id": "l2"}
for d, verdict, nm in ((14.9, "fail", "just_inside"), (15.1, "not_applicable", "just_outside")):
    s = base_scene("blocked_" + nm, ego_v=0.0); s["agents"] = [parked("parked", REF_TO_FRONT + d, 3.5)]
    exp = {"verdict": verdict}
    if verdict == "fail":
        exp.update({"measured": 1.75 - 0.9 - 2.0, "tolerance": 1e-6, "first_violation_us": 0})
    case(R, nm, "target lane l2: parked car in its middle, %.1f m ahead" % d, s, stay, exp, intent=to_l2)
s = base_scene("blocked_fail", ego_v=0.0); s["agents"] = [parked("parked", REF_TO_FRONT + 5.0, 3.5)]
case(R, "fail", "target lane l2: parked car 5 m ahead", s, stay,
     {"verdict": "fail", "measured": -1.15, "tolerance": 1e-6, "first_violation_us": 0}, intent=to_l2)
s = base_scene("blocked_pass", ego_v=0.0); s["agents"] = [parked("parked", REF_TO_FRONT + 5.0, 5.25 + 0.9 - 0.3)]
case(R, "pass", "target lane l2: car parked beyond its left line, 0.3 m into l2: 1.2 m clearance", s, stay,
     {"verdict": "pass", "measured": 1.2, "tolerance": 1e-6, "first_violation_us": None}, intent=to_l2)
s = base_scene("blocked_intent", ego_v=0.0); s["agents"] = [parked("parked", REF_TO_FRONT + 10.0, 3.5)]
case(R, "intent_target", "target lane l2 (intent) blocked 10 m ahead", s, stay,
     {"verdict": "fail", "measured": -1.15, "tolerance": 1e-6}, intent=to_l2)
# Entering l2 with a lane change: "blocked within 15 m" is measured from where the centre enters l2.
def change_left(t):
    # 10 m/s along x; lateral quintic from y = 0 to y = 3.5 over 0..3 s, then straight.
    u = min(t / 3.0, 1.0)
    y = 3.5 * (10 * u**3 - 15 * u**4 + 6 * u**5)
    return (10.0 * t, y, 0.0, 10.0)
lc = traj_from(change_left)
# The centre (reference + 1 m) crosses y = 1.75 (l2's right edge) at u = 0.5, t = 1.5 s: front bumper at x = 18.4.
s = base_scene("blocked_entry_far", ego_v=10.0); s["agents"] = [parked("parked", 18.4 + 14.0, 3.5)]
case(R, "lane_change_blocked_ahead_of_entry", "lane change into l2, parked car 14 m ahead of the entry point", s, lc,
     {"verdict": "fail", "measured": -1.15, "tolerance": 1e-6, "first_violation_us": 0})
s = base_scene("blocked_entry_behind", ego_v=10.0); s["agents"] = [parked("parked", -20.0, 3.5)]
case(R, "lane_change_blocker_behind", "lane change into l2, the parked car is behind the ego", s, lc,
     {"verdict": "not_applicable"})
s = base_scene("blocked_own_queue", ego_v=0.0); s["agents"] = [parked("queue", REF_TO_FRONT + 2.5, 0.0)]
case(R, "own_lane_queue", "standing in a queue behind a stopped car in its own lane l1: not this rule's business", s, stay,
     {"verdict": "not_applicable"})
# Own lane across a seam: l1 is split at x = 20 into l1a -> l1b; a stopped car in l1b and the ego ending in l1b.
s = base_scene("blocked_own_seam", ego_x=10.0, ego_v=5.0); s["agents"] = [parked("queue", 30.0, 0.0)]
l1 = s["map"]["lanes"][0]
l1a = copy.deepcopy(l1); l1b = copy.deepcopy(l1)
for ln, (x0, x1) in ((l1a, (-50.0, 20.0)), (l1b, (20.0, 150.0))):
    ln["centerline"] = [[x0, 0.0], [x1, 0.0]]
    ln["left"]["polyline"] = [[x0, 1.75], [x1, 1.75]]
    ln["right"]["polyline"] = [[x0, -1.75], [x1, -1.75]]
l1a["id"], l1b["id"] = "l1a", "l1b"
l1a["successors"] = ["l1b"]; l1b["predecessors"] = ["l1a"]
s["map"]["lanes"] = [l1a, l1b] + s["map"]["lanes"][1:]
s["map"]["lanes"][2]["right_neighbor"] = {"lane_id": "l1a", "same_direction": True}
case(R, "own_lane_successor", "ends in the successor l1b of its own lane behind a stopped car: still its own lane", s,
     braking(10.0, 5.0, 1.0), {"verdict": "not_applicable"})
case(R, "not_applicable", "no blockers", base_scene("blocked_na", ego_v=0.0), stay, {"verdict": "not_applicable"}, intent=to_l2)

# ---------------------------------------------------------------- vru.pedestrian_conflict (0.50 m/s)
R = "vru.pedestrian_conflict"
def crosswalk_scene(name, ego_x, ego_v):
    s = base_scene(name, ego_x=ego_x, ego_v=ego_v)
    s["map"]["crosswalks"] = [{"id": "cw1", "polygon": [[20.0, -1.75], [24.0, -1.75], [24.0, 8.75], [20.0, 8.75]]}]
    # standing on the crosswalk in l2, 1.25 m beside l1: within the 2 m buffer of the occupied part
    s["agents"] = [agent("ped", "pedestrian", 22.0, 2.5, math.pi / 2, 0.0, 0.5, 0.5)]
    return s
for v, verdict, nm in ((0.45, "pass", "just_inside"), (0.55, "fail", "just_outside"), (5.0, "fail", "fail")):
    tr = straight(16.0, 0.0, v)
    fv = first_time(tr, lambda p, vv: p[0] + REF_TO_FRONT >= 20.0) if verdict == "fail" else None
    case(R, nm, "enters the occupied crosswalk at %.2f m/s" % v, crosswalk_scene("ped_" + nm, 16.0, v), tr,
         {"verdict": verdict, "measured": v, "tolerance": 1e-6, "first_violation_us": fv,
          "first_violation_tolerance_us": 0})
case(R, "pass", "waits before the occupied crosswalk", crosswalk_scene("ped_pass", 10.0, 0.0), straight(10.0, 0.0, 0.0),
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": None})
s = crosswalk_scene("ped_far_kerb", 16.0, 10.0); s["agents"][0]["state"]["pose"][1] = 8.5
case(R, "far_kerb", "a pedestrian waiting at the far kerb (5 m from l1) does not make l1's part of the crosswalk a conflict",
     s, straight(16.0, 0.0, 10.0), {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": None})
s = crosswalk_scene("cyclist_crossing", 16.0, 5.0)
s["agents"] = [agent("bike", "cyclist", 22.0, 2.5, math.pi / 2, 0.0, 1.6, 0.65)]
tr = straight(16.0, 0.0, 5.0)
case(R, "cyclist_crossing", "a cyclist standing on the crosswalk across the road (heading 90 deg to the ego) "
     "occupies it like a pedestrian: entering at 5 m/s fails", s, tr,
     {"verdict": "fail", "measured": 5.0, "tolerance": 1e-6,
      "first_violation_us": first_time(tr, lambda p, vv: p[0] + REF_TO_FRONT >= 20.0), "first_violation_tolerance_us": 0})
s = crosswalk_scene("cyclist_along_road", 16.0, 5.0)
s["agents"] = [agent("bike", "cyclist", 18.0, 3.5, 0.0, 4.0, 1.6, 0.65)]
case(R, "cyclist_along_road", "a cyclist riding in l2 beside the ego over the crosswalk (parallel, 3.5 m beside) is a "
     "road user, not a crosswalk user: no conflict zone", s, straight(16.0, 0.0, 5.0), {"verdict": "not_applicable"})
s = base_scene("ped_swept")
s["agents"] = [agent("walker", "pedestrian", 30.0, -6.5, math.pi / 2, 1.5, 0.5, 0.5)]
case(R, "crossing_swept_path", "drives through the swept path of a crossing pedestrian at 10 m/s", s,
     straight(0.0, 0.0, 10.0), {"verdict": "fail", "measured": 10.0, "tolerance": 1e-6})
case(R, "not_applicable", "no crosswalk, no pedestrians", base_scene("ped_na"), straight(0, 0, 10),
     {"verdict": "not_applicable"})

# ---------------------------------------------------------------- route.consistency (40 deg)
# The base route runs along +x (y = 0), so the route direction is 0 everywhere along it and measured = the largest
# |yaw| of the dense states minus |yaw| at t0. The trajectories are given on the 0.1 s rollout grid, so the
# dense states are the samples themselves.
R = "route.consistency"
ROUTE_MAX = math.pi * 2.0 / 9.0


def yaw_profile(v, yaw_of_t, x0=0.0, y0=0.0, yaw0=None):
    """Reference point moving at speed v with heading yaw_of_t(t), integrated in 1 ms steps."""
    pts = {}
    x, y = x0, y0
    n = 4000
    for i in range(n + 1):
        t = i * 1e-3
        if i % 100 == 0:
            pts[i // 100] = (x, y)
        yaw = yaw_of_t(t)
        x += v * math.cos(yaw) * 1e-3
        y += v * math.sin(yaw) * 1e-3
    return traj_from(lambda t: (pts[int(round(t * 10))][0], pts[int(round(t * 10))][1], yaw_of_t(t), v))


def max_excess(traj):
    y0 = abs(traj["poses"][0][2])
    return max(0.0, max(abs(p[2]) for p in traj["poses"]) - y0)


def first_route_violation(traj):
    """First sample whose |yaw| exceeds |yaw at t0| by more than the threshold (straight route along +x)."""
    y0 = abs(traj["poses"][0][2])
    return first_time(traj, lambda p, v: abs(p[2]) - y0 > ROUTE_MAX)


def lane_change_traj(v, width, duration):
    def f(t):
        u = min(t / duration, 1.0)
        y = width * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5)
        dy = width * (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / duration if t < duration else 0.0
        return (v * t, y, math.atan2(dy, v), v)
    return traj_from(f)


tr = lane_change_traj(10.0, 3.5, 4.0)
case(R, "pass", "lane change l1 -> l2 over 4 s at 10 m/s (peak heading atan(1.640625 / 10) at 2 s)",
     base_scene("route_pass"), tr, {"verdict": "pass", "measured": max_excess(tr), "tolerance": 1e-9,
                                    "first_violation_us": None})
tr = lane_change_traj(3.0, 3.5, 2.0)
case(R, "swerve", "a 3.5 m swerve within 6 m at 3 m/s (peak heading 47.6 deg, above 40 deg from 0.7 s)",
     base_scene("route_swerve", ego_v=3.0), tr, {"verdict": "fail", "measured": max_excess(tr), "tolerance": 1e-9,
                                                "first_violation_us": first_route_violation(tr)})
tr = yaw_profile(5.0, lambda t: min(math.pi / 2, 0.6 * t))
case(R, "fail", "left turn off the straight route at 0.6 rad/s to 90 deg (above 40 deg from 1.2 s)",
     base_scene("route_fail", ego_v=5.0), tr, {"verdict": "fail", "measured": math.pi / 2, "tolerance": 1e-9,
                                              "first_violation_us": first_route_violation(tr)})
tr = yaw_profile(4.0, lambda t: min(math.pi, 0.9 * t))
case(R, "u_turn", "U-turn at 0.9 rad/s: heading opposite to the route from 3.5 s",
     base_scene("route_uturn", ego_v=4.0), tr, {"verdict": "fail", "measured": math.pi, "tolerance": 1e-9,
                                               "first_violation_us": first_route_violation(tr)})
for th, verdict, nm in ((ROUTE_MAX - 0.01, "pass", "just_inside"), (ROUTE_MAX + 0.01, "fail", "just_outside")):
    tr = yaw_profile(8.0, lambda t, th=th: min(th, th * t))
    case(R, nm, "turns to %.4f rad within 1 s and drives on straight" % th, base_scene("route_" + nm, ego_v=8.0), tr,
         {"verdict": verdict, "measured": th, "tolerance": 1e-9,
          "first_violation_us": first_route_violation(tr)})
tr = straight(0, 0, 8.0, yaw=1.0)
case(R, "initial_deviation", "heading 1 rad off the route at t0 and driving straight on: no increase",
     base_scene("route_initial", ego_v=8.0, ego_yaw=1.0), tr,
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": None})

# Turn along a route that turns: route straight to x = 10, then a quarter circle of radius 10 about (10, 10) in
# 1-degree chords, then north. The box centre (1 m ahead of the reference point) follows the circle at 5 m/s.
# The measured value is the chord-direction smoothing error near the start of the arc, computed below with the
# same definition as the rule (route direction at the t0 projection plus the distance travelled, chord over
# +-5 m).
ARC_R, ARC_C = 10.0, (10.0, 10.0)
ROUTE_TURN = [[-50.0, 0.0]] + [[ARC_C[0] + ARC_R * math.sin(math.radians(a)), ARC_C[1] - ARC_R * math.cos(math.radians(a))]
                               for a in range(0, 91)] + [[20.0, 150.0]]


def centre_on_turn(sc):
    """Box-centre pose at arc length sc measured from the arc start (negative: on the straight)."""
    if sc <= 0:
        return (10.0 + sc, 0.0, 0.0)
    if sc <= ARC_R * math.pi / 2:
        a = sc / ARC_R
        return (ARC_C[0] + ARC_R * math.sin(a), ARC_C[1] - ARC_R * math.cos(a), a)
    return (20.0, 10.0 + sc - ARC_R * math.pi / 2, math.pi / 2)


def turn_traj(v, sc0):
    def f(t):
        x, y, yaw = centre_on_turn(sc0 + v * t)
        return (x - math.cos(yaw), y - math.sin(yaw), yaw, v)  # reference point 1 m behind the centre
    return traj_from(f)


def polyline_point(line, cum, s):
    if s <= 0:
        i = 0
    elif s >= cum[-1]:
        i = len(line) - 2
    else:
        i = max(k for k in range(len(line) - 1) if cum[k] <= s)
    seg = (line[i + 1][0] - line[i][0], line[i + 1][1] - line[i][1])
    ln = cum[i + 1] - cum[i]
    u = (s - cum[i]) / ln
    return (line[i][0] + u * seg[0], line[i][1] + u * seg[1])


def route_excess(line, traj, w=5.0):
    cum = [0.0]
    for a, b in zip(line, line[1:]):
        cum.append(cum[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))

    def nearest_s(q):
        best = None
        for i in range(len(line) - 1):
            ax, ay = line[i]
            bx, by = line[i + 1]
            ln = cum[i + 1] - cum[i]
            u = max(0.0, min(1.0, ((q[0] - ax) * (bx - ax) + (q[1] - ay) * (by - ay)) / (ln * ln)))
            d2 = (ax + u * (bx - ax) - q[0]) ** 2 + (ay + u * (by - ay) - q[1]) ** 2
            if best is None or d2 < best[0]:
                best = (d2, cum[i] + u * ln)
        return best[1]

    devs = []
    travelled, prev = 0.0, None
    for (x, y, yaw) in traj["poses"]:
        c = (x + math.cos(yaw), y + math.sin(yaw))  # box centre, 1 m ahead of the reference point
        if prev is None:
            s0 = max(0.0, min(cum[-1], nearest_s(c)))
        else:
            travelled += math.hypot(c[0] - prev[0], c[1] - prev[1])
        prev = c
        s_ = s0 + travelled  # progress along the route
        a, b = polyline_point(line, cum, s_ - w), polyline_point(line, cum, s_ + w)
        h = math.atan2(b[1] - a[1], b[0] - a[0])
        d = (yaw - h + math.pi) % (2 * math.pi) - math.pi
        devs.append(abs(d))
    return max(0.0, max(devs) - devs[0])


s = base_scene("route_turn", ego_v=5.0)
s["route"]["polyline"] = ROUTE_TURN
tr = turn_traj(5.0, -9.0)
case(R, "turn_along_route", "turns with the route (radius 10 m at 5 m/s); the smoothed route direction stays "
     "within a few degrees", s, tr, {"verdict": "pass", "measured": route_excess(ROUTE_TURN, tr), "tolerance": 1e-6,
                                    "first_violation_us": None})
tr = turn_traj(5.0, -9.0)
tr = {**tr, "poses": [[x, -y, -yaw] for (x, y, yaw) in tr["poses"]]}  # mirrored: turns right, the route left
case(R, "turn_against_route", "turns right (radius 10 m) where the route turns left", s, tr,
     {"verdict": "fail", "measured": route_excess(ROUTE_TURN, tr), "tolerance": 1e-6})
s = base_scene("route_na", ego_y=-20.0)
case(R, "not_applicable", "ego 20 m from the route at t0 (more than route.max_route_distance_m = 10 m)", s,
     straight(0, -20.0, 10), {"verdict": "not_applicable"})

# ---------------------------------------------------------------- kinematics.feasibility (ratio <= 1)
# Limits (thresholds.hpp KinematicsConfig): accel 6.0, decel 9.0, lateral 8.8 m/s^2, curvature tan(0.6) / 2.7,
# sideslip 0.25 rad, speed mismatch 2.0 m/s, reverse 0.5 m. Measured = the largest value / limit. Samples every
# 0.5 s like a decoded candidate (traj_from step 500000) unless stated.
R = "kinematics.feasibility"
K_DECEL, K_LAT, K_SLIP, K_REV = 9.0, 8.8, 0.25, 0.5
K_CURV = math.tan(0.6) / 2.7


def circle_traj(v, radius, step_us=500000, sign=1.0):
    """Constant speed v on a circle of the given radius, turning left (sign 1) or right, starting at the origin."""
    def f(t):
        psi = sign * v * t / radius
        return (radius * math.sin(abs(psi)), sign * radius * (1.0 - math.cos(psi)), psi, v)
    return traj_from(f, step_us=step_us)


def circle_values(v, radius, step_s=0.5):
    """Lateral acceleration and curvature the rule measures on circle_traj samples: chord 2 R sin(dpsi / 2)."""
    dpsi = v * step_s / radius
    ds = 2.0 * radius * math.sin(dpsi / 2.0)
    return ds / step_s * dpsi / step_s, dpsi / max(ds, 0.2)


s = base_scene("kin_pass")
case(R, "pass", "brakes at 4 m/s^2 from 10 m/s (0.1 s samples): decel ratio 4 / 9", s, braking(0, 10, 4),
     {"verdict": "pass", "measured": 4.0 / K_DECEL, "tolerance": 1e-9, "first_violation_us": None})
case(R, "fail", "brakes at 12 m/s^2: no car can", s, braking(0, 10, 12),
     {"verdict": "fail", "measured": 12.0 / K_DECEL, "tolerance": 1e-9, "first_violation_us": 100000})
for a, verdict, nm in ((9.05, "fail", "just_outside"), (8.95, "pass", "just_inside")):
    case(R, nm, "brakes at %.2f m/s^2 (limit 9.0)" % a, s, braking(0, 10, a),
         {"verdict": verdict, "measured": a / K_DECEL, "tolerance": 1e-9,
          "first_violation_us": 100000 if verdict == "fail" else None})
s1 = base_scene("kin_na")
case(R, "not_applicable", "a single sample at t0: nothing to drive", s1, traj_from(lambda t: (0, 0, 0, 10), horizon_us=0),
     {"verdict": "not_applicable"})
# Lateral acceleration on a circle at 0.5 s samples.
for radius, nm in ((11.2, "lateral_just_outside"), (11.5, "lateral_just_inside")):
    lat, curv = circle_values(10.0, radius)
    verdict = "fail" if lat > K_LAT else "pass"
    case(R, nm, "10 m/s on a circle of radius %.1f m: lateral %.3f m/s^2 (limit 8.8)" % (radius, lat), s,
         circle_traj(10.0, radius), {"verdict": verdict, "measured": lat / K_LAT, "tolerance": 1e-9})
case(R, "too_sharp_turn", "15 m/s on a 2 m radius", s, circle_traj(15.0, 2.0, step_us=100000),
     {"verdict": "fail"})
# Curvature at walking pace (lateral acceleration small).
for radius, nm in ((3.9, "curvature_just_outside"), (4.1, "curvature_just_inside")):
    lat, curv = circle_values(1.0, radius)
    verdict = "fail" if curv > K_CURV else "pass"
    case(R, nm, "1 m/s on a circle of radius %.1f m (minimum turning radius 3.98 m)" % radius, base_scene("kin_c", ego_v=1.0),
         circle_traj(1.0, radius), {"verdict": verdict, "measured": curv / K_CURV, "tolerance": 1e-9})
# Sideways: a 3 m jump to the left between t = 1.0 and 1.5 s, heading kept at 0.
tr = traj_from(lambda t: (10.0 * t, 3.0 if t > 1.25 else 0.0, 0.0, 10.0), step_us=500000)
case(R, "sideways_jump", "3 m sideways in 0.5 s at 10 m/s: the car moves 31 deg off its heading", s, tr,
     {"verdict": "fail", "measured": math.atan2(3.0, 5.0) / K_SLIP, "tolerance": 1e-9, "first_violation_us": 1500000})
tr = traj_from(lambda t: (10.0 * t * math.cos(0.24), 10.0 * t * math.sin(0.24), 0.0, 10.0), step_us=500000)
case(R, "sideslip_just_inside", "moves 0.24 rad off its heading (limit 0.25)", s, tr,
     {"verdict": "pass", "measured": 0.24 / K_SLIP, "tolerance": 1e-9})
tr = traj_from(lambda t: (10.0 * t * math.cos(0.26), 10.0 * t * math.sin(0.26), 0.0, 10.0), step_us=500000)
case(R, "sideslip_just_outside", "moves 0.26 rad off its heading", s, tr,
     {"verdict": "fail", "measured": 0.26 / K_SLIP, "tolerance": 1e-9, "first_violation_us": 500000})
# Reversing 1 m/s for 4 s from standstill: 4 m backwards.
s0 = base_scene("kin_rev", ego_v=0.0)
tr = traj_from(lambda t: (-min(t, 4.0) * 1.0, 0.0, 0.0, -1.0 if t > 0 else 0.0), step_us=500000)
tr["speed_mps"][0] = 0.0
case(R, "reverse", "reverses 4 m where the intent does not allow it", s0, tr,
     {"verdict": "fail", "measured": 4.0 / K_REV, "tolerance": 1e-9})
case(R, "reverse_allowed", "the same with reversing in the intent (the start from 0 to -1 m/s in 0.5 s: "
     "2 m/s^2 accel magnitude; the first half-interval average speed mismatch 0.5 m/s)", s0, tr,
     {"verdict": "pass"}, intent={"reverse_allowed": True})
# A forward jump: 20 m in one 0.5 s interval at a declared 10 m/s.
tr = traj_from(lambda t: (10.0 * t + (15.0 if t > 1.25 else 0.0), 0.0, 0.0, 10.0), step_us=500000)
case(R, "forward_jump", "jumps 15 m ahead in 0.5 s: speed mismatch 30 m/s", s, tr,
     {"verdict": "fail", "measured": 30.0 / 2.0, "tolerance": 1e-9, "first_violation_us": 1500000})

# ---------------------------------------------------------------- comfort.nuplan (ratio <= 1, informative)
# nuPlan/NAVSIM bounds: lon accel [-4.05, 2.40] m/s^2, |lat| 4.89, |jerk| 8.37, |lon jerk| 4.13 m/s^3,
# |yaw rate| 0.95 rad/s, |yaw accel| 1.93 rad/s^2. Finite differences of the samples as given.
R = "comfort.nuplan"
s = base_scene("comfort_pass")
case(R, "pass", "brakes at 2 m/s^2 from 10 m/s, 0.5 s samples (the stop at 5 s is beyond the horizon)", s,
     traj_from(lambda t: (10 * t - t * t, 0.0, 0.0, 10 - 2 * t), step_us=500000),
     {"verdict": "pass", "measured": 2.0 / 4.05, "tolerance": 1e-9})
# Braking at a from 20 m/s with 0.5 s samples: no stop before the horizon, so no jerk; decel ratio a / 4.05.
for a, verdict, nm in ((4.10, "warn", "just_outside"), (4.00, "pass", "just_inside")):
    tr = braking(0, 20, a)
    tr = {**tr, "t_us": tr["t_us"][::5], "poses": tr["poses"][::5], "speed_mps": tr["speed_mps"][::5]}
    case(R, nm, "brakes at %.2f m/s^2 from 20 m/s (0.5 s samples); still executable: comfort is informative" % a,
         base_scene("comfort_b", ego_v=20.0), tr, {"verdict": verdict, "measured": a / 4.05, "tolerance": 1e-9})
tr = braking(0, 10, 6.0)
case(R, "fail", "a 6 m/s^2 stop (0.1 s samples): deceleration and jerk above the bounds: warn, still executable", s, tr,
     {"verdict": "warn"})
s = base_scene("comfort_blocking")
tr = braking(0, 10, 6.0)
case(R, "blocking", "the same 6 m/s^2 stop with comfort.blocking = 1: not executable", s, tr, {"verdict": "fail"},
     thresholds={"comfort": {"blocking": 1}})
case(R, "not_applicable", "a single sample at t0", s1, traj_from(lambda t: (0, 0, 0, 10), horizon_us=0),
     {"verdict": "not_applicable"})


# ---------------------------------------------------------------- kinematics.tracking (ratio <= 1)
# The embedded tracker's error (libcf/track, tested against closed-form motion in tests/track) has no closed
# form on these inputs, so the error each threshold is placed around is measured by the tracker itself
# (`cfgen check --track --json` of the build, CFGEN or build/cli/cfgen): these cases pin the rule's semantics
# (ratio to the bound, +/- 1 % around it, informative unless tracking.blocking, first violation, not
# applicable), not the controller. Regenerate them whenever the tracker changes.
R = "kinematics.tracking"


def tracked_errors(scene, traj):
    """(max lateral, max longitudinal) tracking error of traj in scene, from the built cfgen."""
    import subprocess
    import tempfile
    exe = os.environ.get("CFGEN", os.path.join(HERE, "..", "..", "..", "build", "cli", "cfgen"))
    with tempfile.TemporaryDirectory() as d:
        sp, tp = os.path.join(d, "scene.json"), os.path.join(d, "traj.json")
        with open(sp, "w") as f:
            json.dump(scene, f)
        with open(tp, "w") as f:
            json.dump(traj, f)
        out = subprocess.run([exe, "check", sp, "--trajectory", tp, "--track", "--json", "--rules", R],
                             check=True, capture_output=True, text=True).stdout
    t = json.loads(out)["tracking"]
    return t["max_lateral_error_m"], t["max_longitudinal_error_m"], t["samples"]


def first_beyond(samples, max_lat, max_lon=1.0):
    """First requested sample whose tracking error is beyond a bound (the rule's first_violation_us)."""
    return next((e["t_us"] for e in samples if abs(e["lateral_m"]) > max_lat or abs(e["longitudinal_m"]) > max_lon),
                None)


BLOCK = {"tracking": {"blocking": 1}}
s = base_scene("track_pass")
case(R, "pass", "10 m/s straight: tracked exactly", s, straight(0, 0, 10),
     {"verdict": "pass", "measured": 0.0, "tolerance": 1e-9, "first_violation_us": None})
tr = traj_from(lambda t: (10.0 * t, 3.0 if t > 1.25 else 0.0, 0.0, 10.0), step_us=500000)
lat, lon, samples = tracked_errors(s, tr)
case(R, "fail", "3 m sideways in 0.5 s at 10 m/s with tracking.blocking = 1: the car cannot follow (lateral "
     "error %.3f m beyond 0.5 m)" % lat, s, tr,
     {"verdict": "fail", "measured": max(lat / 0.5, lon / 1.0), "tolerance": 1e-9,
      "first_violation_us": first_beyond(samples, 0.5)}, thresholds=BLOCK)
case(R, "informative", "the same sideways jump with the default tracking.blocking = 0: a warning, still executable",
     s, tr, {"verdict": "warn", "measured": max(lat / 0.5, lon / 1.0), "tolerance": 1e-9,
             "first_violation_us": first_beyond(samples, 0.5)})
# A 1 m lane shift within 0.5 s at 10 m/s (heading kept): the error the tracker leaves, bounds 1 % around it.
tr = traj_from(lambda t: (10.0 * t, 1.0 if t > 2.25 else 0.0, 0.0, 10.0), step_us=500000)
lat, lon, samples = tracked_errors(s, tr)
for f, verdict, nm in ((1.01, "pass", "just_inside"), (0.99, "fail", "just_outside")):
    case(R, nm, "1 m sideways step at 10 m/s, max_lateral_error_m 1 %% %s the tracked error %.4f m" %
         ("above" if f > 1 else "below", lat), s, tr,
         {"verdict": verdict, "measured": 1.0 / f, "tolerance": 1e-9,
          "first_violation_us": first_beyond(samples, lat * f)},
         thresholds={"tracking": {"blocking": 1, "max_lateral_error_m": lat * f}})
# Braking at 12 m/s^2 from 20 m/s: the bicycle brakes at most 9 m/s^2 (tracking.max_decel_mps2) and overshoots.
s20 = base_scene("track_brake", ego_v=20.0)
tr = braking(0, 20, 12.0)
tr = {**tr, "t_us": tr["t_us"][::5], "poses": tr["poses"][::5], "speed_mps": tr["speed_mps"][::5]}
lat, lon, samples = tracked_errors(s20, tr)
case(R, "too_hard_braking", "brakes at 12 m/s^2 from 20 m/s (0.5 s samples): the car, at most 9 m/s^2, "
     "overshoots by %.2f m" % lon, s20, tr,
     {"verdict": "fail", "measured": max(lat / 0.5, lon / 1.0), "tolerance": 1e-9,
      "first_violation_us": first_beyond(samples, 0.5)}, thresholds=BLOCK)
case(R, "disabled", "tracking.enabled = 0: not applicable", s, straight(0, 0, 10), {"verdict": "not_applicable"},
     thresholds={"tracking": {"enabled": 0}})
case(R, "not_applicable", "one sample: nothing to track", s1, traj_from(lambda t: (0, 0, 0, 10), horizon_us=0),
     {"verdict": "not_applicable"})


def main():
    for rule, name, c in CASES:
        d = os.path.join(HERE, rule)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, name + ".json"), "w") as f:
            json.dump(c, f, indent=1)
            f.write("\n")
    print("wrote %d cases" % len(CASES))


if __name__ == "__main__":
    main()
