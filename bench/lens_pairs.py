#!/usr/bin/env python3
"""λ on real lenses: `radmatch pair` on every pair of consecutive views (or, with --all, on
every pair of views) of each camera of ../shared/data/lens (shared distortion; --model H for
the planar Udacity set, auto for the fisheye), against the chessboard-calibrated λ in its
truth.json. Prints per pair the reported model, λ, its σ and whether it is determined (else
why not, or the λ of the second motion when that determines it: lens_lambda in the report), and per camera how many pairs were determined, how many of those are off the
calibration by more than 0.05 (the cases a user must never see), and the reasons given.

  usage: bench/lens_pairs.py [--all] [RADMATCH=build/radmatch [LENS_DIR=../shared/data/lens]] [-- PAIR OPTIONS]
"""
import collections
import itertools
import json
import os
import re
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
all_pairs = "--all" in sys.argv[1:]
sys.argv = [a for a in sys.argv if a != "--all"]
extra = []  # after "--": more options for every `radmatch pair` (e.g. --same-camera)
if "--" in sys.argv:
    extra = sys.argv[sys.argv.index("--") + 1:]
    sys.argv = sys.argv[:sys.argv.index("--")]
radmatch = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "build", "radmatch")
lens = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "..", "shared", "data", "lens")
CAMERAS = [("udacity-carnd", "H"), ("xinningshen-fisheye", "auto")]

with tempfile.TemporaryDirectory() as tmp:
    report = os.path.join(tmp, "r.json")
    for cam, model in CAMERAS:
        d = os.path.join(lens, cam)
        truth = json.load(open(os.path.join(d, "truth.json")))["lambda"]
        views = sorted(f for f in os.listdir(d) if f.endswith(".jpg"))
        determined = off = tried = 0
        reasons = collections.Counter()
        print(f"## {cam}: calibrated lambda {truth:+.4f}, --model {model}")
        pairs = list(itertools.combinations(views, 2)) if all_pairs else list(zip(views, views[1:]))
        for a, b in pairs:
            tried += 1
            r = subprocess.run([radmatch, "pair", os.path.join(d, a), os.path.join(d, b), "--model", model,
                                "--distortion", "shared", "--json", report] + extra, capture_output=True, text=True)
            if r.returncode not in (0, 1):
                print(f"{a} {b}: {r.stderr.strip()}")
                continue
            j = json.load(open(report))
            kind = j.get("selected_model") or ("H" if "H" in j["models"] else "F")
            m = j["models"].get(kind)
            if m is None:
                print(f"{a} {b}: no model")
                continue
            sigma = (m.get("lambda_sigma") or [None])[0]
            flag = ""
            lens_lambda = j.get("lens_lambda")
            if lens_lambda and lens_lambda["source"] == "second_motion":
                # The reported model cannot tell; an H among its outliers (a moving object) can.
                sm = j["second_motion"]["H"]
                determined += 1
                off += abs(lens_lambda["lambda"][0] - truth) > 0.05
                print(f"{a} {b}: {kind} not determined; second motion H lambda {lens_lambda['lambda'][0]:+.4f} "
                      f"sigma {lens_lambda['lambda_sigma'][0]:.4f} inliers {sm['inliers']}"
                      + ("  OFF BY > 0.05" if abs(lens_lambda["lambda"][0] - truth) > 0.05 else ""))
                continue
            if m["lambda_determined"]:
                determined += 1
                if abs(m["lambda"][0] - truth) > 0.05:
                    off += 1
                    flag = "  OFF BY > 0.05"
            else:
                why = m.get("lambda_not_determined_because", "")
                reasons[re.sub(r"[-+]?\d[\d.e+-]*", "#", why.split(":")[0])[:70]] += 1
                flag = f"  ({why[:90]})"
            s = "none" if sigma is None else f"{sigma:.4f}"
            print(f"{a} {b}: {kind} lambda {m['lambda'][0]:+.4f} sigma {s} determined {m['lambda_determined']} "
                  f"inliers {m['inliers']}{flag}")
        print(f"determined on {determined} of {tried} pairs; off by more than 0.05 while determined: {off}")
        for why, n in reasons.most_common():
            print(f"  not determined, {n:3d} pairs: {why}")
        print()
