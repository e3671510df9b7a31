#!/usr/bin/env python3
"""Derives, checks and writes the elimination template of the E6λ solver (Kukelova & Pajdla,
"Two minimal problems for cameras with radial distortion", §3.1) for the actual coefficient
structure of its system, over the prime field Z_p (same methodology as h5l1l2_template.py).

Conventions (radmatch, see src/solvers/e6l.h): rays r = (u, v, 1 + λρ) with (u, v) = x_n/f the
calibrated distorted point and ρ = |x_n|² its squared normalised radius; r2ᵀ E r1 = 0.
With e33 = 1 each point gives one equation in the 15 monomials
    X = (e11, e12, e21, e22, e13λ, e13, e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1)
(the paper's §3.1.1, transposed to r2ᵀ E r1). G-J on the first six columns gives
    e11 = −g1, e12 = −g2, e21 = −g3, e22 = −g4, e13 = −g6,   λe13 = −g5,
g_k linear in (e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1), so with the unknowns
    a = e23, b = e31, c = e32, L = λ
the remaining system is the paper's (9)–(11):
    P0 = g5 − λ g6 (cubic),  P1 = det E (quintic),  P2..P10 = 2EEᵀE − tr(EEᵀ)E (degree ≤ 6),
with E = [[−g1, −g2, −g6], [−g3, −g4, a], [b, c, 1]]: 52 solutions.

Instances are built from random points over Z_p with ρ = f²(u² + v²) (f per image) exactly as the solver
builds them (random ρ would be a different, more generic family).

Steps:
 1. Standard monomials B: non-pivot columns (grevlex, descending) of the row echelon form of a
    large Macaulay matrix; their number must be 52.
 2. Template: multiples m·P_k up to degree D with columns [excess | R = L·B \\ B | B]; rows are
    pruned greedily while every monomial of R stays a pivot.
 3. Excess columns that are never pivots are dropped, which leaves a square block (as in
    h5l1l2_template.py).
 4. Verification on fresh instances over Z_p: the square block is invertible, the supports are
    unchanged, and the action matrix read from the template equals the one read from the
    complete Macaulay matrix of degree D + 1 (both are the normal forms of L·B modulo the
    ideal, so they must agree exactly).
 5. With --write, src/solvers/e6l_template.h is (re)generated; --check exits 0 iff it is
    current (scripts/generator_common.py).

Usage: python3 scripts/e6l_template.py [--write | --check] [--degree D] [--order a,b,c,L] [--checks N]
"""
import argparse
import itertools
import random

import numpy as np

import generator_common

P = 32003
NV = 4
NAMES = ("a", "b", "c", "L")  # e23, e31, e32, λ
ORDER = (0, 1, 2, 3)  # grevlex variable priority (first = largest)
ACTION = 3  # multiplication by L = λ
NSOL = 52


# ---------------------------------------------------------------- polynomials mod P (dicts)
def padd(*ps):
    out = {}
    for p in ps:
        for m, c in p.items():
            out[m] = (out.get(m, 0) + c) % P
    return {m: c for m, c in out.items() if c}


def pscale(p, s):
    return {m: (c * s) % P for m, c in p.items() if (c * s) % P}


def pmul(p, q):
    out = {}
    for m1, c1 in p.items():
        for m2, c2 in q.items():
            m = tuple(x + y for x, y in zip(m1, m2))
            out[m] = (out.get(m, 0) + c1 * c2) % P
    return {m: c for m, c in out.items() if c}


def var(i):
    return {tuple(1 if j == i else 0 for j in range(NV)): 1}


ONE = {(0, 0, 0, 0): 1}
G_MONOS = [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (0, 0, 0, 2), (1, 0, 0, 0), (0, 1, 0, 0),
           (0, 0, 1, 0), (0, 0, 0, 1), (0, 0, 0, 0)]


def rref_np(M, ncols=None):
    """Reduced row echelon form mod P of an int64 array (in place); returns pivot columns."""
    rows, cols = M.shape
    piv, r = [], 0
    for c in range(cols if ncols is None else ncols):
        nz = np.nonzero(M[r:, c])[0]
        if nz.size == 0:
            continue
        k = r + nz[0]
        if k != r:
            M[[r, k]] = M[[k, r]]
        M[r] = (M[r] * pow(int(M[r, c]), P - 2, P)) % P
        f = M[:, c].copy()
        f[r] = 0
        nzr = np.nonzero(f)[0]
        if nzr.size:
            M[nzr] = (M[nzr] - np.outer(f[nzr], M[r])) % P
        piv.append(c)
        r += 1
        if r == rows:
            break
    return piv


def epipolar_rows(rng):
    f1, f2 = rng.randrange(1, P), rng.randrange(1, P)  # the two focal lengths differ in general
    rows = []
    for _ in range(6):
        u1, v1, u2, v2 = (rng.randrange(P) for _ in range(4))
        r1 = f1 * f1 * (u1 * u1 + v1 * v1) % P
        r2 = f2 * f2 * (u2 * u2 + v2 * v2) % P
        rows.append([x % P for x in (u2 * u1, u2 * v1, v2 * u1, v2 * v1, u2 * r1, u2, v2 * r1,
                                     r2 * u1, r2 * v1, r1 * r2, v2, u1, v1, r1 + r2, 1)])
    return rows


def system_from_rows(rows):
    M = np.array(rows, dtype=np.int64)
    if rref_np(M, 6) != list(range(6)):
        return None
    g = [{m: int(M[k, 6 + j]) for j, m in enumerate(G_MONOS) if M[k, 6 + j]} for k in range(6)]
    neg = lambda p: pscale(p, P - 1)
    a, b, c, L = (var(i) for i in range(4))
    E = [[neg(g[0]), neg(g[1]), neg(g[5])], [neg(g[2]), neg(g[3]), a], [b, c, ONE]]
    p0 = padd(g[4], neg(pmul(L, g[5])))
    det = padd(pmul(E[0][0], padd(pmul(E[1][1], E[2][2]), neg(pmul(E[1][2], E[2][1])))),
               neg(pmul(E[0][1], padd(pmul(E[1][0], E[2][2]), neg(pmul(E[1][2], E[2][0]))))),
               pmul(E[0][2], padd(pmul(E[1][0], E[2][1]), neg(pmul(E[1][1], E[2][0])))))
    EEt = [[padd(*(pmul(E[i][k], E[j][k]) for k in range(3))) for j in range(3)] for i in range(3)]
    tr = padd(EEt[0][0], EEt[1][1], EEt[2][2])
    trace = []
    for i in range(3):
        for j in range(3):
            s = padd(*(pmul(EEt[i][k], E[k][j]) for k in range(3)))
            trace.append(padd(pscale(s, 2), neg(pmul(tr, E[i][j]))))
    return [p0, det] + trace


def instance(rng):
    while True:
        s = system_from_rows(epipolar_rows(rng))
        if s is not None:
            return s


# ---------------------------------------------------------------- monomials and Macaulay matrices
def grevlex_key(m):
    e = [m[i] for i in ORDER]
    return (sum(e), tuple(-v for v in reversed(e)))


def monomials_upto(d):
    return [m for m in itertools.product(range(d + 1), repeat=NV) if sum(m) <= d]


def shift(m, e):
    return tuple(a + b for a, b in zip(m, e))


def all_multiples(system, D):
    deg = [max(sum(m) for m in p) for p in system]
    return [(k, e) for k in range(len(system)) for e in monomials_upto(D - deg[k])]


def build(rows, system, cols):
    idx = {m: i for i, m in enumerate(cols)}
    M = np.zeros((len(rows), len(cols)), dtype=np.int64)
    for r, (k, e) in enumerate(rows):
        for m, c in system[k].items():
            s = shift(m, e)
            if s in idx:
                M[r, idx[s]] = c
    return M


def standard_monomials(system, D):
    rows = all_multiples(system, D)
    cols = sorted({shift(m, e) for k, e in rows for m in system[k]}, key=grevlex_key, reverse=True)
    M = build(rows, system, cols)
    piv = set(rref_np(M))
    std = [cols[i] for i in range(len(cols)) if i not in piv]
    # Non-pivots of the highest degrees are artefacts of the truncation at D: the basis is the
    # set of standard monomials below the first degree that has none.
    gap = next(d for d in range(D + 2) if not any(sum(m) == d for m in std))
    return sorted((m for m in std if sum(m) < gap), key=grevlex_key)


def columns(rows, system, B, R):
    Bs, Rs = set(B), set(R)
    mons = {shift(m, e) for k, e in rows for m in system[k]}
    excess = sorted((m for m in mons if m not in Bs and m not in Rs), key=grevlex_key, reverse=True)
    return excess, excess + list(R) + list(B)


def works(rows, system, B, R):
    if not set(R) <= {shift(m, e) for k, e in rows for m in system[k]}:
        return False
    excess, cols = columns(rows, system, B, R)
    M = build(rows, system, cols)
    piv = set(rref_np(M, len(excess) + len(R)))
    return all(len(excess) + i in piv for i in range(len(R)))


def prune(full, system, B, R, rng, chunk0=64):
    """Greedy row removal, trying chunks first (halving on failure)."""
    keep = list(full)
    order = sorted(keep, key=lambda r: (-sum(r[1]) - max(sum(m) for m in system[r[0]]), rng.random()))
    chunk = chunk0
    i = 0
    while chunk >= 1:
        i = 0
        changed = False
        while i < len(order):
            block = set(order[i:i + chunk])
            trial = [q for q in keep if q not in block]
            if works(trial, system, B, R):
                keep = trial
                order = order[:i] + order[i + chunk:]
                changed = True
            else:
                i += chunk
        print(f"  chunk {chunk}: {len(keep)} rows", flush=True)
        chunk //= 2
    return keep


def template(rows, system, B, R):
    excess, cols = columns(rows, system, B, R)
    M = build(rows, system, cols)
    piv = set(rref_np(M.copy(), len(excess) + len(R)))
    E = [m for i, m in enumerate(excess) if i in piv]
    return dict(B=B, R=R, E=E, rows=rows)


def action_from_template(t, system):
    nE, nR = len(t["E"]), len(t["R"])
    cols = t["E"] + t["R"] + t["B"]
    M = build(t["rows"], system, cols)
    if M.shape[0] != nE + nR:
        return None
    if rref_np(M, nE + nR) != list(range(nE + nR)):
        return None
    unit = tuple(1 if i == ACTION else 0 for i in range(NV))
    A = []
    for b in t["B"]:
        xb = shift(b, unit)
        if xb in t["B"]:
            A.append([1 if c == xb else 0 for c in t["B"]])
        else:
            row = M[nE + t["R"].index(xb)]
            A.append([int((-v) % P) for v in row[nE + nR:]])
    return A


def action_rect(rows, system, B, R):
    """Action matrix from a (non-square) template: rref with columns [excess | R | B]."""
    excess, cols = columns(rows, system, B, R)
    M = build(rows, system, cols)
    piv = rref_np(M, len(excess) + len(R))
    unit = tuple(1 if i == ACTION else 0 for i in range(NV))
    where = {cols[c]: r for r, c in enumerate(piv)}
    A = []
    for b in B:
        xb = shift(b, unit)
        if xb in B:
            A.append([1 if c == xb else 0 for c in B])
        else:
            row = M[where[xb]]
            A.append([int((-v) % P) for v in row[len(excess) + len(R):]])
    return A


def name(m):
    return "*".join(f"{v}^{e}" if e > 1 else v for v, e in zip(NAMES, m) if e) or "1"


def header_body(t, supports, D):
    """The lines of src/solvers/e6l_template.h after the common header."""
    nE, nR, nB = len(t["E"]), len(t["R"]), len(t["B"])
    cols = t["E"] + t["R"] + t["B"]
    idx = {m: i for i, m in enumerate(cols)}
    entries = []
    for r, (k, e) in enumerate(t["rows"]):
        for j, m in enumerate(supports[k]):
            s = shift(m, e)
            if s in idx:
                entries.append((r, idx[s], k, j))
    unit = tuple(1 if i == ACTION else 0 for i in range(NV))
    act = []
    for b in t["B"]:
        xb = shift(b, unit)
        act.append(f"{t['B'].index(xb)}" if xb in t["B"] else f"~{t['R'].index(xb)}")
    width = max(len(s) for s in supports)
    out = []
    out.append("// Elimination template of E6λ (Kukelova & Pajdla §3.1, system (9)–(11)) derived for the")
    out.append("// actual coefficient structure; see the script for the derivation and its checks.")
    out.append("// Variables: a = e23, b = e31, c = e32, L = λ (e33 = 1). Action: multiplication by L.")
    out.append(f"// grevlex priority {','.join(NAMES[i] for i in ORDER)}, multiples up to degree {D}.")
    out.append("#pragma once")
    out.append("")
    out.append("namespace radmatch::e6l_template {")
    out.append("")
    out.append(f"inline constexpr int kRows = {len(t['rows'])};  // = kE + kR: the square block")
    out.append(f"inline constexpr int kE = {nE};     // excess monomials")
    out.append(f"inline constexpr int kR = {nR};      // reducible monomials L·B \\ B")
    out.append(f"inline constexpr int kB = {nB};      // basis (standard monomials)")
    out.append(f"inline constexpr int kCols = {len(cols)};")
    out.append(f"inline constexpr int kEquations = {len(supports)};")
    out.append(f"inline constexpr int kSupport[kEquations] = {{{', '.join(str(len(s)) for s in supports)}}};")
    out.append("// Exponents (a, b, c, L) of the coefficients of P0..P10, in this order, zero-padded.")
    out.append(f"inline constexpr unsigned char kMonomials[kEquations][{width}][4] = {{")
    for sup in supports:
        cells = [f"{{{m[0]}, {m[1]}, {m[2]}, {m[3]}}}" for m in sup] + ["{0, 0, 0, 0}"] * (width - len(sup))
        out.append("    {" + ", ".join(cells) + "},")
    out.append("};")
    out.append("// Basis B: " + " ".join(name(m) for m in t["B"]))
    out.append(f"inline constexpr unsigned char kBasis[kB][4] = {{")
    out.append("    " + ", ".join(f"{{{m[0]}, {m[1]}, {m[2]}, {m[3]}}}" for m in t["B"]) + "};")
    out.append("")
    out.append(f"inline constexpr int kEntries = {len(entries)};")
    out.append("// Template entries: row, column, equation, index into that equation's coefficients.")
    out.append("struct Entry { short row, col; unsigned char eq, coeff; };")
    out.append("inline constexpr Entry kTemplate[kEntries] = {")
    for i in range(0, len(entries), 6):
        out.append("    " + " ".join(f"{{{r}, {c}, {k}, {j}}}," for r, c, k, j in entries[i:i + 6]))
    out.append("};")
    out.append("")
    out.append("// L·B[i] is B[j] (j ≥ 0) or the reducible monomial R[~j] (j < 0).")
    out.append(f"inline constexpr int kAction[kB] = {{{', '.join(act)}}};")
    out.append("")
    out.append("}  // namespace radmatch::e6l_template")
    return out


def main():
    ap = generator_common.add_mode_arguments(argparse.ArgumentParser())
    ap.add_argument("--degree", type=int, default=8)
    ap.add_argument("--bdegree", type=int, default=9, help="Macaulay degree for the standard monomials")
    ap.add_argument("--checks", type=int, default=3)
    ap.add_argument("--order", default="a,b,c,L")
    ap.add_argument("--noprune", action="store_true")
    args = ap.parse_args()
    global ORDER
    ORDER = tuple(NAMES.index(v) for v in args.order.split(","))
    rng = random.Random(2007)

    system = instance(rng)
    supports = [sorted(p.keys(), key=grevlex_key, reverse=True) for p in system]
    print("degrees:", [max(sum(m) for m in s) for s in supports], "terms:", [len(s) for s in supports])
    B = standard_monomials(system, args.bdegree)
    print(f"{len(B)} standard monomials (Macaulay degree {args.bdegree}):", " ".join(name(b) for b in B))
    assert len(B) == NSOL, "wrong number of standard monomials: raise --bdegree"
    unit = tuple(1 if i == ACTION else 0 for i in range(NV))
    R = sorted({shift(b, unit) for b in B} - set(B), key=grevlex_key, reverse=True)
    print(f"{len(R)} reducible:", " ".join(name(r) for r in R))
    full = all_multiples(system, args.degree)
    print(f"degree {args.degree}: {len(full)} rows")
    assert works(full, system, B, R), "degree too small"
    rows = full if args.noprune else prune(full, system, B, R, rng)
    rows = sorted(rows, key=lambda r: (r[0], grevlex_key(r[1])))
    t = template(rows, system, B, R)
    print(f"template: {len(rows)} rows, {len(t['E'])} excess + {len(R)} reducible + {len(B)} basis")

    for i in range(args.checks):
        # Over Z_P one of the ~900 coefficients vanishes by chance in about 3 % of the instances:
        # such an instance is not generic, draw another (a real change of support would fail all).
        for _ in range(20):
            s = instance(rng)
            if [sorted(p.keys(), key=grevlex_key, reverse=True) for p in s] == supports:
                break
        else:
            raise AssertionError("support changed")
        A = action_from_template(t, s)
        assert A is not None, "square block singular"
        A2 = action_rect(all_multiples(s, args.degree + 1), s, B, R)
        assert A == A2, "action matrix differs from the larger template's"
    print(f"verified on {args.checks} fresh instances over Z_{P}")
    text = generator_common.render(__file__, header_body(t, supports, args.degree))
    generator_common.finish(args, __file__, {"src/solvers/e6l_template.h": text})


if __name__ == "__main__":
    main()
