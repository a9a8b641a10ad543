#!/usr/bin/env python3
"""Writes the hand-made CommonRoad test scenarios of tests/data/commonroad/ (stdlib only, deterministic).

  urban_2020a.xml    2020a: every lanelet kind (driving, opposite-direction neighbour, sidewalk, crosswalk,
                     bicycle lane), markings, a stop line without points (traffic light with an offset), a
                     stop line with points (stop sign), a speed-limit sign, an intersection, dynamic
                     obstacles (car with a lane change, truck, pedestrian circle), a static obstacle and a
                     planning problem whose initial state is obstacle 100.
  highway_2018b.xml  2018b: <obstacle> with <role>, <speedLimit>, a root tags attribute, a shape with an
                     offset centre, an obstacle without initialState, no planning problem.
  misc_0p04.xml      2020a at 0.04 s steps: userBidirectional, userOneWay (bicycle), a yield sign on a stop
                     line, history interpolated between steps.
  unknown_elements.xml  2020a with unknown elements (two of one kind, one of another) and an occupancySet.
  bad_*.xml          malformed files, one problem each (tests assert file:line and element path).
Run: python3 make_scenarios.py (from this folder).
"""
import math

def pt(x, y, ind="        "):
    return f"{ind}<point>\n{ind}  <x>{x:g}</x>\n{ind}  <y>{y:g}</y>\n{ind}</point>\n"

def bound(tag, pts, marking=None):
    s = f"    <{tag}>\n" + "".join(pt(x, y, "      ") for x, y in pts)
    if marking:
        s += f"      <lineMarking>{marking}</lineMarking>\n"
    return s + f"    </{tag}>\n"

def lanelet(i, left, right, lm=None, rm=None, extra="", types=("urban",)):
    s = f'  <lanelet id="{i}">\n' + bound("leftBound", left, lm) + bound("rightBound", right, rm) + extra
    for t in types:
        s += f"    <laneletType>{t}</laneletType>\n"
    return s + "  </lanelet>\n"

def xs(x0, x1, n=3):
    return [x0 + (x1 - x0) * k / (n - 1) for k in range(n)]

def line(x0, x1, y, n=3):
    return [(x, y) for x in xs(x0, x1, n)]

def state(k, x, y, yaw, v=None, tag="state", ind="      "):
    s = f"{ind}<{tag}>\n{ind}  <position>\n" + pt(x, y, ind + "    ") + f"{ind}  </position>\n"
    s += f"{ind}  <orientation>\n{ind}    <exact>{yaw:.6f}</exact>\n{ind}  </orientation>\n"
    s += f"{ind}  <time>\n{ind}    <exact>{k}</exact>\n{ind}  </time>\n"
    if v is not None:
        s += f"{ind}  <velocity>\n{ind}    <exact>{v:g}</exact>\n{ind}  </velocity>\n"
    return s + f"{ind}</{tag}>\n"

def rect(l, w, extra=""):
    return f"    <shape>\n      <rectangle>\n        <length>{l:g}</length>\n        <width>{w:g}</width>\n{extra}      </rectangle>\n    </shape>\n"

def dyn(i, typ, shape, states, tag="dynamicObstacle", role=None):
    s = f'  <{tag} id="{i}">\n'
    if role:
        s += f"    <role>{role}</role>\n"
    s += f"    <type>{typ}</type>\n" + shape
    if states[0] is not None:
        s += state(*states[0], tag="initialState", ind="    ")
    if len(states) > 1:
        s += "    <trajectory>\n" + "".join(state(*st) for st in states[1:]) + "    </trajectory>\n"
    return s + f"  </{tag}>\n"

def ego_100(k):
    """Obstacle 100: 10 m/s along +x in lanelet 1, lane change to lanelet 2 between steps 30 and 50."""
    x = 10.0 + 1.0 * k
    if k < 30:
        y, yaw = -1.75, 0.0
    elif k <= 50:
        y, yaw = -1.75 + 3.5 * (k - 30) / 20.0, math.atan2(3.5 / 20.0, 1.0)
    else:
        y, yaw = 1.75, 0.0
    return (k, x, y, yaw, 10.0)

def urban():
    h = ('<?xml version="1.0" ?>\n<commonRoad author="cfgen tests" benchmarkID="DEU_Test-1_1_T-1" '
         'commonRoadVersion="2020a" date="2024-01-01" source="hand-made" timeStepSize="0.1">\n'
         "  <location>\n    <geoNameId>0</geoNameId>\n    <gpsLatitude>0</gpsLatitude>\n"
         "    <gpsLongitude>0</gpsLongitude>\n  </location>\n  <scenarioTags>\n    <urban/>\n"
         "    <intersection/>\n  </scenarioTags>\n")
    s = h
    # 1: right driving lane (+x), 2: left driving lane (+x), 3: opposite direction (-x, left bounds shared)
    s += lanelet(1, line(0, 100, 0), line(0, 100, -3.5), "dashed", "solid",
                 '    <successor ref="4"/>\n    <adjacentLeft ref="2" drivingDir="same"/>\n'
                 '    <trafficSignRef ref="301"/>\n')
    s += lanelet(2, line(0, 100, 3.5), line(0, 100, 0), "broad_solid", "dashed",
                 '    <successor ref="5"/>\n    <adjacentLeft ref="3" drivingDir="opposite"/>\n'
                 '    <adjacentRight ref="1" drivingDir="same"/>\n')
    s += lanelet(3, line(100, 0, 3.5), line(100, 0, 7.0), "broad_solid", "solid",
                 '    <adjacentLeft ref="2" drivingDir="opposite"/>\n')
    # 4: after 1, stop line without points, controlled by light 200 (offset 7)
    s += lanelet(4, line(100, 150, 0), line(100, 150, -3.5), "dashed", "solid",
                 '    <predecessor ref="1"/>\n    <successor ref="8"/>\n    <adjacentLeft ref="5" drivingDir="same"/>\n'
                 "    <stopLine>\n      <lineMarking>solid</lineMarking>\n      <trafficLightRef ref=\"200\"/>\n    </stopLine>\n"
                 '    <trafficLightRef ref="200"/>\n')
    # 5: after 2, stop line with points, stop sign 300
    s += lanelet(5, line(100, 150, 3.5), line(100, 150, 0), "solid", "dashed",
                 '    <predecessor ref="2"/>\n    <adjacentRight ref="4" drivingDir="same"/>\n'
                 "    <stopLine>\n" + pt(148, 3.5, "      ") + pt(148, 0, "      ") +
                 "      <lineMarking>solid</lineMarking>\n      <trafficSignRef ref=\"300\"/>\n    </stopLine>\n"
                 '    <trafficSignRef ref="300"/>\n')
    s += lanelet(6, line(0, 100, -3.5), line(0, 100, -5.5), "solid", None, types=("sidewalk",))
    s += lanelet(7, [(163, 3.5), (163, -3.5)], [(160, 3.5), (160, -3.5)], types=("crosswalk",))
    s += lanelet(8, line(150, 170, 0), line(150, 170, -3.5), "dashed", "solid", '    <predecessor ref="4"/>\n')
    s += lanelet(9, line(0, 100, -5.5), line(0, 100, -7.5), None, None, types=("bicycleLane",))
    # Signs, light, intersection
    s += ('  <trafficSign id="300">\n    <trafficSignElement>\n      <trafficSignID>206</trafficSignID>\n'
          "    </trafficSignElement>\n  </trafficSign>\n")
    s += ('  <trafficSign id="301">\n    <trafficSignElement>\n      <trafficSignID>274</trafficSignID>\n'
          "      <additionalValue>13.89</additionalValue>\n    </trafficSignElement>\n"
          "    <position>\n" + pt(2, -4, "      ") + "    </position>\n    <virtual>false</virtual>\n  </trafficSign>\n")
    s += ('  <trafficLight id="200">\n    <cycle>\n'
          "      <cycleElement>\n        <duration>20</duration>\n        <color>red</color>\n      </cycleElement>\n"
          "      <cycleElement>\n        <duration>30</duration>\n        <color>green</color>\n      </cycleElement>\n"
          "      <cycleElement>\n        <duration>5</duration>\n        <color>yellow</color>\n      </cycleElement>\n"
          "      <timeOffset>7</timeOffset>\n    </cycle>\n    <position>\n" + pt(150, -4, "      ") +
          "    </position>\n    <active>true</active>\n  </trafficLight>\n")
    s += ('  <intersection id="400">\n    <incoming id="401">\n      <incomingLanelet ref="4"/>\n'
          '      <successorsStraight ref="8"/>\n    </incoming>\n    <crossing>\n      <crossingLanelet ref="7"/>\n'
          "    </crossing>\n  </intersection>\n")
    s += ('  <staticObstacle id="110">\n    <type>parkedVehicle</type>\n' + rect(4.0, 1.8) +
          state(0, 80, -4.5, 0.0, 0.0, tag="initialState", ind="    ") + "  </staticObstacle>\n")
    s += dyn(100, "car", rect(4.5, 1.8), [ego_100(k) for k in range(0, 81)])
    s += dyn(101, "truck", rect(8.0, 2.5), [(k, 40.0 + 0.8 * k, 1.75, 0.0, 8.0) for k in range(0, 61)])
    circle = "    <shape>\n      <circle>\n        <radius>0.3</radius>\n      </circle>\n    </shape>\n"
    s += dyn(102, "pedestrian", circle, [(k, 50.0, -5.0 + 0.01 * k, math.pi / 2, 0.1) for k in range(10, 31)])
    s += ('  <planningProblem id="500">\n' + state(0, 10, -1.75, 0.0, 10.0, tag="initialState", ind="    ") +
          "    <goalState>\n      <position>\n        <lanelet ref=\"5\"/>\n      </position>\n"
          "      <time>\n        <intervalStart>60</intervalStart>\n        <intervalEnd>80</intervalEnd>\n"
          "      </time>\n    </goalState>\n  </planningProblem>\n")
    return s + "</commonRoad>\n"

def highway_2018b():
    s = ('<?xml version="1.0" ?>\n<commonRoad benchmarkID="USA_Test-2_1_T-1" commonRoadVersion="2018b" '
         'date="2018-01-01" author="cfgen tests" affiliation="" source="hand-made" tags="highway multi_lane" '
         'timeStepSize="0.1">\n')
    s += lanelet(10, line(0, 200, 0, 5), line(0, 200, -3.7, 5), "dashed", "solid",
                 '    <adjacentLeft ref="11" drivingDir="same"/>\n    <speedLimit>30</speedLimit>\n', types=())
    s += lanelet(11, line(0, 200, 3.7, 5), line(0, 200, 0, 5), "solid", "dashed",
                 '    <adjacentRight ref="10" drivingDir="same"/>\n    <speedLimit>30</speedLimit>\n', types=())
    s += dyn(20, "car", rect(4.0, 2.0), [(k, 5.0 + 2.0 * k, -1.85, 0.0, 20.0) for k in range(0, 61)],
             tag="obstacle", role="dynamic")
    s += dyn(21, "parkedVehicle", rect(5.0, 2.0), [(0, 150.0, -1.85, 0.0, 0.0)], tag="obstacle", role="static")
    offset = "        <center>\n          <x>0.5</x>\n          <y>0</y>\n        </center>\n"
    s += dyn(22, "car", rect(4.0, 2.0, offset), [None] + [(k, 30.0 + 1.5 * k, 1.85, 0.0, 15.0) for k in range(0, 51)],
             tag="obstacle", role="dynamic")
    return s + "</commonRoad>\n"

def misc_0p04():
    """2020a at 0.04 s (highD rate): a bidirectional lanelet, a bicycle-only lanelet, a yield sign on a stop
    line; obstacle 40 at 10 m/s for 6 s (steps 0..150)."""
    s = ('<?xml version="1.0" ?>\n<commonRoad benchmarkID="DEU_Misc-1_1_T-1" commonRoadVersion="2020a" '
         'timeStepSize="0.04">\n')
    s += lanelet(1, line(0, 100, 0), line(0, 100, -3.5), "dashed", "solid",
                 '    <successor ref="3"/>\n    <userBidirectional>vehicle</userBidirectional>\n')
    s += lanelet(2, line(0, 100, -3.5), line(0, 100, -5.0), "solid", None, '    <userOneWay>bicycle</userOneWay>\n')
    s += lanelet(3, line(100, 130, 0), line(100, 130, -3.5), "dashed", "solid",
                 '    <predecessor ref="1"/>\n    <stopLine>\n      <lineMarking>solid</lineMarking>\n'
                 '      <trafficSignRef ref="60"/>\n    </stopLine>\n')
    s += ('  <trafficSign id="60">\n    <trafficSignElement>\n      <trafficSignID>205</trafficSignID>\n'
          "    </trafficSignElement>\n  </trafficSign>\n")
    s += dyn(40, "car", rect(4.0, 1.8), [(k, 0.4 * k, -1.75, 0.0, 10.0) for k in range(0, 151)])
    return s + "</commonRoad>\n"

def minimal(body, version="2020a", extra_root=""):
    return ('<?xml version="1.0" ?>\n<commonRoad benchmarkID="ZAM_Bad-1_1_T-1" commonRoadVersion="' + version +
            '" timeStepSize="0.1"' + extra_root + '>\n' + body + "</commonRoad>\n")

def good_lanelet(i=1, extra=""):
    return lanelet(i, line(0, 50, 0), line(0, 50, -3.5), "dashed", "solid", extra)

def unknown_elements():
    body = good_lanelet(1, "    <fooBar/>\n") + good_lanelet(2, "    <fooBar>x</fooBar>\n    <bazQux/>\n")
    body += ('  <dynamicObstacle id="30">\n    <type>car</type>\n' + rect(4, 2) +
             state(0, 5, -1.75, 0.0, 5.0, tag="initialState", ind="    ") +
             "    <occupancySet>\n      <occupancy/>\n    </occupancySet>\n  </dynamicObstacle>\n")
    return minimal(body)

FILES = {
    "urban_2020a.xml": urban(),
    "highway_2018b.xml": highway_2018b(),
    "unknown_elements.xml": unknown_elements(),
    "misc_0p04.xml": misc_0p04(),
    # line 7: <x>abc</x> in the second point of lanelet 1's leftBound
    "bad_number.xml": minimal(good_lanelet(1).replace("<x>25</x>", "<x>abc</x>", 1)),
    "bad_ref.xml": minimal(good_lanelet(1, '    <successor ref="99"/>\n')),
    "bad_xml.xml": minimal(good_lanelet(1)).replace("</rightBound>", "</rightBund>", 1),
    "bad_version.xml": minimal(good_lanelet(1), version="2025z"),
    "bad_trajectory.xml": minimal(good_lanelet(1) + dyn(31, "car", rect(4, 2), [(0, 1, -1.75, 0, 1), (2, 2, -1.75, 0, 1), (1, 3, -1.75, 0, 1)])),
    "bad_duplicate_id.xml": minimal(good_lanelet(1) + good_lanelet(1)),
}

if __name__ == "__main__":
    for name, text in FILES.items():
        with open(name, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
