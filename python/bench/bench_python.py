#!/usr/bin/env python3
"""Python-side figures of issue 14 (docs/performance.md, "Python package"): Scene.check throughput on the
bench_rules scene for batches of 1,024 candidates (jobs 1 and 2), the Python overhead per batch (wall time
of the call minus the C++ check time it reports, over the C++ time), cfgen.reward on the same batch, and
ShardDataset samples/s per worker (InternVL JSONL and WebDataset tar, no images).

    PYTHONPATH=build/python python3 python/bench/bench_python.py --build build [--json]

A measurement script, not a test (no timed assertions); the C++ side is bench_python_batch (Google
Benchmark). The candidate formula is the one of bench_python_batch.cpp.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import cfgen

T = np.arange(1, 9) * 0.5


def batch(n=1024):
    i = np.arange(n)
    dy = -3.5 + 7.0 * ((i * 37) % 64) / 63.0
    v = 6.0 + 8.0 * ((i * 11) % 32) / 31.0
    f = np.minimum(1.0, T / 3.0)
    paths = np.zeros((n, 8, 2))
    paths[:, :, 0] = v[:, None] * T
    paths[:, :, 1] = dy[:, None] * (3 * f * f - 2 * f * f * f)
    return paths, np.repeat(v[:, None], 8, axis=1)


def bench_check(scene, reps):
    paths, speeds = batch()
    scene.check(paths, speeds)  # builds the scene geometry once
    out = {}
    for jobs in (1, 2):
        walls, cores, cpus = [], [], []
        for _ in range(reps):
            c0, t0 = time.process_time(), time.perf_counter()
            r = scene.check(paths, speeds, jobs=jobs)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
            cores.append(r.check_seconds)
        w, c, cpu = statistics.median(walls), statistics.median(cores), statistics.median(cpus)
        over = statistics.median([(a - b) / b for a, b in zip(walls, cores)])
        out[f"jobs{jobs}"] = {"batch_ms": w * 1e3, "candidates_per_s": len(paths) / w, "cpp_ms": c * 1e3,
                              "cpu_ms": cpu * 1e3, "candidates_per_cpu_s": len(paths) / cpu,
                              "python_overhead_pct": 100 * over, "executable": int(r.executable.sum())}
    return out


def bench_reward(scene, reps):
    paths, speeds = batch()
    texts = ["change to the left lane"] * len(paths)
    scores = np.full(len(paths), 0.8)
    cfgen.reward(scene, texts, paths, speeds, scores)
    walls, cpus = [], []
    for _ in range(reps):
        c0, t0 = time.process_time(), time.perf_counter()
        cfgen.reward(scene, texts, paths, speeds, scores, group_size=8)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    w, cpu = statistics.median(walls), statistics.median(cpus)
    return {"batch_ms": w * 1e3, "samples_per_s": len(paths) / w, "samples_per_cpu_s": len(paths) / cpu}


def make_shards(cli, tmp, n_target):
    """Real tuples (examples, all classes) replicated under new scene ids to ~n_target, exported."""
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    base = os.path.join(tmp, "base.jsonl")
    subprocess.run([cli, "generate", os.path.join(repo, "examples", "scenes"), "--all-classes", "-o", base],
                   check=True, capture_output=True)
    lines = [json.loads(l) for l in open(base)]
    big = os.path.join(tmp, "big.jsonl")
    n = 0
    with open(big, "w") as f:
        k = 0
        while n < n_target:
            for t in lines:
                t = dict(t, scene_id=f"{t['scene_id']}_{k}", tuple_id=f"{t['tuple_id']}_{k}")
                f.write(json.dumps(t, separators=(",", ":")) + "\n")
                n += 1
            k += 1
    dirs = {}
    for fmt in ("internvl", "webdataset"):
        d = os.path.join(tmp, fmt)
        subprocess.run([cli, "export", big, "--format", fmt, "-o", d, "--num-shards", "4"], check=True,
                       capture_output=True)
        dirs[fmt] = d
    return dirs, n


def bench_dataset(cli, n_target, reps):
    from cfgen.torch import ShardDataset, collate
    from torch.utils.data import DataLoader
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        dirs, n = make_shards(cli, tmp, n_target)
        for fmt, d in dirs.items():
            rates, cpu_rates = [], []
            for _ in range(reps):
                ds = ShardDataset(d)
                c0, t0 = time.process_time(), time.perf_counter()
                count = sum(1 for _ in ds)
                rates.append(count / (time.perf_counter() - t0))
                cpu_rates.append(count / (time.process_time() - c0))
            t0 = time.perf_counter()
            seen = sum(len(b["id"]) for b in DataLoader(ShardDataset(d), batch_size=64, num_workers=2,
                                                         collate_fn=collate))
            loader = seen / (time.perf_counter() - t0)
            out[fmt] = {"samples": count, "samples_per_s_one_worker": statistics.median(rates),
                        "samples_per_cpu_s_one_worker": statistics.median(cpu_rates),
                        "dataloader_2_workers_batch64_samples_per_s": loader}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build", help="the CMake build directory")
    ap.add_argument("--reps", type=int, default=15)
    ap.add_argument("--samples", type=int, default=40000, help="ShardDataset samples")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    cli = os.path.join(a.build, "cli", "cfgen")
    with tempfile.TemporaryDirectory() as tmp:
        scene_file = os.path.join(tmp, "bench_rules.json")
        subprocess.run([os.path.join(a.build, "python", "bench_python_batch"), "--write-scene", scene_file],
                       check=True)
        scene = cfgen.Scene.load(scene_file)
    res = {"check_1024": bench_check(scene, a.reps), "reward_1024": bench_reward(scene, max(3, a.reps // 3)),
           "shard_dataset": bench_dataset(cli, a.samples, 3), "cpus": os.cpu_count()}
    if a.json:
        print(json.dumps(res, indent=1))
        return
    for k, v in res["check_1024"].items():
        print(f"scene.check 1024, {k}: {v['batch_ms']:.1f} ms/batch wall ({v['candidates_per_s']:.0f} candidates/s), "
              f"{v['cpu_ms']:.1f} ms CPU ({v['candidates_per_cpu_s']:.0f} candidates per CPU-s), C++ "
              f"{v['cpp_ms']:.1f} ms, Python overhead {v['python_overhead_pct']:.2f} %, {v['executable']} executable")
    r = res["reward_1024"]
    print(f"cfgen.reward 1024: {r['batch_ms']:.1f} ms/batch wall, {r['samples_per_s']:.0f} samples/s, "
          f"{r['samples_per_cpu_s']:.0f} per CPU-s")
    for fmt, v in res["shard_dataset"].items():
        print(f"ShardDataset {fmt}: {v['samples']} samples, one worker {v['samples_per_s_one_worker']:.0f} samples/s "
              f"wall, {v['samples_per_cpu_s_one_worker']:.0f} per CPU-s; DataLoader(num_workers=2, batch 64) "
              f"{v['dataloader_2_workers_batch64_samples_per_s']:.0f}/s wall")


if __name__ == "__main__":
    sys.exit(main())
