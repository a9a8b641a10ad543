#!/usr/bin/env python3
"""compare_with_reference.py CFGEN TUPLES.jsonl...: `cfgen audit --quality --json` must give exactly the counts
of the reference reading (label_quality_reference.py, a copy of ../shared/tools/label-quality.py) on the same
files: experts and flagged experts, non-executable tuples and unsafe fallbacks, the failing rules of each, and
stationary holds rejected by traffic.blocked_lane. Prints both readings; exit 0 when they agree, 1 otherwise
(each difference named), 2 when a program fails.
"""
import ast
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
RATE = re.compile(r"^(experts flagged|unsafe fallbacks):\s+(\d+)/(\d+)(?: \([0-9.]+ %\))?\s+(\{.*\})$")
HOLDS = re.compile(r"^stationary holds rejected by traffic\.blocked_lane: (\d+)$")


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.stderr.write("%s: exit %d\n%s" % (" ".join(cmd), p.returncode, p.stderr))
        sys.exit(2)
    return p.stdout


def reference_counts(files):
    out = run([sys.executable, os.path.join(HERE, "label_quality_reference.py")] + files)
    got = {}
    for line in out.splitlines():
        m = RATE.match(line)
        if m:
            key = "experts" if m.group(1) == "experts flagged" else "fallbacks"
            got[key] = (int(m.group(2)), int(m.group(3)), ast.literal_eval(m.group(4)))
        m = HOLDS.match(line)
        if m:
            got["holds"] = int(m.group(1))
    if set(got) != {"experts", "fallbacks", "holds"}:
        sys.stderr.write("unexpected reference output:\n" + out)
        sys.exit(2)
    return {
        "experts_flagged": got["experts"][0], "experts": got["experts"][1], "expert_rules": got["experts"][2],
        "unsafe_fallbacks": got["fallbacks"][0], "rejected": got["fallbacks"][1], "fallback_rules": got["fallbacks"][2],
        "holds_rejected_by_blocked_lane": got["holds"],
    }


def cfgen_counts(cfgen, files):
    q = json.loads(run([cfgen, "audit", "--quality", "--json"] + files))
    out = {k: q[k] for k in ("experts_flagged", "experts", "unsafe_fallbacks", "rejected",
                             "holds_rejected_by_blocked_lane")}
    out["expert_rules"] = {k: v["tuples"] for k, v in q["expert_rules"].items()}
    out["fallback_rules"] = {k: v["tuples"] for k, v in q["fallback_rules"].items()}
    return out


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    cfgen, files = argv[1], argv[2:]
    ref, ours = reference_counts(files), cfgen_counts(cfgen, files)
    print("reference:", json.dumps(ref, sort_keys=True))
    print("cfgen:    ", json.dumps(ours, sort_keys=True))
    diffs = [k for k in sorted(ref) if ref[k] != ours[k]]
    for k in diffs:
        print("differs: %s: reference %r, cfgen %r" % (k, ref[k], ours[k]))
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
