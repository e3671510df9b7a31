#!/usr/bin/env python3
"""`radmatch calibrate --board` on a chessboard camera's photos and on random subsets of them: is λ
within 0.01 of the camera's calibration when determined, and does its 3σ cover it?

usage: python3 bench/board_calibrate.py RADMATCH LENS_DIR COLSxROWS [--subsets N] [--views K] [--seed S]

LENS_DIR holds the camera's photos (*.jpg, *.png) and a truth.json whose "lambda" is the camera's
calibration in radmatch's units (a fit of all its board corners with the board's grid; radmatch
did not produce it). The whole folder runs once, then N random subsets of K photos (symlinked
into a temporary folder). Prints one line per run and a summary: runs determined, determined
within 0.01, determined with the calibration outside 3σ (misses), and the median |error|.
"""
import argparse, glob, json, os, random, statistics, subprocess, sys, tempfile


def run(radmatch, folder, board):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "lens.json")
        p = subprocess.run([radmatch, "calibrate", folder, "--board", board, "--json", report],
                           capture_output=True, text=True)
        if p.returncode not in (0, 1) or not os.path.exists(report):
            sys.exit(f"radmatch calibrate {folder}: exit {p.returncode}: {p.stderr.strip()}")
        return json.load(open(report))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("radmatch")
    ap.add_argument("lens_dir")
    ap.add_argument("board")
    ap.add_argument("--subsets", type=int, default=20)
    ap.add_argument("--views", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    truth = json.load(open(os.path.join(a.lens_dir, "truth.json")))["lambda"]
    photos = sorted(f for ext in ("jpg", "png") for f in glob.glob(os.path.join(a.lens_dir, "*." + ext)))
    rng = random.Random(a.seed)
    runs = [("all", photos)] + [(f"subset {k + 1}", sorted(rng.sample(photos, min(a.views, len(photos)))))
                                for k in range(a.subsets)]
    rows = []
    for name, views in runs:
        with tempfile.TemporaryDirectory() as tmp:
            for v in views:
                os.symlink(os.path.abspath(v), os.path.join(tmp, os.path.basename(v)))
            j = run(a.radmatch, tmp, a.board)
        lam, sig, det = j["lambda"], j["lambda_sigma"], j["lambda_determined"]
        boards = sum(1 for v in j["views"] if v["board_corners"] > 0)
        err = abs(lam - truth) if j["found"] else None
        miss = det and sig is not None and err > 3 * sig
        rows.append((name, det, err, miss))
        why = "" if det else "  (" + (j.get("lambda_reason") or j.get("failure") or "") + ")"
        print(f"{name:10s} {len(views):2d} photos, board in {boards:2d}: lambda {lam:+.4f} +- "
              f"{sig if sig is not None else float('nan'):.4f} {'determined' if det else 'not determined'}"
              f"{'' if err is None else f'  error {err:.4f}'}{'  MISS' if miss else ''}{why}")
    det = [r for r in rows if r[1]]
    within = [r for r in det if r[2] <= 0.01]
    misses = [r for r in det if r[3]]
    errs = [r[2] for r in det]
    print(f"\n{a.lens_dir}: calibration {truth:+.4f}; {len(det)} of {len(rows)} runs determined, {len(within)} of them "
          f"within 0.01, {len(misses)} with the calibration outside 3 sigma; median |error| of the determined "
          f"{statistics.median(errs) if errs else float('nan'):.4f}")


if __name__ == "__main__":
    main()
