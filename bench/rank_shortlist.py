#!/usr/bin/env python3
"""Issue 17's shortlist measurement on a rendered collection with known overlaps.

The collection: `radmatch synth --collection 400` (8 rooms of 50 views each, 320x240, λ -0.2,
supersample 2; data-synth/collection.h), rendered once into DATA. Its first 100, 200 and 400
views (2, 4 and 8 rooms) are the three collections measured.

1. Recall: `radmatch rank --shortlist K --shortlist-out` on the 200 and the 400 views (features
   from a cache filled once by `radmatch features`); the share of the pairs whose overlap (the
   smaller of the two views' shares, truth.json) is at least 30 % that the shortlist keeps, for
   K = 5, 10, 15, 20; and the recall of an oracle shortlist, each view's K largest true overlaps
   (the union): what any K-per-view shortlist can reach on this collection.
2. Seeds: the exhaustive ranking (every pair) of a smaller collection (EXHAUSTIVE views: up
   to 100, the first EXHAUSTIVE/2 views of each of the first two rooms, so that half the
   pairs are of unrelated rooms; beyond, the first EXHAUSTIVE views, whole rooms) against its
   K = 10 shortlisted ranking: is the exhaustive best seed among the shortlisted top 3? All
   pairs of 200 views (19,900) take about half an hour on 2 cores.
3. Time: `radmatch rank --shortlist 10 --timing` on 100, 200 and 400 views with nothing cached
   (features detected in the run), the --timing split per image and per pair.

  --per-room 25: the same 400 views over 16 rooms (a sparser capture: fewer neighbours a view).

  usage: bench/rank_shortlist.py [--jobs 2] [--per-room 50] [--exhaustive 100] [--skip-timing] [--skip-seeds]
                                 [--skip-recall]
  environment: BUILD (default build), DATA (default /tmp/radmatch-shortlist-bench)
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
build = os.environ.get("BUILD", os.path.join(here, "..", "build"))
radmatch = os.path.join(build, "radmatch")
data = os.environ.get("DATA", "/tmp/radmatch-shortlist-bench")
ap = argparse.ArgumentParser()
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--exhaustive", type=int, default=100)
ap.add_argument("--skip-timing", action="store_true")
ap.add_argument("--skip-seeds", action="store_true")
ap.add_argument("--skip-recall", action="store_true")
ap.add_argument("--per-room", type=int, default=50, help="views per room (400 / rooms)")
args = ap.parse_args()
jobs = str(args.jobs)

rooms = 400 // args.per_room
coll = os.path.join(data, "collection-400" + ("" if rooms == 8 else f"-{rooms}"))
if not os.path.exists(os.path.join(coll, ".complete")):
    t0 = time.time()
    subprocess.run([radmatch, "synth", "--collection", "400", "--scenes", str(rooms), "--supersample", "2", "--seed", "1",
                    "--out", coll], check=True, stdout=subprocess.DEVNULL)
    open(os.path.join(coll, ".complete"), "w").close()
    print(f"rendered 400 views in {time.time() - t0:.0f} s")
truth = json.load(open(os.path.join(coll, "truth.json")))
views = [v["image"] for v in truth["views"]]
overlap = {tuple(p["images"]): p["overlap"] for p in truth["pairs"]}


def paths(names):
    return [os.path.join(coll, n) for n in names]


def pairs_file(path):
    out = set()
    for line in open(path):
        if line.strip() and not line.startswith("#"):
            a, b = line.rstrip("\n").split("\t")
            out.add((os.path.basename(a), os.path.basename(b)))
    return out


def truth_pairs(names, threshold=0.3):
    s = set(names)
    return {p for p, o in overlap.items() if o >= threshold and p[0] in s and p[1] in s}


def oracle(names, k):
    """The recall of a shortlist that knew the overlaps: each view's k largest, the union."""
    s = set(names)
    nb = {n: [] for n in names}
    for (a, b), o in overlap.items():
        if a in s and b in s:
            nb[a].append((o, b))
            nb[b].append((o, a))
    kept = {tuple(sorted((a, b))) for a in names for _, b in sorted(nb[a], reverse=True)[:k]}
    want = truth_pairs(names)
    return len(want & kept) / len(want)


def timing(stderr):
    m = re.search(r"timing: (\d+) images, (\d+) pairs, (\d+) jobs: wall ([\d.]+) ms; decode ([\d.]+) ms; features "
                  r"([\d.]+) ms \((\d+) sets.*?shortlist ([\d.]+) ms; pairs ([\d.]+) ms, of which ([\d.]+) ms", stderr)
    if not m:
        sys.exit("no timing line in: " + stderr)
    g = [float(x) for x in m.groups()]
    return dict(images=int(g[0]), pairs=int(g[1]), wall=g[3] / 1e3, decode=g[4] / 1e3, features=g[5] / 1e3,
                shortlist=g[7] / 1e3, pair_work=(g[8] - g[9]) / 1e3, pair_wait=g[9] / 1e3)


def rank(names, *extra, out=None):
    r = subprocess.run([radmatch, "rank", *paths(names), "--seed", "1", "-j", jobs, "--timing", *extra],
                       capture_output=True, text=True)
    if r.returncode not in (0, 1):
        sys.exit(f"rank failed ({r.returncode}): {r.stderr}")
    rows = [line.split("\t") for line in r.stdout.splitlines()]
    return rows, timing(r.stderr)


print(f"collection: {len(views)} views of {truth['scenes']} rooms, {truth['camera']['width']}x"
      f"{truth['camera']['height']}, λ {truth['camera']['lambda']}; pairs with overlap >= 30 %: "
      f"{len(truth_pairs(views))}, per view {2 * len(truth_pairs(views)) / len(views):.1f}")

# 1. Recall, with features from a cache filled once.
print(f"{'views':>5} {'K':>3} {'pairs':>6} {'of all':>7} {'>=30%':>6} {'kept':>5} {'recall':>7} {'oracle':>6} "
      f"{'>=50% recall':>12} {'shortlist s':>11}")
cache = os.path.join(data, "cache" + ("" if rooms == 8 else f"-{rooms}"))
f = subprocess.run([radmatch, "features", coll, "--cache", cache, "-j", jobs], capture_output=True, text=True, check=True)
print(f.stdout.strip())
for n in () if args.skip_recall else (200, 400):
    names = views[:n]
    for k in (5, 10, 15, 20):
        out = os.path.join(data, f"short-{rooms}-{n}-{k}.txt")
        _, t = rank(names, "--shortlist", str(k), "--cache", cache, "--shortlist-out", out)
        kept = pairs_file(out)
        want, want50 = truth_pairs(names), truth_pairs(names, 0.5)
        hit = len(want & kept)
        print(f"{n:5} {k:3} {len(kept):6} {len(kept) / (n * (n - 1) / 2):7.3f} {len(want):6} {hit:5} "
              f"{hit / len(want):7.3f} {oracle(names, k):6.3f} {len(want50 & kept) / len(want50):12.3f} {t['shortlist']:11.2f}")

# 2. The best seed of the exhaustive ranking among the shortlisted top 3.
if not args.skip_seeds:
    m = args.exhaustive // 2
    # Up to two rooms' worth: half from each of the first two rooms; beyond that whole rooms.
    small = views[:m] + views[args.per_room:args.per_room + m] if m <= args.per_room else views[:args.exhaustive]
    ex_rows, ex_t = rank(small, "--cache", cache, "--json", os.path.join(data, "exhaustive.json"))
    sl_rows, sl_t = rank(small, "--cache", cache, "--shortlist", "10")
    key = lambda row: (os.path.basename(row[5]), os.path.basename(row[6]))
    best = key(ex_rows[0])
    sl_keys = [key(r) for r in sl_rows]
    pos = sl_keys.index(best) + 1 if best in sl_keys else None
    which = f"{m} of each of 2 rooms" if m <= args.per_room else f"the first {len(small)}, {len(small) // args.per_room} rooms"
    print(f"seeds on {len(small)} views ({which}): exhaustive {ex_t['pairs']} pairs in {ex_t['wall']:.1f} s, "
          f"best {best} score {ex_rows[0][0]} F inliers {ex_rows[0][1]} overlap {overlap.get(best, 0):.2f}; "
          f"shortlisted {sl_t['pairs']} pairs in {sl_t['wall']:.1f} s; the exhaustive best is the shortlisted "
          f"ranking's #{pos}" + (" (in the top 3)" if pos and pos <= 3 else " (NOT in the top 3)"))
    ex_keys = [key(r) for r in ex_rows]
    print("  shortlisted top 3 at exhaustive positions: " +
          ", ".join(str(ex_keys.index(k) + 1) for k in sl_keys[:3]))

# 3. Time for 100 / 200 / 400 views, nothing cached.
if not args.skip_timing:
    print(f"{'views':>5} {'pairs':>6} {'wall s':>7} {'decode':>7} {'features':>8} {'shortlist':>9} {'pair work':>9} "
          f"{'wait':>6} {'wall/view':>9} {'ms/pair':>7}   (features, pair work summed over {jobs} jobs)")
    for n in (100, 200, 400):
        _, t = rank(views[:n], "--shortlist", "10")
        print(f"{n:5} {t['pairs']:6} {t['wall']:7.1f} {t['decode']:7.1f} {t['features']:8.1f} {t['shortlist']:9.2f} "
              f"{t['pair_work']:9.1f} {t['pair_wait']:6.1f} {t['wall'] / n:9.3f} {1e3 * t['pair_work'] / t['pairs']:7.1f}")
