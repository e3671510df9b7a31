#!/usr/bin/env python3
"""Issue 37's table: `radmatch pair` on the EuRoC stereo frames and one camera's sequence pairs, λ
against the calibration's nearest division model (−0.214 over the whole image … −0.224 within
radius 0.8, reference_lambda.py).

usage: python3 bench/euroc_stereo_table.py RADMATCH DATA_DIR [--centres] [-- EXTRA PAIR ARGS]

DATA_DIR is ../shared/data/lens/euroc-stereo. --centres passes each camera's calibrated
principal point (truth.json) as --center1/--center2. For each pair and distortion mode it prints
the reported model, λ1/λ2 ± σ (and the σ's parts: fit, centres, misfit), whether λ is determined,
and the verdict: "ok" (3σ interval meets the reference range), "abstains" (not determined) or
"WRONG" (determined, and the 3σ interval misses the range).
"""
import json, os, subprocess, sys

REF = (-0.224, -0.214)


def pairs(d):
    mh, vr = os.path.join(d, "machine-hall"), os.path.join(d, "vicon-room")
    out = []
    for f in ("0000", "0001", "0008"):
        out.append((f"machine hall {f}", f"{mh}/left_frame{f}.jpg", f"{mh}/right_frame{f}.jpg", ("L", "R")))
    for k in range(4):
        out.append((f"room {k}", f"{vr}/left_img_{k}.png", f"{vr}/right_img_{k}.png", ("L", "R")))
    out.append(("left 0000/0008", f"{mh}/left_frame0000.jpg", f"{mh}/left_frame0008.jpg", ("L", "L")))
    out.append(("room left 0/1", f"{vr}/left_img_0.png", f"{vr}/left_img_1.png", ("L", "L")))
    out.append(("room left 2/3", f"{vr}/left_img_2.png", f"{vr}/left_img_3.png", ("L", "L")))
    return out


def fmt(v):
    return "  -  " if v is None else f"{v:.3f}"


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        i = argv.index("--")
        extra, argv = argv[i + 1:], argv[:i]
    radmatch, data = argv[0], argv[1]
    centres = "--centres" in argv
    truth = json.load(open(os.path.join(data, "truth.json")))["cameras"]
    pp = {"L": (truth["cam0-left"]["cx"], truth["cam0-left"]["cy"]),
          "R": (truth["cam1-right"]["cx"], truth["cam1-right"]["cy"])}
    counts = {}
    for mode in ("shared", "separate"):
        print(f"--- distortion {mode}{' (calibrated centres given)' if centres else ''} {' '.join(extra)}")
        for name, a, b, cams in pairs(data):
            cmd = [radmatch, "pair", a, b, "--seed", "1", "--distortion", mode, "--json", "-"] + extra
            if centres:
                cmd += ["--center1", "%.3f,%.3f" % pp[cams[0]], "--center2", "%.3f,%.3f" % pp[cams[1]]]
            r = subprocess.run(["nice"] + cmd, capture_output=True, text=True)
            try:
                j = json.loads(r.stdout)
            except ValueError:
                print(f"{name:16s} error: {r.stderr.strip()[:200]}")
                continue
            kind = j.get("selected_model") or ("F" if "F" in j.get("models", {}) else "H")
            m = j.get("models", {}).get(kind) or j.get("models", {}).get("E")
            if not m:
                print(f"{name:16s} no model")
                continue
            lam = m["lambda"]
            sig = m.get("lambda_sigma") or [None, None]
            det = m["lambda_determined"]
            fit = m.get("lambda_sigma_fit", [None, None])
            cen = m.get("lambda_sigma_center", [None, None])
            mis = m.get("lambda_sigma_misfit", [None, None])
            verdict = "abstains"
            if det:
                ok = True
                for k in range(2):
                    s = sig[k] if sig[k] is not None else float("inf")
                    ok &= lam[k] - 3 * s <= REF[1] and lam[k] + 3 * s >= REF[0]
                verdict = "ok" if ok else "WRONG"
            counts[(mode, verdict)] = counts.get((mode, verdict), 0) + 1
            print(f"{name:16s} {kind} {lam[0]:+.3f} / {lam[1]:+.3f} +- {fmt(sig[0])} / {fmt(sig[1])}"
                  f"  (fit {fmt(fit[0])}, centres {fmt(cen[0])}, misfit {fmt(mis[0])})"
                  f"  {'determined' if det else 'not determined'}  {verdict}"
                  + ("" if det else f"  [{m.get('lambda_not_determined_because', '')[:90]}]"))
            sys.stdout.flush()
    print("counts:", {f"{k[0]} {k[1]}": v for k, v in sorted(counts.items())})


if __name__ == "__main__":
    main()
