#!/usr/bin/env python3
"""Builds, checks and writes the elimination template of the E6λ solver (Kukelova & Pajdla,
"Two minimal problems for cameras with radial distortion", §3.1) over the prime field Z_p.

Conventions (radmatch, see src/solvers/e6l.h): rays r = (u, v, 1 + λρ) with (u, v) = x_n/f the
calibrated distorted point and ρ = |x_n|² its squared normalised radius; r2ᵀ E r1 = 0.
With e33 = 1 each point gives one equation in the 15 monomials
    X = (e11, e12, e21, e22, e13λ, e13, e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1)
(the paper's §3.1.1, transposed to r2ᵀ E r1). G-J on the first six columns gives
    e11 = −g1, e12 = −g2, e21 = −g3, e22 = −g4, e13 = −g6,   λe13 = −g5,
g_k linear in (e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1). The unknowns left are
    a = e23, b = e31, c = e32, L = λ − λ0
(λ0 a fixed shift, see below) and the system is the paper's (9)–(11):
    P0 = g5 − λ g6 (cubic),  P1 = det E (quintic),  P2..P10 = 2EEᵀE − tr(EEᵀ)E (row-major, ≤ 6),
with E = [[−g1, −g2, −g6], [−g3, −g4, a], [b, c, 1]]: 52 solutions.

The template is the one Martyushev, Vrablikova and Pajdla found by greedy parameter search
("Optimizing Elimination Templates by Greedy Parameter Search", CVPR 2022, problem
relpose_6p_rad; their equations are the transpose of these, so their (e32, e13, e23) are our
(a, b, c) and the three trace equations of their third column are our P8..P10): 39 multiples
    P0 · {1, a, b, c, L, a², b², c², L², L³, ab, aL, a²L, bc, bL, bL², b²L, ac, cL, cL², c²L,
          aL², abL, bcL, acL},   P1 · {1, L},   P2..P7 · {1},   P8..P10 · {1, L}
on 95 monomials. The action is multiplication by 1/L on the 56 monomials B of the template that
are divisible by L (a redundant basis: 52 solutions and 4 spurious eigenvalues): b/L is either in
B or one of the 20 monomials R not divisible by L; the other 19 columns E are eliminated first.
Eigenvalue 1/L, eigenvector B at the solution.

The shift λ0: a solution with L = 0 makes the R block singular, and λ = 0 (no distortion) is a
common case; L = λ − λ0 keeps the support of every equation (their supports are closed under
lowering the degree in λ), so the same template serves any λ0 and the solver picks one away from
the physical range.

Checks over Z_p on fresh instances built from random points with ρ = f²(u² + v²) (f per image,
exactly as the solver builds them) and a random shift:
 1. the supports and the 95 columns are those of the first instance;
 2. the 19 E columns are pivots, then the 20 × 20 R block is invertible;
 3. planted solutions: instances made from an essential matrix E = [t]×R (R by Cayley's formula,
    orthogonal over Z_p) and λ, with the second point of each pair on its epipolar curve; then
    P0..P10 vanish at the planted (a, b, c, L) and its basis vector B is an eigenvector of the
    1/L action matrix with eigenvalue 1/L, exactly.
With --write, src/solvers/e6l_template.h is (re)generated; --check exits 0 iff it is current
(scripts/generator_common.py).

Usage: python3 scripts/e6l_template.py [--write | --check] [--checks N]
"""
import argparse
import random

import numpy as np

import generator_common

P = 32003  # ≡ 3 (mod 4): square roots are a^((P+1)/4)
NV = 4
NAMES = ("a", "b", "c", "L")  # e23, e31, e32, λ − λ0
NSOL = 52


def monos(text):
    """'1 a bL a2L' → exponent tuples (a digit raises the preceding variable)."""
    out = []
    for word in text.split():
        e = [0] * NV
        last = None
        for ch in word:
            if ch == "1":
                continue
            if ch.isdigit():
                e[last] += int(ch) - 1
            else:
                last = NAMES.index(ch)
                e[last] += 1
        out.append(tuple(e))
    return out


# Multiples per equation (see the docstring).
SHIFTS = ([monos("1 a b c L a2 b2 c2 L2 L3 ab aL a2L bc bL bL2 b2L ac cL cL2 c2L aL2 abL bcL acL")]
          + [monos("1 L")] + [monos("1")] * 6 + [monos("1 L")] * 3)
# The columns eliminated first (all other monomials divisible by L are the basis).
EXCESS = monos("a3L3 a2bL3 ab2L3 b3L3 a2cL3 abcL3 b2cL3 ac2L3 a2L4 abL4 acL4 aL5 a2bL2 ab2L2 a2L3 abL3 "
               "acL3 aL4 aL3")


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


def const(c):
    return {(0,) * NV: c % P} if c % P else {}


def peval(p, x):
    out = 0
    for m, c in p.items():
        t = c
        for v, e in zip(x, m):
            t = t * pow(v, e, P) % P
        out += t
    return out % P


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


# ---------------------------------------------------------------- instances
def epipolar_row(u1, v1, r1, u2, v2, r2):
    return [x % P for x in (u2 * u1, u2 * v1, v2 * u1, v2 * v1, u2 * r1, u2, v2 * r1, r2 * u1, r2 * v1,
                            r1 * r2, v2, u1, v1, r1 + r2, 1)]


def random_rows(rng):
    f1, f2 = rng.randrange(1, P), rng.randrange(1, P)  # the two focal lengths differ in general
    rows = []
    for _ in range(6):
        u1, v1, u2, v2 = (rng.randrange(P) for _ in range(4))
        rows.append(epipolar_row(u1, v1, f1 * f1 * (u1 * u1 + v1 * v1), u2, v2, f2 * f2 * (u2 * u2 + v2 * v2)))
    return rows


def system_from_rows(rows, lam0):
    """P0..P10 in (a, b, c, L) with λ = L + λ0; None if the first six columns are singular."""
    M = np.array(rows, dtype=np.int64)
    if rref_np(M, 6) != list(range(6)):
        return None
    a, b, c, L = (var(i) for i in range(4))
    lam = padd(L, const(lam0))
    g_monos = [pmul(a, lam), pmul(b, lam), pmul(c, lam), pmul(lam, lam), a, b, c, lam, const(1)]
    g = [padd(*(pscale(g_monos[j], int(M[k, 6 + j])) for j in range(9))) for k in range(6)]
    neg = lambda p: pscale(p, P - 1)
    E = [[neg(g[0]), neg(g[1]), neg(g[5])], [neg(g[2]), neg(g[3]), a], [b, c, const(1)]]
    p0 = padd(g[4], neg(pmul(lam, g[5])))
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


def random_instance(rng):
    while True:
        s = system_from_rows(random_rows(rng), rng.randrange(P))
        if s is not None:
            return s


def matmul3(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) % P for j in range(3)] for i in range(3)]


def inverse3(A):
    M = np.array([list(r) + [1 if i == j else 0 for j in range(3)] for i, r in enumerate(A)], dtype=np.int64)
    if rref_np(M, 3) != [0, 1, 2]:
        return None
    return [[int(M[i, 3 + j]) for j in range(3)] for i in range(3)]


def planted_instance(rng):
    """(system, (a, b, c, L)) for an essential matrix and λ chosen first (see the docstring)."""
    while True:
        w = [rng.randrange(P) for _ in range(3)]
        S = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
        IpS = [[(int(i == j) + S[i][j]) % P for j in range(3)] for i in range(3)]
        ImS_inv = inverse3([[(int(i == j) - S[i][j]) % P for j in range(3)] for i in range(3)])
        if ImS_inv is None:
            continue
        Rot = matmul3(IpS, ImS_inv)  # Cayley: RᵀR = I over Z_p
        t = [rng.randrange(P) for _ in range(3)]
        Tx = [[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]]
        E = matmul3(Tx, Rot)
        if E[2][2] == 0:
            continue
        inv33 = pow(E[2][2], P - 2, P)
        E = [[e * inv33 % P for e in row] for row in E]
        lam, lam0 = rng.randrange(P), rng.randrange(P)
        f1, f2 = rng.randrange(1, P), rng.randrange(1, P)
        rows = []
        while len(rows) < 6:
            u1, v1, u2 = (rng.randrange(P) for _ in range(3))
            r1 = f1 * f1 * (u1 * u1 + v1 * v1) % P
            x1 = (u1, v1, (1 + lam * r1) % P)
            l = [sum(E[i][k] * x1[k] for k in range(3)) % P for i in range(3)]
            # l1 u2 + l2 v2 + l3 (1 + λ f2² (u2² + v2²)) = 0, a quadratic in v2.
            qa = l[2] * lam * f2 * f2 % P
            qb = l[1]
            qc = (l[0] * u2 + l[2] + qa * u2 * u2) % P
            if qa == 0:
                continue
            disc = (qb * qb - 4 * qa * qc) % P
            root = pow(disc, (P + 1) // 4, P)
            if root * root % P != disc:
                continue
            v2 = (-qb + root) * pow(2 * qa, P - 2, P) % P
            rows.append(epipolar_row(u1, v1, r1, u2, v2, f2 * f2 * (u2 * u2 + v2 * v2)))
        system = system_from_rows(rows, lam0)
        if system is not None:
            return system, (E[1][2], E[2][0], E[2][1], (lam - lam0) % P)


# ---------------------------------------------------------------- the template
def grevlex_key(m):
    return (sum(m), tuple(-v for v in reversed(m)))


def shift(m, e):
    return tuple(a + b for a, b in zip(m, e))


def layout(system):
    """Rows (equation, multiple) and the columns [E | R | B] of the template."""
    rows = [(k, e) for k, es in enumerate(SHIFTS) for e in es]
    mons = {shift(m, e) for k, e in rows for m in system[k]}
    E = sorted(EXCESS, key=grevlex_key, reverse=True)
    R = sorted((m for m in mons if m[3] == 0), key=grevlex_key, reverse=True)
    B = sorted((m for m in mons if m[3] >= 1 and m not in EXCESS), key=grevlex_key, reverse=True)
    return rows, E, R, B


def build(rows, system, cols):
    idx = {m: i for i, m in enumerate(cols)}
    M = np.zeros((len(rows), len(cols)), dtype=np.int64)
    for r, (k, e) in enumerate(rows):
        for m, c in system[k].items():
            M[r, idx[shift(m, e)]] = c
    return M


def action_matrix(system, rows, E, R, B):
    """The 1/L action matrix on B over Z_p, or None if the template does not reduce."""
    M = build(rows, system, E + R + B)
    nE, nR = len(E), len(R)
    if rref_np(M, nE + nR) != list(range(nE + nR)):
        return None
    A = np.zeros((len(B), len(B)), dtype=np.int64)
    for i, b in enumerate(B):
        q = (b[0], b[1], b[2], b[3] - 1)
        if q in B:
            A[i, B.index(q)] = 1
        else:
            A[i] = (-M[nE + R.index(q), nE + nR:]) % P
    return A


def name(m):
    return "*".join(f"{v}^{e}" if e > 1 else v for v, e in zip(NAMES, m) if e) or "1"


def header_body(rows, E, R, B, supports):
    """The lines of src/solvers/e6l_template.h after the common header."""
    cols = E + R + B
    idx = {m: i for i, m in enumerate(cols)}
    entries = []
    for r, (k, e) in enumerate(rows):
        for j, m in enumerate(supports[k]):
            entries.append((r, idx[shift(m, e)], k, j))
    act = []
    for b in B:
        q = (b[0], b[1], b[2], b[3] - 1)
        act.append(f"{B.index(q)}" if q in B else f"~{R.index(q)}")
    width = max(len(s) for s in supports)
    out = [
        "// Elimination template of E6λ (Kukelova & Pajdla §3.1, system (9)–(11)): the 39×95 template of",
        "// Martyushev, Vrablikova & Pajdla (CVPR 2022, relpose_6p_rad) in radmatch's variables; see the",
        "// script for the derivation and its checks over Z_p.",
        "// Variables: a = e23, b = e31, c = e32, L = λ − λ0 (e33 = 1). Action: multiplication by 1/L.",
        "#pragma once",
        "",
        "namespace radmatch::e6l_template {",
        "",
        f"inline constexpr int kRows = {len(rows)};",
        f"inline constexpr int kE = {len(E)};  // excess monomials, eliminated first",
        f"inline constexpr int kR = {len(R)};  // B/L \\ B: the monomials not divisible by L",
        f"inline constexpr int kB = {len(B)};  // basis: the template's other monomials (divisible by L)",
        f"inline constexpr int kCols = {len(cols)};",
        f"inline constexpr int kEquations = {len(supports)};",
        f"inline constexpr int kSupport[kEquations] = {{{', '.join(str(len(s)) for s in supports)}}};",
        "// Exponents (a, b, c, L) of the coefficients of P0..P10, in this order, zero-padded.",
        f"inline constexpr unsigned char kMonomials[kEquations][{width}][4] = {{",
    ]
    for sup in supports:
        cells = [f"{{{m[0]}, {m[1]}, {m[2]}, {m[3]}}}" for m in sup] + ["{0, 0, 0, 0}"] * (width - len(sup))
        out.append("    {" + ", ".join(cells) + "},")
    out.append("};")
    out.append("// Basis B: " + " ".join(name(m) for m in B))
    out.append("inline constexpr unsigned char kBasis[kB][4] = {")
    for i in range(0, len(B), 8):
        out.append("    " + " ".join(f"{{{m[0]}, {m[1]}, {m[2]}, {m[3]}}}," for m in B[i:i + 8]))
    out.append("};")
    out.append("")
    out.append(f"inline constexpr int kEntries = {len(entries)};")
    out.append("// Template entries: row, column, equation, index into that equation's coefficients.")
    out.append("struct Entry { unsigned char row, col, eq, coeff; };")
    out.append("inline constexpr Entry kTemplate[kEntries] = {")
    for i in range(0, len(entries), 6):
        out.append("    " + " ".join(f"{{{r}, {c}, {k}, {j}}}," for r, c, k, j in entries[i:i + 6]))
    out.append("};")
    out.append("")
    out.append("// B[i]/L is B[j] (j ≥ 0) or R[~j] (j < 0).")
    out.append(f"inline constexpr int kAction[kB] = {{{', '.join(act)}}};")
    out.append("")
    out.append("}  // namespace radmatch::e6l_template")
    return out


def main():
    ap = generator_common.add_mode_arguments(argparse.ArgumentParser())
    ap.add_argument("--checks", type=int, default=20)
    args = ap.parse_args()
    rng = random.Random(2007)

    system = random_instance(rng)
    supports = [sorted(p.keys(), key=grevlex_key, reverse=True) for p in system]
    print("degrees:", [max(sum(m) for m in s) for s in supports], "terms:", [len(s) for s in supports])
    rows, E, R, B = layout(system)
    print(f"template: {len(rows)} rows × {len(E) + len(R) + len(B)} columns = "
          f"{len(E)} excess + {len(R)} reducible + {len(B)} basis")
    assert (len(rows), len(E), len(R), len(B)) == (39, 19, 20, 56), "not the 39×95 template"
    assert all(m in B or m in R for m in monos("1 a b c L"))
    assert all((b[0], b[1], b[2], b[3] - 1) in set(B) | set(R) for b in B), "B/L ⊄ B ∪ R"

    for i in range(args.checks):
        s = random_instance(rng)
        assert [sorted(p.keys(), key=grevlex_key, reverse=True) for p in s] == supports, "support changed"
        assert layout(s) == (rows, E, R, B), "columns changed"
        assert action_matrix(s, rows, E, R, B) is not None, "template does not reduce"
        s, x = planted_instance(rng)
        assert all(peval(p, x) == 0 for p in s), "planted solution is not a root"
        A = action_matrix(s, rows, E, R, B)
        assert A is not None, "template does not reduce on a planted instance"
        v = np.array([peval({m: 1}, x) for m in B], dtype=np.int64)
        assert np.array_equal(A.dot(v) % P, v * pow(x[3], P - 2, P) % P), "B(s) is not an eigenvector"
    print(f"verified on {args.checks} random and {args.checks} planted instances over Z_{P}")
    text = generator_common.render(__file__, header_body(rows, E, R, B, supports))
    generator_common.finish(args, __file__, {"src/solvers/e6l_template.h": text})


if __name__ == "__main__":
    main()
