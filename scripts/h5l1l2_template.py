#!/usr/bin/env python3
"""Derives, checks and writes the elimination template of the H5λ1λ2 solver (Kukelova, Heller,
Bujnak, Pajdla, "Radial distortion homography", CVPR 2015, §3) for the ACTUAL coefficient
structure of its system (20).

Why not random coefficients: the coefficients of (20) are not independent (eq. 12, and
m6,8 = m6,10 = m7,8 = m7,10 = 0). So every problem instance is built here exactly as the C++
solver (src/solvers/h5l1l2.cpp) builds it, from random point correspondences over the prime
field Z_p:

  third row of [x']x H x = 0:  M1 v1 = 0,  v1 = [h11 h12 h13 h21 h22 h23 λh13 λh23],
  v1 = γ1 n1 + γ2 n2 + n3  (a GENERIC basis of null(M1): an echelon basis has structural zeros),
  (8), (9):  v7 = λ v3,  v8 = λ v6,
  per point:  w'(x'(Hx)1 + y'(Hx)2) − r'²(Hx)3 = 0   (−y'·row1 + x'·row2 of (4); with the third
             row it is equivalent to rows 1 and 2 whenever r' ≠ 0, and never degenerates for
             points on an axis, unlike either row alone),
  G-J of the 7×13 M2, monomials [h31 h32 h33 λh33 λ'γ1 λγ1 γ1 | λ'γ2 λγ2 λ' λ γ2 1], giving
  rows "pivot + f_k", and (20):   E1 = λ f3 − f4,   E2 = λ' f7 − f5,   E3 = λ f7 − f6.

Variables: L = λ (image 1), Lp = λ' (image 2), G = γ2; monomials are exponent triples (a, b, c)
for L^a Lp^b G^c.

Steps:
 1. A Gröbner basis (grevlex, variable order below) gives the 5 standard monomials B.
 2. Multiples m·E_k up to total degree 6 form a Macaulay matrix with columns
    [excess E | reducible R = L·B \\ B | B]; rows are pruned greedily (several random orders,
    the smallest kept) while every monomial of R remains a pivot of its row echelon form.
 3. Excess columns that are never pivots are structurally dependent; they are dropped, which
    leaves a square (|E|+|R|) block: with W the row operations to echelon form, W·[E_piv R] is
    block triangular with identity diagonal blocks, so the square block is invertible and
    solving with it yields exactly the R rows of the echelon form.
 4. Verification on fresh random instances over Z_p: the square block is invertible and the
    action matrix of multiplication by L read from the template equals the one from the
    Gröbner basis normal forms.
 5. With --write, src/solvers/h5l1l2_template.h is (re)generated; --check exits 0 iff it is
    current (scripts/generator_common.py).

With --order L,Lp,G (grevlex λ > λ' > γ2) the same procedure gives 16 rows × 21 columns on the
basis {1, γ2, γ2², λ', λ}: the size the paper reports. The default order (λ' > γ2 > λ) gives
13 × 18 on {1, λ, γ2, λ', λ²}, which the solver uses.

Usage: python3 scripts/h5l1l2_template.py [--write | --check] [--tries N] [--checks N] [--order L,Lp,G]
"""
import argparse
import itertools
import random

import sympy

import generator_common

P = 30011  # prime field for the exact computations
L, Lp, G = sympy.symbols("L Lp G")
VARS = (L, Lp, G)
NAMES = ("L", "Lp", "G")
ORDER = (1, 2, 0)  # grevlex with Lp > G > L: gives the smallest template (see --order)
ACTION = 0  # multiplication by L = λ


def inv(a):
    return pow(a % P, P - 2, P)


def rref(M, ncols=None):
    """Reduced row echelon form mod P of M (list of lists, in place); returns pivot columns."""
    rows = len(M)
    cols = len(M[0]) if M else 0
    piv, r = [], 0
    for c in range(cols if ncols is None else ncols):
        k = next((i for i in range(r, rows) if M[i][c] % P), None)
        if k is None:
            continue
        M[r], M[k] = M[k], M[r]
        s = inv(M[r][c])
        M[r] = [(v * s) % P for v in M[r]]
        for i in range(rows):
            if i != r and M[i][c] % P:
                f = M[i][c]
                M[i] = [(a - f * b) % P for a, b in zip(M[i], M[r])]
        piv.append(c)
        r += 1
        if r == rows:
            break
    return piv


def kernel(M, n):
    A = [row[:] for row in M]
    piv = rref(A)
    basis = []
    for fc in (c for c in range(n) if c not in piv):
        v = [0] * n
        v[fc] = 1
        for r, pc in enumerate(piv):
            v[pc] = (-A[r][fc]) % P
        basis.append(v)
    return basis


M2_COLS = ["h31", "h32", "h33", "Lh33", "Lpg1", "Lg1", "g1", "LpG", "LG", "Lp", "L", "G", "1"]
F_MONOS = [(0, 1, 1), (1, 0, 1), (0, 1, 0), (1, 0, 0), (0, 0, 1), (0, 0, 0)]  # LpG LG Lp L G 1


def instance(rng):
    """System (20) over Z_p from 5 random correspondences: [E1, E2, E3] as {monomial: coeff}."""
    while True:
        pts = [[rng.randrange(P) for _ in range(4)] for _ in range(5)]
        M1 = []
        for x, y, xp, yp in pts:
            r2 = x * x + y * y
            M1.append([v % P for v in (-yp * x, -yp * y, -yp, xp * x, xp * y, xp, -yp * r2, xp * r2)])
        N = kernel(M1, 8)
        if len(N) != 3:
            continue
        T = [[rng.randrange(P) for _ in range(3)] for _ in range(3)]
        n1, n2, n3 = ([sum(T[i][j] * N[j][c] for j in range(3)) % P for c in range(8)] for i in range(3))
        rows = []
        for a, b in ((6, 2), (7, 5)):  # (8): v7 − λ v3 = 0, (9): v8 − λ v6 = 0 (0-based)
            row = [0] * 13
            row[M2_COLS.index("Lg1")], row[M2_COLS.index("g1")] = -n1[b], n1[a]
            row[M2_COLS.index("LG")], row[M2_COLS.index("G")] = -n2[b], n2[a]
            row[M2_COLS.index("L")], row[M2_COLS.index("1")] = -n3[b], n3[a]
            rows.append([v % P for v in row])
        for x, y, xp, yp in pts:
            r2, rp2 = x * x + y * y, xp * xp + yp * yp
            u = [xp * x, xp * y, xp, yp * x, yp * y, yp, xp * r2, yp * r2]
            s = [sum(ui * ni for ui, ni in zip(u, n)) % P for n in (n1, n2, n3)]
            row = [0] * 13
            row[0], row[1], row[2], row[3] = -rp2 * x, -rp2 * y, -rp2, -rp2 * r2
            row[M2_COLS.index("Lpg1")], row[M2_COLS.index("g1")] = rp2 * s[0], s[0]
            row[M2_COLS.index("LpG")], row[M2_COLS.index("G")] = rp2 * s[1], s[1]
            row[M2_COLS.index("Lp")], row[M2_COLS.index("1")] = rp2 * s[2], s[2]
            rows.append([v % P for v in row])
        M2 = rows[2:] + rows[:2]
        if rref(M2, 7) != list(range(7)):
            continue
        f = [dict(zip(F_MONOS, M2[k][7:])) for k in range(7)]  # f[0] = f1 ... f[6] = f7
        return make_system(f)


def make_system(f):
    def times(poly, e):
        return {tuple(a + b for a, b in zip(m, e)): c for m, c in poly.items()}

    def sub(a, b):
        out = dict(a)
        for m, c in b.items():
            out[m] = out.get(m, 0) - c
        return {m: c % P for m, c in out.items() if c % P}

    return [sub(times(f[2], (1, 0, 0)), f[3]),   # E1 = λ f3 − f4
            sub(times(f[6], (0, 1, 0)), f[4]),   # E2 = λ' f7 − f5
            sub(times(f[6], (1, 0, 0)), f[5])]   # E3 = λ f7 − f6


def to_sympy(poly):
    return sum(c * L**a * Lp**b * G**g for (a, b, g), c in poly.items())


def grevlex_key(m):
    """Larger key = larger monomial in grevlex with the variable priority ORDER."""
    e = [m[i] for i in ORDER]
    return (sum(e), tuple(-v for v in reversed(e)))


def groebner(system):
    gens = [VARS[i] for i in ORDER]
    return sympy.groebner([to_sympy(p) for p in system], *gens, order="grevlex", modulus=P), gens


def standard_monomials(system):
    gb, gens = groebner(system)
    leads = []
    for g in gb.exprs:
        lm = sympy.Poly(g, *gens).monoms(order="grevlex")[0]
        e = [0, 0, 0]
        for i, v in zip(ORDER, lm):
            e[i] = v
        leads.append(tuple(e))
    std = [m for m in itertools.product(range(8), repeat=3)
           if not any(all(m[i] >= l[i] for i in range(3)) for l in leads)]
    return sorted(std, key=grevlex_key)


def shift(m, e):
    return tuple(a + b for a, b in zip(m, e))


def macaulay(rows, system, B, R):
    """Rows m·E_k with columns [excess (grevlex descending) | R | B]."""
    Bs, Rs = set(B), set(R)
    mons = {shift(m, e) for k, e in rows for m in system[k]}
    excess = sorted((m for m in mons if m not in Bs and m not in Rs), key=grevlex_key, reverse=True)
    cols = excess + list(R) + list(B)
    idx = {m: i for i, m in enumerate(cols)}
    M = []
    for k, e in rows:
        row = [0] * len(cols)
        for m, c in system[k].items():
            row[idx[shift(m, e)]] = c
        M.append(row)
    return M, cols, excess


def works(rows, system, B, R):
    if not set(R) <= {shift(m, e) for k, e in rows for m in system[k]}:
        return False
    M, cols, _ = macaulay(rows, system, B, R)
    piv = {cols[c] for c in rref([r[:] for r in M])}
    return all(r in piv for r in R)


def find_template(system, tries, rng, max_deg=6):
    B = standard_monomials(system)
    unit = tuple(1 if i == ACTION else 0 for i in range(3))
    R = sorted({shift(b, unit) for b in B} - set(B), key=grevlex_key, reverse=True)
    deg = [max(sum(m) for m in p) for p in system]
    full = [(k, e) for k in range(3) for e in itertools.product(range(max_deg + 1), repeat=3)
            if sum(e) + deg[k] <= max_deg]
    assert works(full, system, B, R), "degree too small"
    best = None
    for t in range(tries):
        order = sorted(full, key=lambda r: (-sum(r[1]), r)) if t == 0 else rng.sample(full, len(full))
        keep = list(full)
        for r in order:
            trial = [q for q in keep if q != r]
            if works(trial, system, B, R):
                keep = trial
        if best is None or len(keep) < len(best):
            best = keep
    rows = sorted(best, key=lambda r: (r[0], grevlex_key(r[1])))
    M, cols, excess = macaulay(rows, system, B, R)
    piv = {cols[c] for c in rref([r[:] for r in M])}
    E = [m for m in excess if m in piv]  # the non-pivot excess columns are dropped (step 3)
    return dict(B=B, R=R, E=E, rows=rows)


def template_matrix(t, system):
    cols = t["E"] + t["R"] + t["B"]
    idx = {m: i for i, m in enumerate(cols)}
    M = []
    for k, e in t["rows"]:
        row = [0] * len(cols)
        for m, c in system[k].items():
            s = shift(m, e)
            if s in idx:
                row[idx[s]] = c
        M.append(row)
    return M


def action_from_template(t, system):
    """Multiplication-by-L matrix A with L·B = A B (rows over B), from the square block."""
    nE, nR, nB = len(t["E"]), len(t["R"]), len(t["B"])
    M = template_matrix(t, system)
    assert len(M) == nE + nR, "template block is not square"
    piv = rref(M, nE + nR)
    if piv != list(range(nE + nR)):
        return None  # singular square block
    unit = tuple(1 if i == ACTION else 0 for i in range(3))
    A = []
    for b in t["B"]:
        xb = shift(b, unit)
        if xb in t["B"]:
            A.append([1 if c == xb else 0 for c in t["B"]])
        else:
            row = M[nE + t["R"].index(xb)]
            A.append([(-v) % P for v in row[nE + nR:]])
    return A


def action_from_groebner(t, system):
    gb, gens = groebner(system)
    unit = tuple(1 if i == ACTION else 0 for i in range(3))
    A = []
    for b in t["B"]:
        nf = gb.reduce(to_sympy({shift(b, unit): 1}))[1]
        poly = sympy.Poly(nf, *VARS, modulus=P)
        coeff = {m: c % P for m, c in poly.terms()}
        A.append([coeff.get(c, 0) % P for c in t["B"]])
    return A


def name(m):
    return "*".join(f"{v}^{e}" if e > 1 else v for v, e in zip(NAMES, m) if e) or "1"


def header_body(t, supports):
    """The lines of src/solvers/h5l1l2_template.h after the common header."""
    nE, nR, nB = len(t["E"]), len(t["R"]), len(t["B"])
    cols = t["E"] + t["R"] + t["B"]
    idx = {m: i for i, m in enumerate(cols)}
    entries = []
    for r, (k, e) in enumerate(t["rows"]):
        for j, m in enumerate(supports[k]):
            s = shift(m, e)
            if s in idx:
                entries.append((r, idx[s], k, j))
    unit = tuple(1 if i == ACTION else 0 for i in range(3))
    act = []
    for b in t["B"]:
        xb = shift(b, unit)
        act.append(f"{t['B'].index(xb)}" if xb in t["B"] else f"~{t['R'].index(xb)}")
    out = []
    out.append("// Elimination template of H5λ1λ2 (Kukelova et al. 2015, system (20)) derived for the")
    out.append("// actual coefficient structure; see the script for the derivation and its checks.")
    out.append("// Variables: L = λ1, Lp = λ2, G = γ2. Action: multiplication by L.")
    out.append("#pragma once")
    out.append("")
    out.append("namespace radmatch::h5l1l2_template {")
    out.append("")
    out.append(f"inline constexpr int kRows = {len(t['rows'])};   // = kE + kR: the square block")
    out.append(f"inline constexpr int kE = {nE};       // excess monomials")
    out.append(f"inline constexpr int kR = {nR};        // reducible monomials L·B \\ B")
    out.append(f"inline constexpr int kB = {nB};        // basis (standard monomials)")
    out.append(f"inline constexpr int kCols = {len(cols)};")
    out.append("")
    for k, sup in enumerate(supports):
        out.append(f"// Coefficient order of E{k + 1}: " + " ".join(name(m) for m in sup))
    out.append(f"inline constexpr int kSupport[3] = {{{', '.join(str(len(s)) for s in supports)}}};")
    out.append("// Exponents (L, Lp, G) of those coefficients, zero-padded.")
    width = max(len(sup) for sup in supports)
    out.append(f"inline constexpr unsigned char kMonomials[3][{width}][3] = {{")
    for sup in supports:
        cells = [f"{{{a}, {b}, {c}}}" for a, b, c in sup] + ["{0, 0, 0}"] * (width - len(sup))
        out.append("    {" + ", ".join(cells) + "},")
    out.append("};")
    out.append("// Columns: " + " ".join(name(m) for m in cols))
    out.append("// Rows (equation × multiplier): " + " ".join(f"E{k + 1}*{name(e)}" for k, e in t["rows"]))
    out.append("// Basis B: " + " ".join(name(m) for m in t["B"]))
    out.append("")
    out.append("// Writes the nonzero entries of the template T (kRows × kCols, zeroed by the caller) from")
    out.append("// the coefficients e[0], e[1], e[2] of E1, E2, E3. Dropped excess columns are skipped.")
    out.append("template <typename Matrix>")
    out.append("inline void fill(Matrix& T, const double* e1, const double* e2, const double* e3) {")
    for r, c, k, j in entries:
        out.append(f"  T({r}, {c}) = e{k + 1}[{j}];")
    out.append("}")
    out.append("")
    out.append("// L·B[i] is B[j] (j ≥ 0) or the reducible monomial R[~j] (j < 0).")
    out.append(f"inline constexpr int kAction[kB] = {{{', '.join(act)}}};")
    out.append("// Positions in B of 1, G (γ2), Lp (λ2), L (λ1), L^2.")
    pos = [t["B"].index(m) for m in ((0, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0), (2, 0, 0))]
    out.append(f"inline constexpr int kOne = {pos[0]}, kG = {pos[1]}, kLp = {pos[2]}, kL = {pos[3]}, "
               f"kL2 = {pos[4]};")
    out.append("")
    out.append("}  // namespace radmatch::h5l1l2_template")
    return out


def main():
    ap = generator_common.add_mode_arguments(argparse.ArgumentParser())
    ap.add_argument("--tries", type=int, default=20)
    ap.add_argument("--checks", type=int, default=50)
    ap.add_argument("--order", default="Lp,G,L",
                    help="grevlex variable priority; L,Lp,G reproduces the paper's 16x21 template "
                         "(B = 1, G, G^2, Lp, L); the default gives 13x18")
    args = ap.parse_args()
    global ORDER
    ORDER = tuple(NAMES.index(v) for v in args.order.split(","))
    rng = random.Random(2015)

    system = instance(rng)
    supports = [sorted(p.keys(), key=grevlex_key, reverse=True) for p in system]
    print("supports:", [[name(m) for m in s] for s in supports])
    t = find_template(system, args.tries, rng)
    print(f"B = {[name(b) for b in t['B']]}, R = {[name(r) for r in t['R']]}")
    print(f"template: {len(t['rows'])} rows, {len(t['E'])} excess + {len(t['R'])} reducible + "
          f"{len(t['B'])} basis = {len(t['E']) + len(t['R']) + len(t['B'])} columns")
    print("rows:", " ".join(f"E{k + 1}*{name(e)}" for k, e in t["rows"]))

    for i in range(args.checks):
        s = instance(rng)
        assert [sorted(p.keys(), key=grevlex_key, reverse=True) for p in s] == supports, "support changed"
        assert standard_monomials(s) == t["B"], "standard monomials changed"
        A = action_from_template(t, s)
        assert A is not None, "square block singular"
        assert A == action_from_groebner(t, s), "action matrix differs from the Gröbner basis one"
        # The eigenvalues of A are the λ1 of the solutions: its characteristic polynomial has
        # degree 5 = the number of solutions.
    print(f"verified on {args.checks} fresh instances over Z_{P}: action matrices match the Gröbner basis")

    if (args.write or args.check) and ORDER != (1, 2, 0):
        raise SystemExit("src/solvers/h5l1l2.cpp expects the basis of the default order")
    text = generator_common.render(__file__, header_body(t, supports))
    generator_common.finish(args, __file__, {"src/solvers/h5l1l2_template.h": text})


if __name__ == "__main__":
    main()
