#!/usr/bin/env python3
"""Offline generator of the elimination template of the f9l1l2 solver.

Problem (Kukelova & Pajdla, "Two minimal problems for cameras with radial distortion", §3.2),
written in radmatch's convention p2ᵀ F p1 = 0 (the paper writes the transpose):

    p1 = (x1, y1, 1 + λ1 r1²),  p2 = (x2, y2, 1 + λ2 r2²),  9 correspondences,  det F = 0,  F33 = 1.

Each correspondence gives one linear equation in the 16 monomials

    [F11 F12 F21 F22 F31λ2 F31 F32λ2 F32 F13λ1 | F23λ1 λ1λ2 F13 F23 λ1 λ2 1]

(radmatch's F31, F32 are the paper's f13, f23; our F13, F23 are its f31, f32). Gauss–Jordan on the
first nine columns (the paper's eq. 16) leaves, row i: pivot_i + Σ_k R[i,k] m_k = 0 with
m = [F23λ1, λ1λ2, F13, F23, λ1, λ2, 1]. Writing g_i = Σ_k R[i,k] m_k, eq. 17 gives
F11 = -g0, F12 = -g1, F21 = -g2, F22 = -g3, F31 = -g5, F32 = -g7, and eq. 18 four polynomial
equations in the unknowns x = (a, b, l1, l2) = (F13, F23, λ1, λ2):

    e0 = g4 - λ2 g5            (cubic,   F31λ2 = λ2 F31)
    e1 = g6 - λ2 g7            (cubic,   F32λ2 = λ2 F32)
    e2 = a λ1 + g8             (quadratic)
    e3 = det [[-g0, -g1, a], [-g2, -g3, b], [-g5, -g7, 1]]   (quintic)

with 24 solutions. The solver builds an elimination template from monomial multiples of e0..e3
and uses the action matrix of multiplication by λ1 with the basis chosen at run time by
column-pivoted QR among a set P of "permissible" monomials (Byröd, Josephson, Åström, "Fast and
stable polynomial equation solving and its application to computer vision", IJCV 2009).
Template columns are ordered [E | R | P]: E excess monomials (eliminated first), R = λ1·P \\ P
(reducible, must all be pivots), P permissible. The template is valid when, after eliminating
E and R, the remaining rows have rank |P| - 24 on the P columns.

Search (all in a prime field Z_p with random data, which is generic for this problem):
  1. rows: every multiple m·e_i of total degree <= 7;
  2. P: the monomials m with λ1·m among the monomials of the degree-5 template, minus those whose
     λ1-multiple cannot be reduced (repeated until every R column is a pivot);
  3. greedy removal of rows (highest degree first, then a second pass) while the template stays
     valid; E columns that are not pivots are dependent on the pivot ones and are dropped.
The result is checked on further random instances and written to f9l1l2_template.json (--search);
from that file, --write writes the C++ include src/solvers/f9l1l2_template.inc (coefficients of
e0..e3 as functions of R, the scatter table of the template and the monomial bookkeeping) and
--check exits 0 iff the include is current (scripts/generator_common.py).

Usage:
    python3 scripts/f9l1l2_template.py --search   # minutes; writes scripts/f9l1l2_template.json
    python3 scripts/f9l1l2_template.py --write    # writes src/solvers/f9l1l2_template.inc
    python3 scripts/f9l1l2_template.py --check    # is src/solvers/f9l1l2_template.inc current?
Requires sympy and numpy.
"""
import argparse
import itertools
import json
import os
import random
import time

import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

import generator_common

HERE = os.path.dirname(os.path.abspath(__file__))
JSON_PATH = os.path.join(HERE, "f9l1l2_template.json")
INC_PATH = "src/solvers/f9l1l2_template.inc"  # from the repository root

PRIME = 30011
NV = 4                      # unknowns (a, b, l1, l2) = (F13, F23, λ1, λ2)
ACTION = 2                  # action variable: λ1
TEMPLATE_DEGREE = 7         # multiples up to this total degree before reduction
P_DEGREE = 5                # P = {m : λ1·m is a monomial of the degree-5 template}
SEARCH_SEED = 1

# --------------------------------------------------------------------------------------------
# The polynomial system, symbolic in R.

A, B, L1, L2 = sp.symbols("a b l1 l2")
VARS = (A, B, L1, L2)
R_SYMS = sp.Matrix(9, 7, lambda i, k: sp.Symbol(f"R{i}{k}"))


def equations():
    """The four equations as lists of (exponent tuple, sympy coefficient in R)."""
    m = [B * L1, L1 * L2, A, B, L1, L2, 1]
    g = [sum(R_SYMS[i, k] * m[k] for k in range(7)) for i in range(9)]
    F = sp.Matrix([[-g[0], -g[1], A], [-g[2], -g[3], B], [-g[5], -g[7], 1]])
    eqs = [g[4] - L2 * g[5], g[6] - L2 * g[7], A * L1 + g[8], F.det()]
    out = []
    for e in eqs:
        p = sp.Poly(sp.expand(e), *VARS)
        out.append([(tuple(int(v) for v in mono), coef) for mono, coef in zip(p.monoms(), p.coeffs())])
    return out


TERMS = equations()
DEGREES = [max(sum(mono) for mono, _ in t) for t in TERMS]


def correspondence_row(x1, y1, x2, y2):
    r1 = x1 * x1 + y1 * y1
    r2 = x2 * x2 + y2 * y2
    return [x2 * x1, x2 * y1, y2 * x1, y2 * y1, r2 * x1, x1, r2 * y1, y1, x2 * r1,
            y2 * r1, r1 * r2, x2, y2, r1, r2, 1]


# --------------------------------------------------------------------------------------------
# Arithmetic in Z_p.

def rref_mod(A_):
    """Reduced row echelon form over Z_p; returns (rows, pivot columns)."""
    A_ = A_.copy() % PRIME
    m, n = A_.shape
    piv = []
    r = 0
    for c in range(n):
        if r >= m:
            break
        nz = np.nonzero(A_[r:, c])[0]
        if len(nz) == 0:
            continue
        pr = r + nz[0]
        if pr != r:
            A_[[r, pr]] = A_[[pr, r]]
        A_[r] = (A_[r] * pow(int(A_[r, c]), -1, PRIME)) % PRIME
        col = A_[:, c].copy()
        col[r] = 0
        rows = np.nonzero(col)[0]
        if len(rows):
            A_[rows] = (A_[rows] - np.outer(col[rows], A_[r])) % PRIME
        piv.append(c)
        r += 1
    return A_[:r], piv


def instance_mod(seed):
    """Coefficients of e0..e3 (mod p) for nine random correspondences in Z_p."""
    rnd = random.Random(seed)
    M = np.array([correspondence_row(*[rnd.randrange(PRIME) for _ in range(4)]) for _ in range(9)],
                 dtype=np.int64) % PRIME
    Rr, piv = rref_mod(M)
    assert piv == list(range(9)), "degenerate random instance"
    sub = {R_SYMS[i, k]: int(Rr[i, 9 + k]) for i in range(9) for k in range(7)}
    return [[int(sp.Integer(coef.subs(sub))) % PRIME for _, coef in t] for t in TERMS]


# --------------------------------------------------------------------------------------------
# Templates.

def grevlex_key(m):
    return (sum(m), tuple(-v for v in reversed(m)))


def monomials_upto(d):
    return [m for m in itertools.product(range(d + 1), repeat=NV) if sum(m) <= d]


def mul(m1, m2):
    return tuple(x + y for x, y in zip(m1, m2))


ACT = tuple(1 if i == ACTION else 0 for i in range(NV))


def all_rows(degree):
    return [(i, m) for i in range(4) for m in monomials_upto(degree - DEGREES[i])]


def monomials_of(rows):
    out = set()
    for eq, mult in rows:
        for mono, _ in TERMS[eq]:
            out.add(mul(mono, mult))
    return out


def layout(rows, P):
    mons = monomials_of(rows)
    Pset = set(P)
    Rm = sorted({mul(ACT, m) for m in P} - Pset, key=grevlex_key, reverse=True)
    Em = sorted([m for m in mons if m not in Pset and m not in set(Rm)], key=grevlex_key, reverse=True)
    return Em, Rm, mons


def analyse(coeffs, rows, P):
    """Pivot structure of the template [E | R | P] over Z_p."""
    Em, Rm, mons = layout(rows, P)
    if not set(Rm) <= mons:
        return None
    cols = Em + Rm + list(P)
    index = {m: j for j, m in enumerate(cols)}
    T = np.zeros((len(rows), len(cols)), dtype=np.int64)
    for r, (eq, mult) in enumerate(rows):
        for (mono, _), c in zip(TERMS[eq], coeffs[eq]):
            T[r, index[mul(mono, mult)]] = c
    _, piv = rref_mod(T)
    ps = set(piv)
    nE, nR = len(Em), len(Rm)
    return dict(E=Em, R=Rm, E_pivots=[m for j, m in enumerate(Em) if j in ps],
                bad_R=[Rm[j] for j in range(nR) if nE + j not in ps],
                quotient=len(P) - sum(1 for c in piv if c >= nE + nR))


def valid(coeffs, rows, P):
    info = analyse(coeffs, rows, P)
    return info is not None and not info["bad_R"] and info["quotient"] == 24


def search():
    t0 = time.time()
    coeffs = instance_mod(SEARCH_SEED)
    rows = all_rows(TEMPLATE_DEGREE)
    mons5 = monomials_of(all_rows(P_DEGREE))
    P = sorted([m for m in mons5 if mul(ACT, m) in mons5], key=grevlex_key, reverse=True)
    while True:
        info = analyse(coeffs, rows, P)
        if not info["bad_R"]:
            break
        bad = {tuple(x - y for x, y in zip(r, ACT)) for r in info["bad_R"]}
        P = [m for m in P if m not in bad]
    assert info["quotient"] == 24, f"quotient {info['quotient']}"
    print(f"start: {len(rows)} rows, |P| = {len(P)}", flush=True)
    keep = list(rows)
    order = sorted(rows, key=lambda r: (-(sum(r[1]) + DEGREES[r[0]]), -sum(r[1]), r))
    for pass_rows in (order, list(reversed(order))):
        for r in pass_rows:
            if r not in keep:
                continue
            trial = [x for x in keep if x != r]
            if valid(coeffs, trial, P):
                keep = trial
        print(f"pass: {len(keep)} rows ({time.time() - t0:.0f} s)", flush=True)
    keep.sort(key=lambda r: (r[0], grevlex_key(r[1])))
    for seed in range(2, 7):
        assert valid(instance_mod(seed), keep, P), f"template fails on instance {seed}"
    info = analyse(coeffs, keep, P)
    result = dict(action=ACTION, rows=[[eq, list(m)] for eq, m in keep], P=[list(m) for m in P],
                  R=[list(m) for m in info["R"]], E=[list(m) for m in info["E_pivots"]])
    with open(JSON_PATH, "w") as f:
        json.dump(result, f, indent=1)
    print(f"template {len(keep)} x {len(info['E_pivots']) + len(info['R']) + len(P)}: "
          f"E {len(info['E_pivots'])} (of {len(info['E'])}), R {len(info['R'])}, P {len(P)}")


# --------------------------------------------------------------------------------------------
# C++ emission.

class _Printer(C99CodePrinter):
    """C printer writing small integer powers as products (no std::pow)."""

    def _print_Pow(self, expr):
        if expr.exp.is_Integer and 1 < int(expr.exp) <= 4:
            base = self.parenthesize(expr.base, PRECEDENCE["Mul"])
            return "*".join([base] * int(expr.exp))
        return super()._print_Pow(expr)


def cpp_expr(e):
    s = _Printer().doprint(e)
    for i in range(9):
        for k in range(7):
            s = s.replace(f"R{i}{k}", f"R[{i * 7 + k}]")
    return s


def column_layout(rows, P, Rm):
    """Columns [E | R | P] for the emitted template. E and R are each ordered by increasing
    number of nonzeros (less fill-in in the elimination; the Schur complement on P does not
    depend on the order), and the E columns that are not pivots over Z_p are dropped: they are
    linear combinations of the pivot ones, so the R rows do not depend on them."""
    mons = monomials_of(rows)
    count = {m: 0 for m in mons}
    for eq, mult in rows:
        for mono, _ in TERMS[eq]:
            count[mul(mono, mult)] += 1
    Em = [m for m in mons if m not in set(P) and m not in set(Rm)]
    Em.sort(key=lambda m: (count[m], grevlex_key(m)))
    Rm = sorted(Rm, key=lambda m: (count[m], grevlex_key(m)))
    coeffs = instance_mod(SEARCH_SEED)
    cols = Em + Rm + list(P)
    index = {m: j for j, m in enumerate(cols)}
    T = np.zeros((len(rows), len(cols)), dtype=np.int64)
    for r, (eq, mult) in enumerate(rows):
        for (mono, _), c in zip(TERMS[eq], coeffs[eq]):
            T[r, index[mul(mono, mult)]] = c
    _, piv = rref_mod(T)
    ps = set(piv)
    assert all(len(Em) + j in ps for j in range(len(Rm)))
    return [m for j, m in enumerate(Em) if j in ps], Rm


def emit():
    """The lines of src/solvers/f9l1l2_template.inc after the common header."""
    with open(JSON_PATH) as f:
        t = json.load(f)
    rows = [(eq, tuple(m)) for eq, m in t["rows"]]
    P = [tuple(m) for m in t["P"]]
    Em, Rm = column_layout(rows, P, [tuple(m) for m in t["R"]])
    cols = Em + Rm + P
    index = {m: j for j, m in enumerate(cols)}
    offsets = np.cumsum([0] + [len(x) for x in TERMS]).tolist()
    scatter = []
    for r, (eq, mult) in enumerate(rows):
        for k, (mono, _) in enumerate(TERMS[eq]):
            j = index.get(mul(mono, mult))
            if j is not None:  # columns of dependent E monomials are dropped
                scatter.append((r, j, offsets[eq] + k))
    flat = [c for tt in TERMS for _, c in tt]
    repl, reduced = sp.cse(flat, symbols=sp.numbered_symbols("t"))
    act_target = []
    for m in P:
        x = mul(ACT, m)
        act_target.append(P.index(x) + len(Rm) if x in P else Rm.index(x))
    unit = [tuple(1 if i == v else 0 for i in range(NV)) for v in range(NV)]

    def mono_str(m):
        names = ["a", "b", "l1", "l2"]
        s = "*".join(f"{n}^{e}" if e > 1 else n for n, e in zip(names, m) if e)
        return s or "1"

    L = []
    L.append("// Elimination template of the f9l1l2 solver (see the script for the derivation).")
    L.append("// Unknowns x = (a, b, l1, l2) = (F13, F23, λ1, λ2) with F33 = 1, radmatch convention.")
    L.append(f"// Template {len(rows)} x {len(cols)}: columns [E {len(Em)} | R {len(Rm)} | P {len(P)}],"
             f" action λ1, 24 solutions.")
    L.append("#pragma once")
    L.append("")
    L.append("namespace radmatch::f9l1l2_detail {")
    L.append("")
    L.append(f"constexpr int kNumCoeffs = {len(flat)};")
    L.append(f"constexpr int kRows = {len(rows)};")
    L.append(f"constexpr int kColsE = {len(Em)};")
    L.append(f"constexpr int kColsR = {len(Rm)};")
    L.append(f"constexpr int kColsP = {len(P)};")
    L.append(f"constexpr int kCols = {len(cols)};")
    L.append(f"constexpr int kScatterSize = {len(scatter)};")
    L.append(f"constexpr int kEquationOffset[5] = {{{', '.join(map(str, offsets))}}};")
    L.append("")
    L.append("// Exponents of (a, b, l1, l2) of each coefficient, equation by equation.")
    L.append("constexpr unsigned char kTermExponents[kNumCoeffs][4] = {")
    L.append("    " + ", ".join("{%d, %d, %d, %d}" % m for tt in TERMS for m, _ in tt) + "};")
    L.append("")
    L.append("// Template entries: row, column, coefficient index.")
    L.append("struct ScatterEntry { short row, col, coeff; };")
    L.append("constexpr ScatterEntry kScatter[kScatterSize] = {")
    for i in range(0, len(scatter), 8):
        L.append("    " + " ".join("{%d, %d, %d}," % s for s in scatter[i:i + 8]))
    L.append("};")
    L.append("")
    L.append("// P monomials: " + ", ".join(mono_str(m) for m in P))
    L.append("// λ1·P[j] is R[kActionTarget[j]] if < kColsR, else P[kActionTarget[j] - kColsR].")
    L.append("constexpr short kActionTarget[kColsP] = {" + ", ".join(map(str, act_target)) + "};")
    L.append(f"constexpr int kPOne = {P.index((0, 0, 0, 0))};")
    L.append("constexpr int kPVar[4] = {" + ", ".join(str(P.index(u)) for u in unit) + "};")
    L.append("")
    L.append("// Coefficients of e0..e3 from the 9x7 matrix R of eq. 16 (row-major).")
    L.append("inline void equation_coefficients(const double* R, double* c) {")
    for s_, e in repl:
        L.append(f"  const double {s_} = {cpp_expr(e)};")
    for i, e in enumerate(reduced):
        L.append(f"  c[{i}] = {cpp_expr(e)};")
    L.append("}")
    L.append("")
    L.append("}  // namespace radmatch::f9l1l2_detail")
    print(f"{INC_PATH}: {len(rows)} x {len(cols)}, {len(scatter)} entries")
    return L


def main():
    ap = generator_common.add_mode_arguments(argparse.ArgumentParser())
    ap.add_argument("--search", action="store_true",
                    help="search the template anew (minutes) and write scripts/f9l1l2_template.json")
    args = ap.parse_args()
    if args.search:
        search()
    text = generator_common.render(__file__, emit())
    generator_common.finish(args, __file__, {INC_PATH: text})


if __name__ == "__main__":
    main()
