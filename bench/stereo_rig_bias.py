#!/usr/bin/env python3
"""Issue 37: where a stereo rig's λ bias comes from, measured on correspondences rendered through a
calibrated rig (plain Python, no numpy), each variant estimated by `radmatch estimate`.

usage: python3 bench/stereo_rig_bias.py RADMATCH CAM0.yaml CAM1.yaml [--seeds N] [--noise PX] [--points N]

The two EuRoC-style sensor files give each camera's pinhole intrinsics, its radial-tangential
distortion (OpenCV's k1 k2 p1 p2) and its pose in the body frame (T_BS). Points at depths of
1.5 to 20 m are projected into both cameras through OpenCV's model (x_d = x (1 + k1 r² + k2 r⁴) +
tangential terms), pixel noise added, and the pair estimated with --model F. The variants change
one thing at a time:
- lens: "radtan" (the calibration) or "division" (the division model at the reference λ, about
  the same principal points: no k2 misfit);
- centres: "calibrated" (the calibration's principal points) or "image" (moved to the image
  centre: no centre offset);
- motion: "stereo" (the rig's own, sideways) or "forward" (camera 2 the rig's camera 1 moved
  0.3 m forward: no sideways baseline);
- given: whether --center1/--center2 pass the true principal points to radmatch.
Prints λ (mean, spread over seeds), the mean reported σ and how often it was determined.
"""
import argparse, json, math, random, re, subprocess, sys, tempfile, os

W, H = 752, 480


def read_sensor(path):
    text = open(path).read()
    nums = lambda key: [float(v) for v in re.search(key + r"[^\[]*\[([^\]]*)\]", text, re.S).group(1).replace("\n", " ").split(",")]
    T = nums("data")
    fu, fv, cu, cv = nums("intrinsics")
    k = nums("distortion_coefficients")
    R = [T[0:3], T[4:7], T[8:11]]
    t = [T[3], T[7], T[11]]
    return dict(fx=fu, fy=fv, cx=cu, cy=cv, k=k, R=R, t=t)


def matvec(M, v):
    return [sum(M[i][j] * v[j] for j in range(3)) for i in range(3)]


def transpose(M):
    return [[M[j][i] for j in range(3)] for i in range(3)]


def distort(cam, x, y, lens, lam):
    if lens == "radtan":
        k1, k2, p1, p2 = cam["k"]
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 * r2
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return cam["cx"] + cam["fx"] * xd, cam["cy"] + cam["fy"] * yd
    # Division model in radmatch's units about the principal point: undistorted p_n = x_n / (1 + λ r²)
    # with x_n = (x_px − c)/s; given p_n (the pinhole point in s units) solve for x_n along the ray:
    # λ |p| r² − r + |p| = 0, r = (1 − √(1 − 4 λ |p|²)) / (2 λ |p|).
    s = max(W, H) / 2.0
    px, py = cam["fx"] * x / s, cam["fy"] * y / s
    p = math.hypot(px, py)
    if p < 1e-12:
        return cam["cx"], cam["cy"]
    disc = 1 - 4 * lam * p * p
    if disc < 0:
        return None
    r = (1 - math.sqrt(disc)) / (2 * lam * p) if lam != 0 else p
    return cam["cx"] + s * px * r / p, cam["cy"] + s * py * r / p


def render(cams, lens, lam, motion, n, noise, rng):
    c0, c1 = cams
    # X_c1 = R1ᵀ (R0 X_c0 + t0 − t1)
    R0, R1 = c0["R"], c1["R"]
    dt = [c0["t"][i] - c1["t"][i] for i in range(3)]
    out = []
    while len(out) < n:
        x = rng.uniform(-1.4, 1.4)
        y = rng.uniform(-0.9, 0.9)
        z = 1.0 / rng.uniform(1 / 20.0, 1 / 1.5)
        X0 = [x * z, y * z, z]
        if motion == "stereo":
            X1 = matvec(transpose(R1), [a + b for a, b in zip(matvec(R0, X0), dt)])
        else:  # the rig's camera 1 moved forward by 0.3 m (and the rig's small rotation)
            X1 = matvec(transpose(R1), matvec(R0, X0))
            X1 = [X1[0] + 0.02, X1[1], X1[2] - 0.3]
        if X1[2] < 0.5:
            continue
        a = distort(c0, X0[0] / X0[2], X0[1] / X0[2], lens, lam)
        b = distort(c1, X1[0] / X1[2], X1[1] / X1[2], lens, lam)
        if a is None or b is None:
            continue
        a = (a[0] + rng.gauss(0, noise), a[1] + rng.gauss(0, noise))
        b = (b[0] + rng.gauss(0, noise), b[1] + rng.gauss(0, noise))
        if 0 <= a[0] <= W - 1 and 0 <= a[1] <= H - 1 and 0 <= b[0] <= W - 1 and 0 <= b[1] <= H - 1:
            out.append((a, b))
    return out


def estimate(radmatch, matches, centres, extra):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "m.txt")
        with open(path, "w") as f:
            for a, b in matches:
                f.write(f"{a[0]:.4f} {a[1]:.4f} {b[0]:.4f} {b[1]:.4f}\n")
        cmd = [radmatch, "estimate", path, "--size1", f"{W}x{H}", "--size2", f"{W}x{H}", "--model", "F",
               "--seed", "1", "--json", "-"] + extra
        if centres:
            cmd += ["--center1", "%.3f,%.3f" % centres[0], "--center2", "%.3f,%.3f" % centres[1]]
        r = subprocess.run(cmd, capture_output=True, text=True)
        j = json.loads(r.stdout)
        m = j["models"].get("F")
        if not m:
            return None
        sig = m.get("lambda_sigma") or [float("inf")] * 2
        return m["lambda"], [s if s is not None else float("inf") for s in sig], m["lambda_determined"], m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("radmatch")
    ap.add_argument("cam0")
    ap.add_argument("cam1")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--noise", type=float, default=0.3)
    ap.add_argument("--points", type=int, default=300)
    ap.add_argument("--lambda-ref", type=float, default=-0.219)
    ap.add_argument("--only", default="")
    ap.add_argument("--extra", default="")
    a = ap.parse_args()
    base = [read_sensor(a.cam0), read_sensor(a.cam1)]
    print("variant                                   lambda1 mean (sd)   lambda2 mean  sigma   determined")
    for lens in ("radtan", "division"):
        for centres in ("calibrated", "image"):
            for motion in ("stereo", "forward"):
                for given in (False, True):
                    name = f"{lens:8s} {centres:10s} {motion:7s} {'given' if given else 'default':7s}"
                    if a.only and not re.search(a.only, name):
                        continue
                    cams = [dict(c) for c in base]
                    if centres == "image":
                        for c in cams:
                            c["cx"], c["cy"] = (W - 1) / 2.0, (H - 1) / 2.0
                    l1, l2, sg, det = [], [], [], 0
                    for seed in range(a.seeds):
                        rng = random.Random(seed + 1)
                        m = render(cams, lens, a.lambda_ref, motion, a.points, a.noise, rng)
                        cen = [(c["cx"], c["cy"]) for c in cams] if given else None
                        r = estimate(a.radmatch, m, cen, a.extra.split())
                        if r is None:
                            continue
                        l1.append(r[0][0]); l2.append(r[0][1]); sg.append(max(r[1])); det += bool(r[2])
                    if not l1:
                        print(name, "no model"); continue
                    mean = sum(l1) / len(l1)
                    sd = math.sqrt(sum((v - mean) ** 2 for v in l1) / max(1, len(l1) - 1))
                    print(f"{name}  {mean:+.4f} ({sd:.4f})   {sum(l2)/len(l2):+.4f}   {sum(sg)/len(sg):.4f}   {det}/{len(l1)}")
                    sys.stdout.flush()


if __name__ == "__main__":
    main()
