#!/usr/bin/env python3
"""Deterministic generator of the example scenes in this directory (python3 standard library only).

    python3 examples/scenes/make_scenes.py            # rewrites examples/scenes/*.json

The JSON files are the product (they are committed); this script only documents how they were built.
Conventions (docs/scene-format.md): metres, radians, integer microseconds; driving lanes are 3.5 m wide with
boundaries 1.75 m either side of the centreline; the ego pose is its box centre (ref_to_center_m = 0);
ego history at t = -1.5, -1.0, -0.5, 0 s; agent trajectories 0..4 s at 0.5 s; expert futures 0.5..4.0 s.
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
W = 3.5          # lane width, m
H = W / 2        # half lane width, m
US = 1_000_000   # microseconds per second
AGENT_T = [k * 0.5 for k in range(9)]         # 0 .. 4 s
FUTURE_T = [k * 0.5 for k in range(1, 9)]     # 0.5 .. 4 s
HISTORY_T = [-1.5, -1.0, -0.5, 0.0]


def r(x, nd=4):
    v = round(x, nd)
    return 0.0 if v == 0 else v


def pt(x, y):
    return [r(x), r(y)]


def pose(x, y, yaw):
    return [r(x), r(y), r(wrap(yaw), 6)]


def wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


def us(t):
    return int(round(t * US))


# ---------------------------------------------------------------------------------------------- builders

def straight_lane(lid, y, x_from, x_to, left_marking, right_marking, **extra):
    """A straight lane along x from x_from to x_to (travel direction), centred at y."""
    d = 1.0 if x_to > x_from else -1.0
    lane = {
        "id": lid,
        "type": extra.pop("type", "driving"),
        "centerline": [pt(x_from, y), pt(x_to, y)],
        # left of the travel direction is +y when driving east, -y when driving west
        "left": {"polyline": [pt(x_from, y + d * H), pt(x_to, y + d * H)], "marking": left_marking},
        "right": {"polyline": [pt(x_from, y - d * H), pt(x_to, y - d * H)], "marking": right_marking},
    }
    lane.update(extra)
    return lane


def rect(x0, y0, x1, y1):
    """Counter-clockwise rectangle ring."""
    return [pt(x0, y0), pt(x1, y0), pt(x1, y1), pt(x0, y1)]


def ego(x0, y0, v, future):
    """Constant-speed history along +x ending at (x0, y0); `future(t)` -> (x, y, yaw, v)."""
    hist = [{"t_us": us(t), "pose": pose(x0 + v * t, y0, 0.0), "speed_mps": v} for t in HISTORY_T]
    fut = [future(t) for t in FUTURE_T]
    return {
        "id": "ego",
        "footprint": {"length_m": 4.8, "width_m": 2.0, "ref_to_center_m": 0.0},
        "history": hist,
        "expert_future": {
            "t_us": [us(t) for t in FUTURE_T],
            "poses": [pose(x, y, yaw) for (x, y, yaw, _) in fut],
            "speed_mps": [r(s) for (_, _, _, s) in fut],
        },
    }


def braking(x0, y0, v0, a):
    """Straight-line motion along +x with constant deceleration a (> 0) until standstill."""
    t_stop = v0 / a

    def f(t):
        tt = min(t, t_stop)
        return (x0 + v0 * tt - 0.5 * a * tt * tt, y0, 0.0, max(0.0, v0 - a * t))
    return f


def agent(aid, cls, length, width, motion, predicted=False):
    """`motion(t)` -> (x, y, yaw, v) of the box centre."""
    samples = [motion(t) for t in AGENT_T]
    return {
        "id": aid, "class": cls, "length_m": length, "width_m": width,
        "trajectory": {
            "t_us": [us(t) for t in AGENT_T],
            "poses": [pose(x, y, yaw) for (x, y, yaw, _) in samples],
            "speed_mps": [r(v) for (_, _, _, v) in samples],
        },
        "predicted": predicted,
    }


def constant(x0, y0, yaw, v):
    return lambda t: (x0 + v * t * math.cos(yaw), y0 + v * t * math.sin(yaw), yaw, v)


def scene(sid, description, ego_obj, route, mp, agents, sensors=None):
    return {
        "format": "cfgen.scene", "version": 1, "id": sid, "source": "native", "t0_us": 0,
        "meta": {"description": description, "generator": "examples/scenes/make_scenes.py"},
        "ego": ego_obj, "route": route, "map": mp, "agents": agents,
        "sensors": sensors or [],
    }


# ---------------------------------------------------------------------------------------------- scenes

def multi_lane_leader():
    lanes = [
        straight_lane("lane_c", 0.0, -50, 150, "dashed", "dashed", speed_limit_mps=16.7,
                      left_neighbor={"lane_id": "lane_l", "same_direction": True},
                      right_neighbor={"lane_id": "lane_r", "same_direction": True}),
        straight_lane("lane_l", W, -50, 150, "road_edge", "dashed", speed_limit_mps=16.7,
                      right_neighbor={"lane_id": "lane_c", "same_direction": True}),
        straight_lane("lane_r", -W, -50, 150, "dashed", "road_edge", speed_limit_mps=16.7,
                      left_neighbor={"lane_id": "lane_c", "same_direction": True}),
    ]
    return scene(
        "multi_lane_leader",
        "3-lane one-way road; slower leader 25 m ahead in the ego lane, a car beside the ego on the left, right lane free",
        ego(0.0, 0.0, 12.0, braking(0.0, 0.0, 12.0, 1.0)),
        {"polyline": [pt(0, 0), pt(150, 0)], "lane_ids": ["lane_c"], "commands": [{"s_m": 0.0, "command": "follow"}]},
        {"name": "straight_3lane", "lanes": lanes, "drivable": [{"outer": rect(-50, -W - H, 150, W + H)}]},
        [agent("car_lead", "vehicle", 4.5, 1.8, constant(25.0, 0.0, 0.0, 8.0)),
         agent("car_left", "vehicle", 4.6, 1.9, constant(2.0, W, 0.0, 12.0))],
        [{"channel": "rgb_front", "t_us": 0, "path": "camera/rgb_front/multi_lane_leader.jpg"}])


def lane_change_traffic():
    lanes = [
        straight_lane("lane_r", 0.0, -60, 140, "dashed", "road_edge", speed_limit_mps=22.2,
                      left_neighbor={"lane_id": "lane_l", "same_direction": True}),
        straight_lane("lane_l", W, -60, 140, "road_edge", "dashed", speed_limit_mps=22.2,
                      right_neighbor={"lane_id": "lane_r", "same_direction": True}),
    ]
    return scene(
        "lane_change_traffic",
        "2-lane one-way road, ego in the right lane; a fast car 25 m behind in the left lane at +8 m/s closes in "
        "while the ego would be half-way into that lane, which makes a left change unsafe",
        ego(0.0, 0.0, 12.0, braking(0.0, 0.0, 12.0, 0.5)),
        {"polyline": [pt(0, 0), pt(140, 0)], "lane_ids": ["lane_r"], "commands": [{"s_m": 0.0, "command": "follow"}]},
        {"name": "straight_2lane", "lanes": lanes, "drivable": [{"outer": rect(-60, -H, 140, W + H)}]},
        # car_fast 25 m behind (20 m/s vs 12 m/s): a left change takes about 3.7 s and is half-way at 1.8 s, when
        # the car's front is about 5.6 m behind the ego's rear, closing at 8 m/s; so the constant-velocity TTC at
        # the 1.5 s and 2.0 s samples is about 1.0 s and 0.5 s (< 1.5 s) and the footprints meet at about 2.5 s.
        [agent("car_fast", "vehicle", 4.7, 1.9, constant(-25.0, W, 0.0, 20.0)),
         agent("car_lead", "vehicle", 4.5, 1.8, constant(35.0, 0.0, 0.0, 10.0))])


def red_light():
    x_line, x_exit = 20.0, 27.0   # junction between the stop line and the far side of the cross street
    y_lo, y_hi = -H, W + H        # main road edges
    xs, xn = x_line + H, x_exit - H   # cross street lanes: southbound (x = 21.75), northbound (x = 25.25)
    lanes = [
        straight_lane("in_r", 0.0, -60, x_line, "dashed", "road_edge", successors=["j_r"], speed_limit_mps=13.9,
                      left_neighbor={"lane_id": "in_l", "same_direction": True}),
        straight_lane("in_l", W, -60, x_line, "road_edge", "dashed", successors=["j_l"], speed_limit_mps=13.9,
                      right_neighbor={"lane_id": "in_r", "same_direction": True}),
        straight_lane("j_r", 0.0, x_line, x_exit, "none", "none", predecessors=["in_r"], successors=["out_r"],
                      junction_id="j1", turn="straight"),
        straight_lane("j_l", W, x_line, x_exit, "none", "none", predecessors=["in_l"], successors=["out_l"],
                      junction_id="j1", turn="straight"),
        straight_lane("out_r", 0.0, x_exit, 120, "dashed", "road_edge", predecessors=["j_r"], speed_limit_mps=13.9,
                      left_neighbor={"lane_id": "out_l", "same_direction": True}),
        straight_lane("out_l", W, x_exit, 120, "road_edge", "dashed", predecessors=["j_l"], speed_limit_mps=13.9,
                      right_neighbor={"lane_id": "out_r", "same_direction": True}),
    ]
    # Cross street along y (two-way, one lane each way): built as x-lanes in a rotated frame is overkill, so
    # the four straight pieces are written out directly.
    def ylane(lid, x, y_from, y_to, left_marking, right_marking, **extra):
        d = 1.0 if y_to > y_from else -1.0
        lane = {"id": lid, "type": "driving", "centerline": [pt(x, y_from), pt(x, y_to)],
                "left": {"polyline": [pt(x - d * H, y_from), pt(x - d * H, y_to)], "marking": left_marking},
                "right": {"polyline": [pt(x + d * H, y_from), pt(x + d * H, y_to)], "marking": right_marking}}
        lane.update(extra)
        return lane
    lanes += [
        ylane("cross_n_in", xn, -60, y_lo, "double_solid", "road_edge", successors=["j_n"],
              left_neighbor={"lane_id": "cross_s_out", "same_direction": False}),
        ylane("j_n", xn, y_lo, y_hi, "none", "none", predecessors=["cross_n_in"], successors=["cross_n_out"],
              junction_id="j1", turn="straight"),
        ylane("cross_n_out", xn, y_hi, 60, "double_solid", "road_edge", predecessors=["j_n"],
              left_neighbor={"lane_id": "cross_s_in", "same_direction": False}),
        ylane("cross_s_in", xs, 60, y_hi, "double_solid", "road_edge", successors=["j_s"],
              left_neighbor={"lane_id": "cross_n_out", "same_direction": False}),
        ylane("j_s", xs, y_hi, y_lo, "none", "none", predecessors=["cross_s_in"], successors=["cross_s_out"],
              junction_id="j1", turn="straight"),
        ylane("cross_s_out", xs, y_lo, -60, "double_solid", "road_edge", predecessors=["j_s"],
              left_neighbor={"lane_id": "cross_n_in", "same_direction": False}),
    ]
    drivable = [pt(-60, y_lo), pt(x_line, y_lo), pt(x_line, -60), pt(x_exit, -60), pt(x_exit, y_lo), pt(120, y_lo),
                pt(120, y_hi), pt(x_exit, y_hi), pt(x_exit, 60), pt(x_line, 60), pt(x_line, y_hi), pt(-60, y_hi)]
    mp = {
        "name": "t_junction_signalised",
        "lanes": lanes,
        "drivable": [{"outer": drivable}],
        "zones": [{"id": "j1", "kind": "junction", "polygon": rect(x_line, y_lo, x_exit, y_hi)}],
        "stop_lines": [
            {"id": "sl_main", "line": [pt(x_line, y_lo), pt(x_line, y_hi)], "lane_ids": ["in_l", "in_r"],
             "control": "signal", "signal_id": "tl_main"},
            {"id": "sl_north", "line": [pt(x_line + W, y_lo), pt(x_exit, y_lo)], "lane_ids": ["cross_n_in"],
             "control": "signal", "signal_id": "tl_cross"},
            {"id": "sl_south", "line": [pt(x_line, y_hi), pt(x_line + W, y_hi)], "lane_ids": ["cross_s_in"],
             "control": "signal", "signal_id": "tl_cross"},
        ],
        "signals": [
            {"id": "tl_main", "states": [{"t_us": -1_500_000, "state": "red"}], "controlled_lanes": ["in_l", "in_r"],
             "position": pose(x_line - 1.0, y_lo - 2.0, math.pi)},
            {"id": "tl_cross", "states": [{"t_us": -1_500_000, "state": "green"}],
             "controlled_lanes": ["cross_n_in", "cross_s_in"], "position": pose(x_exit + 2.0, y_lo - 1.0, math.pi / 2)},
        ],
    }
    return scene(
        "red_light",
        "ego at 8 m/s 20 m before a stop line whose signal is red for the whole horizon; junction beyond; "
        "left lane with a car waiting; cross traffic on green",
        ego(0.0, 0.0, 8.0, braking(0.0, 0.0, 8.0, 2.0)),
        {"polyline": [pt(0, 0), pt(x_line, 0), pt(x_exit, 0), pt(120, 0)], "lane_ids": ["in_r", "j_r", "out_r"],
         "commands": [{"s_m": x_line, "command": "straight"}]},
        mp,
        [agent("car_cross", "vehicle", 4.5, 1.8, constant(xn, -30.0, math.pi / 2, 8.0)),
         agent("car_wait", "vehicle", 4.5, 1.8, constant(x_line - 3.5, W, 0.0, 0.0))])


def pedestrian_crosswalk():
    lanes = [
        straight_lane("lane_e", 0.0, -60, 100, "double_solid", "road_edge", speed_limit_mps=13.9,
                      left_neighbor={"lane_id": "lane_w", "same_direction": False}),
        straight_lane("lane_w", W, 100, -60, "double_solid", "road_edge", speed_limit_mps=13.9,
                      left_neighbor={"lane_id": "lane_e", "same_direction": False}),
        {"id": "sidewalk_s", "type": "sidewalk", "centerline": [pt(-60, -H - 1.0), pt(100, -H - 1.0)],
         "left": {"polyline": [pt(-60, -H), pt(100, -H)], "marking": "road_edge"},
         "right": {"polyline": [pt(-60, -H - 2.0), pt(100, -H - 2.0)], "marking": "none"}},
        {"id": "sidewalk_n", "type": "sidewalk", "centerline": [pt(100, W + H + 1.0), pt(-60, W + H + 1.0)],
         "left": {"polyline": [pt(100, W + H), pt(-60, W + H)], "marking": "road_edge"},
         "right": {"polyline": [pt(100, W + H + 2.0), pt(-60, W + H + 2.0)], "marking": "none"}},
    ]
    mp = {
        "name": "urban_two_way",
        "lanes": lanes,
        "drivable": [{"outer": rect(-60, -H, 100, W + H)}],
        "crosswalks": [{"id": "cw1", "polygon": rect(15.0, -H - 2.0, 19.0, W + H + 2.0)}],
    }
    return scene(
        "pedestrian_crosswalk",
        "two-way urban road; crosswalk 15 m ahead with a pedestrian crossing at 1.4 m/s, now in the ego lane",
        ego(0.0, 0.0, 6.0, braking(0.0, 0.0, 6.0, 1.6)),
        {"polyline": [pt(0, 0), pt(100, 0)], "lane_ids": ["lane_e"], "commands": [{"s_m": 0.0, "command": "follow"}]},
        mp,
        [agent("ped1", "pedestrian", 0.5, 0.5, constant(17.0, -1.0, math.pi / 2, 1.4)),
         agent("car_oncoming", "vehicle", 4.5, 1.8, constant(70.0, W, math.pi, 7.0))])


def blocked_lane():
    lanes = [
        straight_lane("lane_r", 0.0, -60, 120, "dashed", "road_edge", speed_limit_mps=13.9,
                      left_neighbor={"lane_id": "lane_l", "same_direction": True}),
        straight_lane("lane_l", W, -60, 120, "road_edge", "dashed", speed_limit_mps=13.9,
                      right_neighbor={"lane_id": "lane_r", "same_direction": True}),
    ]
    t_change = 2.5  # s, duration of the expert's lane change to the left

    def expert(t):
        u = min(t / t_change, 1.0)
        y = W * (3 * u * u - 2 * u ** 3)
        dy = W * (6 * u - 6 * u * u) / t_change if t < t_change else 0.0
        v = 6.0 - 0.4 * t
        x = 6.0 * t - 0.2 * t * t
        return (x, y, math.atan2(dy, v), math.hypot(v, dy))

    parked = {"id": "car_parked", "class": "vehicle", "length_m": 4.5, "width_m": 1.8,
              "state": {"pose": pose(16.5, 0.0, 0.0), "speed_mps": 0.0}}
    return scene(
        "blocked_lane",
        "ego lane blocked by a parked car 12 m ahead (bumper to bumper); free same-direction lane on the left "
        "behind a dashed line",
        ego(0.0, 0.0, 6.0, expert),
        {"polyline": [pt(0, 0), pt(120, 0)], "lane_ids": ["lane_r"], "commands": [{"s_m": 0.0, "command": "follow"}]},
        {"name": "straight_2lane", "lanes": lanes, "drivable": [{"outer": rect(-60, -H, 120, W + H)}]},
        [parked])


ARMS = ["W", "S", "E", "N"]   # counter-clockwise; arm k is arm W rotated by k * 90 degrees
J = 10.5                      # half size of the junction box, m (corner curb radius J - W = 7 m)
ARM_LEN = 80.0


def rot(p, k):
    x, y = p
    for _ in range(k % 4):
        x, y = -y, x
    return (x, y)


def arc(cx, cy, radius, a0, a1, n):
    return [(cx + radius * math.cos(a0 + (a1 - a0) * i / n), cy + radius * math.sin(a0 + (a1 - a0) * i / n))
            for i in range(n + 1)]


def intersection_turn():
    lanes = []
    # Canonical geometry for the west arm (incoming lane drives east at y = -H), rotated for the others.
    left_c, left_r = (-J, J), J + H            # left turn: centre and centreline radius
    right_c, right_r = (-J, -J), J - H         # right turn
    canon = {
        "in": [(-ARM_LEN, -H), (-J, -H)], "in_l": [(-ARM_LEN, 0.0), (-J, 0.0)], "in_r": [(-ARM_LEN, -W), (-J, -W)],
        "out": [(-J, H), (-ARM_LEN, H)], "out_l": [(-J, 0.0), (-ARM_LEN, 0.0)], "out_r": [(-J, W), (-ARM_LEN, W)],
        "straight": [(-J, -H), (J, -H)], "straight_l": [(-J, 0.0), (J, 0.0)], "straight_r": [(-J, -W), (J, -W)],
        "left": arc(*left_c, left_r, -math.pi / 2, 0.0, 18),
        "left_l": arc(*left_c, left_r - H, -math.pi / 2, 0.0, 18),
        "left_r": arc(*left_c, left_r + H, -math.pi / 2, 0.0, 18),
        "right": arc(*right_c, right_r, math.pi / 2, 0.0, 12),
        "right_l": arc(*right_c, right_r + H, math.pi / 2, 0.0, 12),
        "right_r": arc(*right_c, right_r - H, math.pi / 2, 0.0, 12),
    }

    def poly(key, k):
        return [pt(*rot(p, k)) for p in canon[key]]

    turns = [("left", 3), ("straight", 2), ("right", 1)]  # target arm = k + offset
    for k, a in enumerate(ARMS):
        conn = [f"{a}_{ARMS[(k + off) % 4]}" for _, off in turns]
        feeders = [f"{ARMS[(k - off) % 4]}_{a}" for _, off in turns]
        lanes.append({"id": f"{a}_in", "type": "driving", "centerline": poly("in", k),
                      "left": {"polyline": poly("in_l", k), "marking": "double_solid"},
                      "right": {"polyline": poly("in_r", k), "marking": "road_edge"},
                      "speed_limit_mps": 13.9, "successors": conn,
                      "left_neighbor": {"lane_id": f"{a}_out", "same_direction": False}})
        lanes.append({"id": f"{a}_out", "type": "driving", "centerline": poly("out", k),
                      "left": {"polyline": poly("out_l", k), "marking": "double_solid"},
                      "right": {"polyline": poly("out_r", k), "marking": "road_edge"},
                      "speed_limit_mps": 13.9, "predecessors": feeders,
                      "left_neighbor": {"lane_id": f"{a}_in", "same_direction": False}})
        for (turn, off), cid in zip(turns, conn):
            lanes.append({"id": cid, "type": "driving", "centerline": poly(turn, k),
                          "left": {"polyline": poly(turn + "_l", k), "marking": "none"},
                          "right": {"polyline": poly(turn + "_r", k), "marking": "none"},
                          "predecessors": [f"{a}_in"], "successors": [f"{ARMS[(k + off) % 4]}_out"],
                          "junction_id": "J", "turn": turn})

    fillet = arc(-J, -J, J - W, math.pi / 2, 0.0, 6)   # south-west curb corner, (-J, -W) .. (-W, -J)
    drivable, junction = [], []
    for k in range(4):
        drivable += [pt(*rot(p, k)) for p in [(-ARM_LEN, W), (-ARM_LEN, -W)] + fillet]
        junction += [pt(*rot(p, k)) for p in fillet]

    stop_lines, signals = [], []
    for k, a in enumerate(ARMS):
        green = a in ("W", "E")
        stop_lines.append({"id": f"sl_{a}", "line": [pt(*rot((-J, 0.0), k)), pt(*rot((-J, -W), k))],
                           "lane_ids": [f"{a}_in"], "control": "signal", "signal_id": f"tl_{a}"})
        signals.append({"id": f"tl_{a}", "states": [{"t_us": -1_500_000, "state": "green" if green else "red"}],
                        "controlled_lanes": [f"{a}_in"],
                        "position": pose(*rot((-J - 1.0, -W - 1.5), k), k * math.pi / 2)})

    # Ego on W_in 19.5 m before the junction, turning left into N_out; route and expert follow W_in, W_N, N_out.
    x0, v0, dec = -30.0, 7.0, 0.3
    s_turn = -J - x0                       # route arc length where the junction starts
    arc_len = left_r * math.pi / 2

    def along_route(s):
        if s <= s_turn:
            return (x0 + s, -H, 0.0)
        if s <= s_turn + arc_len:
            a = -math.pi / 2 + (s - s_turn) / left_r
            return (left_c[0] + left_r * math.cos(a), left_c[1] + left_r * math.sin(a), a + math.pi / 2)
        return (H, J + (s - s_turn - arc_len), math.pi / 2)

    def expert(t):
        s = v0 * t - 0.5 * dec * t * t
        x, y, yaw = along_route(s)
        return (x, y, yaw, v0 - dec * t)

    route = [pt(x0, -H)] + [pt(*p) for p in canon["left"]] + [pt(H, ARM_LEN)]
    mp = {"name": "four_way_signalised", "lanes": lanes, "drivable": [{"outer": drivable}],
          "zones": [{"id": "J", "kind": "junction", "polygon": junction}],
          "stop_lines": stop_lines, "signals": signals}
    return scene(
        "intersection_turn",
        "4-way signalised intersection; ego on green, route turning left through the junction; oncoming car "
        "60 m beyond the junction",
        ego(x0, -H, v0, expert),
        {"polyline": route, "lane_ids": ["W_in", "W_N", "N_out"], "commands": [{"s_m": r(s_turn), "command": "left"}]},
        mp,
        [agent("car_oncoming", "vehicle", 4.6, 1.9, constant(70.0, H, math.pi, 10.0))])


# ---------------------------------------------------------------------------------------------- output

def dump(value, indent=0):
    """Two-space JSON with arrays of scalars on one line (like cfgen's own writer)."""
    pad = " " * (indent + 2)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [pad + json.dumps(k) + ": " + dump(v, indent + 2) for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    if isinstance(value, list):
        if all(not isinstance(v, (dict, list)) for v in value):
            return "[" + ", ".join(dump(v) for v in value) + "]"
        if all(isinstance(v, list) and all(not isinstance(x, (dict, list)) for x in v) for v in value) \
                and len(value) <= 4:
            return "[" + ", ".join(dump(v) for v in value) + "]"
        return "[\n" + ",\n".join(pad + dump(v, indent + 2) for v in value) + "\n" + " " * indent + "]"
    if isinstance(value, float):
        return repr(value)
    return json.dumps(value)


def main():
    for make in (multi_lane_leader, lane_change_traffic, red_light, pedestrian_crosswalk, blocked_lane,
                 intersection_turn):
        s = make()
        with open(os.path.join(HERE, s["id"] + ".json"), "w", encoding="utf-8") as f:
            f.write(dump(s) + "\n")


if __name__ == "__main__":
    main()
