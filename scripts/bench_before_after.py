#!/usr/bin/env python3
"""Before/after benchmark medians: fulcrum_bench_<m> from two build trees, alternating, 3 rounds.

    /usr/bin/python3 scripts/bench_before_after.py BEFORE_BUILD AFTER_BUILD  (prints a markdown table)
"""
import json, subprocess, statistics, sys
pairs = [
 ("kinematics", "BM_OpwForward$|BM_OpwInverse8Branches$|BM_OpwInverseNearestInLimits$|BM_ArmSolveThroughTrocar$|BM_ArmTipJacobian$"),
 ("net", "BM_SealCommand$|BM_SealOpenCommand$|BM_MasterCycle$"),
 ("core", "BM_SlerpFulcrum$|BM_ExpSO3$|BM_TransformTwistDirect$"),
 ("haptics", "."),
 ("io", "."),
]
res = {}
for mod, filt in pairs:
    for rnd in range(3):
        for side, root in (("before", sys.argv[1]), ("after", sys.argv[2])):
            exe = f"{root}/benchmarks/fulcrum_bench_{mod}"
            out = subprocess.run([exe, f"--benchmark_filter={filt}", "--benchmark_repetitions=3",
                                  "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                                 capture_output=True, text=True).stdout
            try:
                runs = json.loads(out)["benchmarks"]
            except Exception:
                print("failed", exe, file=sys.stderr); continue
            for r in runs:
                if r.get("aggregate_name") != "median": continue
                scale = {"ns": 1, "us": 1e3, "ms": 1e6}[r["time_unit"]]
                res.setdefault((mod, r["run_name"]), {}).setdefault(side, []).append(r["real_time"] * scale)
print("| module | benchmark | before [ns] | after [ns] | after / before |")
print("|---|---|---|---|---|")
for (mod, name), d in res.items():
    if "before" not in d or "after" not in d: 
        print(f"| {mod} | `{name}` | {'—' if 'before' not in d else round(statistics.median(d['before']))} | {'—' if 'after' not in d else round(statistics.median(d['after']))} | new or renamed |"); continue
    b, a = statistics.median(d["before"]), statistics.median(d["after"])
    print(f"| {mod} | `{name}` | {b:.0f} | {a:.0f} | {a/b:.2f} |")
