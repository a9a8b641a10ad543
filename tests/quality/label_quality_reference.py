#!/usr/bin/env python3
# Verbatim copy of ../shared/tools/label-quality.py (the reference reading of a tuple for issue 16, point 7), kept
# here so that a clean checkout can compare `cfgen audit --quality` with it (tests/quality/compare_with_reference.py).
"""label-quality.py TUPLES.jsonl [...]: how often realistic traffic trips cfgen's own labels.

Reads cfgen tuples and prints, per file and overall: the share of expert (reference) tuples with a
failing rule (an expert that drove safely in the log should not fail), the share of non-executable
tuples whose fallback target fails its own check (the fallback is the supervision target), and holds
(stop / stop and wait / yield / follow the route and wait with a stationary candidate) rejected by
traffic.blocked_lane. Each with the failing rules counted. Exit 0 always: it measures, it does not judge.
"""
import collections, json, sys


def fails(rules):
    return [r["rule"] for r in rules or [] if r.get("verdict") == "fail"]


def main(paths):
    tot = collections.Counter()
    why = {k: collections.Counter() for k in ("expert", "fallback")}
    for p in paths:
        for line in open(p):
            t = json.loads(line)
            if t.get("origin") == "reference":
                tot["experts"] += 1
                f = fails(t.get("rules"))
                if f:
                    tot["experts_flagged"] += 1
                    why["expert"].update(f)
            elif not t.get("executable") and t.get("fallback"):
                tot["rejected"] += 1
                fb = t["fallback"]
                unsafe = (t.get("fallback_safe") is False) if "fallback_safe" in t else bool(fails(fb.get("rules")))
                if unsafe:
                    tot["unsafe_fallbacks"] += 1
                    why["fallback"].update(fails(fb.get("rules")))
            cand = t.get("candidate") or {}
            if (t.get("instruction", {}).get("class_id") in ("stop", "stop_and_wait", "yield", "follow_the_route_and_wait")
                    and cand.get("speed") and max(abs(v) for v in cand["speed"]) < 0.05
                    and "traffic.blocked_lane" in fails(t.get("rules"))):
                tot["holds_rejected_by_blocked_lane"] += 1
    pct = lambda a, b: "%d/%d (%.1f %%)" % (a, b, 100.0 * a / b) if b else "0/0"
    print("experts flagged:   ", pct(tot["experts_flagged"], tot["experts"]), dict(why["expert"].most_common()))
    print("unsafe fallbacks:  ", pct(tot["unsafe_fallbacks"], tot["rejected"]), dict(why["fallback"].most_common()))
    print("stationary holds rejected by traffic.blocked_lane:", tot["holds_rejected_by_blocked_lane"])


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
