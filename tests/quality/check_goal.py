#!/usr/bin/env python3
"""check_goal.py QUALITY.json MAX_FLAGGED_SCENES_PCT MAX_UNSAFE_FALLBACKS_PCT: the goal of issue 16, point 7 on
the label corpus (`cfgen audit --quality --json` output of scripts/label-corpus.sh): experts flagged in at most
MAX_FLAGGED_SCENES_PCT % of the scenes and unsafe fallbacks in at most MAX_UNSAFE_FALLBACKS_PCT % of the
non-executable tuples. Prints the measured rates, overall and per file; exit 1 when a goal is missed.
"""
import json
import sys


def pct(a, b):
    return 100.0 * a / b if b else 0.0


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    with open(argv[1]) as f:
        q = json.load(f)
    max_flagged, max_unsafe = float(argv[2]), float(argv[3])
    for name, c in [("all", q)] + sorted(q["groups"].items()):
        print("%-40s experts flagged in %d/%d scenes (%.1f %%), unsafe fallbacks %d/%d (%.1f %%)" % (
            name, c["scenes_with_flagged_expert"], c["scenes"], pct(c["scenes_with_flagged_expert"], c["scenes"]),
            c["unsafe_fallbacks"], c["rejected"], pct(c["unsafe_fallbacks"], c["rejected"])))
    flagged = pct(q["scenes_with_flagged_expert"], q["scenes"])
    unsafe = pct(q["unsafe_fallbacks"], q["rejected"])
    ok = True
    if q["scenes"] == 0 or q["rejected"] == 0:
        print("goal not measurable: the corpus has %d scenes and %d non-executable tuples" % (q["scenes"], q["rejected"]))
        ok = False
    if flagged > max_flagged:
        print("goal missed: experts flagged in %.1f %% of scenes > %.1f %%" % (flagged, max_flagged))
        ok = False
    if unsafe > max_unsafe:
        print("goal missed: unsafe fallbacks in %.1f %% of non-executable tuples > %.1f %%" % (unsafe, max_unsafe))
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
