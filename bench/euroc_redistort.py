#!/usr/bin/env python3
"""Issue 37: is a real pair's halves disagreement the lens (not a division model) or the
correspondences? Plain Python, no numpy.

usage: python3 bench/euroc_redistort.py RADMATCH DATA_DIR [--seeds N] [--noise PX]

DATA_DIR is ../shared/data/lens/euroc-stereo. For each of the left camera's sequence pairs,
`radmatch pair --seed 1` gives the F inliers. Their points are undistorted with the camera's own
calibration (radial-tangential, truth.json) and then estimated by `radmatch estimate --model F`
in three variants:
- real: the pair's inliers as matched;
- re-distorted: the same points undistorted by the calibration and distorted again by an exact
  division model at the reference λ about the image centre. What is left is the
  correspondences' own error, with no lens-model misfit and no centre offset;
- control: the re-distorted points of image 2 first moved onto their epipolar lines (the F
  fitted to the undistorted points), then pixel noise (--noise, Gaussian) added to both images:
  the same geometry, but with errors that are independent.
For each it prints λ ± σ, whether it is determined, and why not.
"""
import argparse, json, math, os, random, subprocess, tempfile

W, H = 752, 480
C = ((W - 1) / 2.0, (H - 1) / 2.0)
S = max(W, H) / 2.0
LAMBDA_REF = -0.214
PAIRS = (("left 0000/0008", "machine-hall/left_frame0000.jpg", "machine-hall/left_frame0008.jpg"),
         ("room left 0/1", "vicon-room/left_img_0.png", "vicon-room/left_img_1.png"),
         ("room left 2/3", "vicon-room/left_img_2.png", "vicon-room/left_img_3.png"))


def undistort(cam, x, y):
    """Pixel -> normalised image-centred coordinates of the ideal pinhole (focal fx) image."""
    fx, fy, cx, cy = cam["fx"], cam["fy"], cam["cx"], cam["cy"]
    k1, k2, p1, p2 = cam["k"]
    xd, yd = (x - cx) / fx, (y - cy) / fy
    xu, yu = xd, yd
    for _ in range(50):  # fixed point of OpenCV's radial-tangential model
        r2 = xu * xu + yu * yu
        radial = 1 + k1 * r2 + k2 * r2 * r2
        dx = 2 * p1 * xu * yu + p2 * (r2 + 2 * xu * xu)
        dy = p1 * (r2 + 2 * yu * yu) + 2 * p2 * xu * yu
        xu, yu = (xd - dx) / radial, (yd - dy) / radial
    return xu * fx / S, yu * fx / S


def divide(p, lam):
    """Normalised undistorted point -> distorted pixel by the division model about the centre."""
    r = math.hypot(*p)
    if r == 0:
        return C
    rd = (1 - math.sqrt(1 - 4 * lam * r * r)) / (2 * lam * r)
    return C[0] + p[0] * rd / r * S, C[1] + p[1] * rd / r * S


def estimate(radmatch, rows, extra=()):
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.writelines("%.4f %.4f %.4f %.4f\n" % r for r in rows)
        path = f.name
    try:
        cmd = [radmatch, "estimate", path, "--size1", f"{W}x{H}", "--size2", f"{W}x{H}", "--model", "F",
               "--seed", "1", "--json", "-"] + list(extra)
        return json.loads(subprocess.run(cmd, capture_output=True, text=True).stdout)["models"]["F"]
    finally:
        os.unlink(path)


def onto_epipolar_line(F, p1, p2):
    x1 = (p1[0], p1[1], 1.0)
    l = [sum(F[r][c] * x1[c] for c in range(3)) for r in range(3)]
    d = (l[0] * p2[0] + l[1] * p2[1] + l[2]) / (l[0] ** 2 + l[1] ** 2)
    return p2[0] - d * l[0], p2[1] - d * l[1]


def line(name, m):
    why = "" if m["lambda_determined"] else "  (" + m.get("lambda_not_determined_because", "")[:110] + ")"
    return (f"  {name:13s} {len(m['inlier_indices']):4d} inliers  lambda {m['lambda'][0]:+.3f} +- "
            f"{m['lambda_sigma'][0]:.3f}  {'determined' if m['lambda_determined'] else 'not determined'}{why}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("radmatch")
    ap.add_argument("data")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--noise", type=float, default=0.3)
    a = ap.parse_args()
    cam = json.load(open(os.path.join(a.data, "truth.json")))["cameras"]["cam0-left"]
    for name, f1, f2 in PAIRS:
        cmd = [a.radmatch, "pair", os.path.join(a.data, f1), os.path.join(a.data, f2), "--seed", "1", "--json", "-"]
        j = json.loads(subprocess.run(cmd, capture_output=True, text=True).stdout)
        inliers = [j["matches"][i] for i in j["models"]["F"]["inlier_indices"]]
        print(f"{name}: reference lambda {LAMBDA_REF}")
        print(line("real", estimate(a.radmatch, [tuple(r) for r in inliers])))
        und = [(undistort(cam, r[0], r[1]), undistort(cam, r[2], r[3])) for r in inliers]
        redistorted = [divide(p, LAMBDA_REF) + divide(q, LAMBDA_REF) for p, q in und]
        print(line("re-distorted", estimate(a.radmatch, redistorted)))
        pinhole = estimate(a.radmatch, [(C[0] + p[0] * S, C[1] + p[1] * S, C[0] + q[0] * S, C[1] + q[1] * S)
                                        for p, q in und], ["--distortion", "none"])
        F = pinhole["matrix"]
        for seed in range(a.seeds):
            rng = random.Random(seed)
            noisy = lambda xy: (xy[0] + rng.gauss(0, a.noise), xy[1] + rng.gauss(0, a.noise))
            rows = [noisy(divide(p, LAMBDA_REF)) + noisy(divide(onto_epipolar_line(F, p, q), LAMBDA_REF))
                    for p, q in und]
            print(line(f"control {seed}", estimate(a.radmatch, rows)))


if __name__ == "__main__":
    main()
