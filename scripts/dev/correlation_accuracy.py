#!/usr/bin/env python3
"""How closely does a sampled plan meet a requested rank correlation? (docs/dispersions.md)

For each sampling method and correlation method, samples the Flight-59 example campaign with one
correlation (density, fuselage mass; rank 0.5) over SEEDS seeds through `rotorsweep sample` and
prints the mean and the largest absolute error |ρ_s(achieved) − ρ_requested|. Runs nothing.

usage: correlation_accuracy.py ROTORSWEEP [RUNS] [SEEDS]
"""
import csv, json, os, subprocess, sys, tempfile

import numpy as np
from scipy.stats import spearmanr

exe = sys.argv[1]
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
seeds = int(sys.argv[3]) if len(sys.argv) > 3 else 20
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
campaign = os.path.join(repo, "examples", "flight59_dispersion", "campaign.json")
rho = 0.5
a, b = "/environment/atmosphere/density", "/vehicle/fuselage/mass"

print(f"requested rank correlation {rho} between {a} and {b}; {runs} runs, {seeds} seeds")
print(f"{'sampling':>16} {'correlation':>15} {'mean |err|':>11} {'max |err|':>10}")
for method in ("monte_carlo", "latin_hypercube", "sobol"):
    for cmethod in ("gaussian_copula", "iman_conover"):
        errs = []
        for seed in range(1, seeds + 1):
            with tempfile.TemporaryDirectory() as d:
                extra = os.path.join(d, "corr.json")
                with open(extra, "w") as f:
                    json.dump({"correlations": [{"between": [a, b], "rank": rho}],
                               "correlation_method": cmethod}, f)
                subprocess.run([exe, "sample", campaign, extra, "--set", f"/sampling/method={method}",
                                "--set", f"/sampling/runs={runs}", "--set", f"/sampling/seed={seed}",
                                "--out", os.path.join(d, "plan")], check=True, stdout=subprocess.DEVNULL)
                with open(os.path.join(d, "plan", "plan.csv")) as f:
                    rows = list(csv.reader(line for line in f if not line.startswith("#")))
            head = [h.split(" [")[0] for h in rows[0]]  # "name [unit]" (plan.csv is in the campaign's units)
            ia = head.index(a[1:].replace("/", "."))
            ib = head.index(b[1:].replace("/", "."))
            x = np.array([float(r[ia]) for r in rows[1:]])
            y = np.array([float(r[ib]) for r in rows[1:]])
            errs.append(abs(spearmanr(x, y).statistic - rho))
        print(f"{method:>16} {cmethod:>15} {np.mean(errs):11.4f} {np.max(errs):10.4f}")
