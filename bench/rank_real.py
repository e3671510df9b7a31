#!/usr/bin/env python3
"""Issue 15's rank measurement on the real pairs of ../shared/data/real (README there).

For each of the eleven pairs: `radmatch rank --pinhole` on the clean photos, and `radmatch rank`
(separate λ, the default) on the distorted copy with λ1 = -0.1, λ2 = -0.3; the seed scores and
the TSV's λ's against the truth. Extra arguments after the two paths go to every `rank` (e.g.
--no-lambda-estimate). Prints one line a pair and the summary of the goals: each H pair
scores within 0.05 of its clean pinhole score, each F pair scores at most 0.6, and the λ's in
the TSV are within 0.05 of the truth (a λ printed as nan, "cannot tell", counts as missed).

  usage: bench/rank_real.py [RADMATCH=build/radmatch [DATA_DIR=../shared/data/real [RANK OPTIONS...]]]
"""
import json
import math
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
radmatch = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "build", "radmatch")
root = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "..", "shared", "data", "real")


def rank(a, b, *extra):
    out = subprocess.run([radmatch, "rank", a, b, "-j", "1", *extra, *sys.argv[3:]], capture_output=True, text=True)
    if out.returncode != 0 or not out.stdout.strip():
        return None
    f = out.stdout.split("\t")
    return float(f[0]), float(f[3]), float(f[4])


h_ok = h_n = f_ok = f_n = lam_ok = lam_n = lam_printed = 0
print(f"{'pair':16} {'kind':4} {'clean_pinhole':>13} {'distorted':>9} {'lambda1':>8} {'lambda2':>8} {'truth':>12}")
for name in sorted(os.listdir(os.path.join(root, "clean"))):
    clean = os.path.join(root, "clean", name)
    dist = os.path.join(root, "distorted", name + "_separate")
    if not os.path.isdir(dist):
        continue
    kind = json.load(open(os.path.join(clean, "truth.json")))["kind"]
    truth = json.load(open(os.path.join(dist, "truth.json")))["lambda"]
    c = rank(os.path.join(clean, "A.png"), os.path.join(clean, "B.png"), "--pinhole")
    d = rank(os.path.join(dist, "A.jpg"), os.path.join(dist, "B.jpg"))
    cs = c[0] if c else math.nan
    ds, l1, l2 = d if d else (math.nan, math.nan, math.nan)
    if kind == "H":
        h_n += 1
        h_ok += abs(ds - cs) <= 0.05
    else:
        f_n += 1
        f_ok += ds <= 0.6
    for lam, t in ((l1, truth[0]), (l2, truth[1])):
        lam_n += 1
        lam_ok += abs(lam - t) <= 0.05
        lam_printed += not math.isnan(lam)
    print(f"{name:16} {kind:4} {cs:13.3f} {ds:9.3f} {l1:8.3f} {l2:8.3f} {truth[0]:5.2f} {truth[1]:5.2f}")
print(f"H pairs within 0.05 of the clean pinhole score: {h_ok} of {h_n}; F pairs scoring <= 0.6: {f_ok} of {f_n}; "
      f"lambdas within 0.05 of the truth: {lam_ok} of {lam_n} ({lam_printed} printed, the others nan)")
