"""Every minimal solver of the registry, exposed by name, recovers a noise-free synthetic truth."""

import numpy as np
import pytest

import radmatch

SAMPLED_GRID = (0.0, -0.15, -0.30)


def rotation(rng, degrees):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    a = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k


def skew(t):
    return np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])


def unit(m):
    return m / np.linalg.norm(m)


def scene(rng, n, planar, focal=1.0):
    """Camera 1 at the origin, X2 = R X1 + t; points seen as focal·(X/Z) (normalised, undistorted)."""
    R, t = rotation(rng, 15), rng.normal(size=3) * 0.3
    if planar:
        normal, depth = unit(np.array([0.1, -0.2, 1.0])), 5.0
        xy = rng.uniform(-2, 2, size=(n, 2))
        X = np.column_stack([xy, (depth - xy @ normal[:2]) / normal[2]])
        truth = unit(R + np.outer(t, normal) / depth)
    else:
        X = np.column_stack([rng.uniform(-2, 2, size=(n, 2)), rng.uniform(4, 7, size=n)])
        truth = unit(skew(t) @ R)
    X2 = X @ R.T + t
    return focal * X[:, :2] / X[:, 2:], focal * X2[:, :2] / X2[:, 2:], truth


def lambdas(solver):
    grid = solver["sampled_lambda"]
    return {"none": (0.0, 0.0), "shared": (-0.15, -0.15) if grid else (-0.2, -0.2),
            "separate": (-0.15, -0.30) if grid else (-0.25, -0.1)}[solver["distortion"]]


def matrix_error(m, truth):
    m = unit(np.asarray(m))
    return min(np.linalg.norm(m - truth), np.linalg.norm(m + truth))


def test_every_registered_solver_is_a_function():
    names = [s["name"] for s in radmatch.solvers()]
    assert {"f7", "f8", "f9l", "f9l1l2", "f10l1l2", "h4", "h5l", "h5l1l2", "h6l1l2", "f7l_sampled"} <= set(names)
    for model, distortion in [(m, d) for m in "FH" for d in ("none", "shared", "separate")]:
        assert sum(s["default"] for s in radmatch.solvers() if (s["model"], s["distortion"]) == (model, distortion)) == 1
    assert all(callable(getattr(radmatch, n)) for n in names)


@pytest.mark.parametrize("solver", radmatch.solvers(), ids=lambda s: s["name"])
def test_solver_recovers_the_truth(solver):
    rng = np.random.default_rng(5)
    l1, l2 = lambdas(solver)
    u1, u2, truth = scene(rng, solver["sample_size"], planar=solver["model"] == "H")
    x1, x2 = radmatch.distort_points(u1, l1), radmatch.distort_points(u2, l2)
    solutions = getattr(radmatch, solver["name"])(x1, x2)
    assert solutions
    best = min(solutions, key=lambda s: matrix_error(s if solver["distortion"] == "none" else s[0], truth))
    if solver["distortion"] == "none":
        assert np.asarray(best).shape == (3, 3)
        assert matrix_error(best, truth) < 1e-6
    elif solver["distortion"] == "shared":
        m, lam = best
        assert matrix_error(m, truth) < 1e-6 and abs(lam - l1) < 1e-6
    else:
        m, lam1, lam2 = best
        assert matrix_error(m, truth) < 1e-6 and abs(lam1 - l1) < 1e-6 and abs(lam2 - l2) < 1e-6


def test_solver_refuses_a_short_sample():
    with pytest.raises(ValueError, match="f9l: needs at least 9 correspondences"):
        radmatch.f9l(np.zeros((5, 2)), np.zeros((5, 2)))


def test_e5_recovers_the_essential_matrix():
    rng = np.random.default_rng(8)
    x1, x2, truth = scene(rng, 5, planar=False, focal=1.4)
    solutions = radmatch.e5(x1, x2, 1.4, 1.4)
    assert min(matrix_error(e, truth) for e in solutions) < 1e-8


def test_e6l_recovers_e_and_lambda_on_most_samples():
    # e6l is not yet reliable (README: about a quarter of noise-free samples lose the truth).
    rng = np.random.default_rng(11)
    recovered = 0
    for _ in range(12):
        u1, u2, truth = scene(rng, 6, planar=False, focal=1.2)
        # Distorted in normalised units: the camera sees focal·X/Z, the lens bends it by λ = −0.2.
        x1, x2 = radmatch.distort_points(u1, -0.2), radmatch.distort_points(u2, -0.2)
        found = radmatch.e6l(x1, x2, 1.2, 1.2)
        recovered += any(matrix_error(e, truth) < 1e-6 and abs(lam + 0.2) < 1e-6 for e, lam in found)
    assert recovered >= 6
