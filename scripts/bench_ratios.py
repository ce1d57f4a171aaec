#!/usr/bin/python3
"""Per-repetition ratios of a registration_bench JSON (scripts/bench.sh).

For each thread count N in the file: our ICPs' wall and CPU time against Open3D point-to-plane's
and GICP's at N threads, repetition by repetition (the repetitions are interleaved at random, so
repetition i of each ran at about the same time), with the min-max over the repetitions; and our
speed-up from 1 to 2 threads when both are in the file.
  scripts/bench_ratios.py build-bench/bench-results/registration_bench.threads1.json
"""
import json
import sys
from collections import defaultdict


def main(path):
    with open(path) as f:
        data = json.load(f)
    runs = defaultdict(list)  # name -> [(real_ms, cpu_ms)] in repetition order
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
        runs[b["run_name"].replace("/real_time", "")].append((b.get("repetition_index", 0), b["real_time"] * scale,
                                    b["cpu_time"] * scale))
    for name in runs:
        runs[name].sort()
    ctx = data.get("context", {})
    print("ratios (%s, %s cores, load %s): wall / CPU time, repetition by repetition" % (
        ctx.get("date", "?"), ctx.get("num_cpus", "?"),
        " ".join("%.2f" % v for v in ctx.get("load_avg", []))))

    def ratio(a, b, which):
        ra, rb = runs.get(a), runs.get(b)
        if not ra or not rb:
            return None
        n = min(len(ra), len(rb))
        return [ra[i][which] / rb[i][which] for i in range(n)]

    def show(label, values):
        if values:
            print("  %-52s %s   min-max %.3f-%.3f" % (
                label, " ".join("%.3f" % v for v in values), min(values), max(values)))

    for t in (1, 2):
        for ours in ("BM_Icp7D", "BM_IcpPointToPlane"):
            for theirs in ("BM_Open3D_PointToPlane", "BM_Open3D_GICP"):
                a, b = "%s/threads:%d" % (ours, t), "%s/threads:%d" % (theirs, t)
                show("%s / %s wall" % (a, b), ratio(a, b, 1))
                if t == 1:
                    show("%s / %s CPU" % (a, b), ratio(a, b, 2))
    for ours in ("BM_Icp7D", "BM_IcpPointToPlane"):
        one, two = "%s/threads:1" % ours, "%s/threads:2" % ours
        r = ratio(one, two, 1)
        show("speed-up %s 1 -> 2 threads (wall)" % ours, r)
    for name, reps in sorted(runs.items()):
        walls = [r[1] for r in reps]
        cpus = [r[2] for r in reps]
        print("  %-44s wall %8.1f-%8.1f ms  CPU %8.1f-%8.1f ms  (%d reps)" % (
            name, min(walls), max(walls), min(cpus), max(cpus), len(reps)))


if __name__ == "__main__":
    main(sys.argv[1])
