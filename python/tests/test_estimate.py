"""radmatch.estimate against `radmatch estimate` on the same correspondences and seed."""

import threading
import time

import numpy as np
import pytest

import radmatch
from conftest import size_arg

OPTIONS = [
    ({}, []),
    ({"model": "FH", "seed": 7}, ["--model", "FH", "--seed", "7"]),
    ({"model": "H", "distortion": "separate", "threshold": 4.0}, ["--model", "H", "--distortion", "separate", "--threshold", "4"]),
    ({"model": "E", "focal1": 712.1240859555616, "focal2": 768.2038600471936, "seed": 3},
     ["--model", "E", "--focal1", "712.1240859555616", "--focal2", "768.2038600471936", "--seed", "3"]),
]


@pytest.mark.parametrize("kwargs,flags", OPTIONS)
def test_estimate_matches_the_cli(synthetic_general, cli_json, kwargs, flags):
    d = synthetic_general
    mine = radmatch.estimate(d["x1"], d["x2"], d["sizes"][0], d["sizes"][1], **kwargs)
    theirs = cli_json("estimate", d["file"], "--size1", size_arg(d["sizes"][0]), "--size2", size_arg(d["sizes"][1]), *flags)
    assert mine["models"].keys() == theirs["models"].keys() and mine["models"]
    for kind, m in mine["models"].items():
        t = theirs["models"][kind]
        np.testing.assert_allclose(m["matrix"], t["matrix"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(m["lambda"], t["lambda"], rtol=0, atol=1e-12)
        assert m["inlier_indices"] == t["inlier_indices"]
        assert m["solver"] == t["solver"]
    for key in ("selected_model", "seed_score", "distortion", "sampling", "matches"):
        assert mine.get(key) == theirs.get(key), key
    # The same fields as the JSON report, but for the file's own facts.
    assert set(theirs) - set(mine) == {"matches_file", "dropped_lines"}
    assert set(mine) - set(theirs) == {"dropped_rows"}


def test_estimate_finds_the_true_distortion(synthetic_general):
    d = synthetic_general
    r = radmatch.estimate(d["x1"], d["x2"], *d["sizes"], model="F")
    f = r["models"]["F"]
    assert abs(f["lambda"][0] - d["truth"]["lambda"][0]) < 0.02
    truth_f = np.array(d["truth"]["F"])
    est = np.array(f["matrix"])
    assert min(np.linalg.norm(est - truth_f), np.linalg.norm(est + truth_f)) < 0.05


def test_points_far_outside_are_dropped_with_a_warning(synthetic_general):
    d = synthetic_general
    x1 = d["x1"].copy()
    x1[3] = (-50.0, 10.0)
    with pytest.warns(UserWarning, match="1 correspondence with a point more than 2 px outside its image dropped"):
        r = radmatch.estimate(x1, d["x2"], *d["sizes"])
    assert r["dropped_rows"] == [3]
    assert len(r["matches"]) == len(x1) - 1
    with pytest.raises(radmatch.InputError, match=r"correspondences:3: point \(-50, 10\) is outside image 1 \(1024x768\)"):
        radmatch.estimate(x1, d["x2"], *d["sizes"], strict=True)


def test_errors_carry_the_cli_messages(synthetic_general, cli, tmp_path):
    d = synthetic_general
    sizes = ("--size1", size_arg(d["sizes"][0]), "--size2", size_arg(d["sizes"][1]))
    # An option the library refuses: the CLI names its flag, Python its keyword.
    r = cli("estimate", d["file"], *sizes, "--solver", "nope", check=False)
    assert r.returncode == 2
    with pytest.raises(radmatch.InputError) as e:
        radmatch.estimate(d["x1"], d["x2"], *d["sizes"], solver="nope")
    assert r.stderr.strip() == "radmatch: --" + str(e.value)
    assert isinstance(e.value, ValueError)
    # Too few correspondences: the same sentence, naming the file or the arrays.
    few = tmp_path / "few.txt"
    few.write_text("\n".join(" ".join(map(str, np.r_[a, b])) for a, b in zip(d["x1"][:5], d["x2"][:5])) + "\n")
    r = cli("estimate", few, *sizes, check=False)
    with pytest.raises(radmatch.InputError) as e:
        radmatch.estimate(d["x1"][:5], d["x2"][:5], *d["sizes"])
    need = ("5 correspondences, fewer than the 10 that F with solver f7l_sampled needs "
            "(a model needs more inliers than the 9 points that determine it)")
    assert str(e.value) == "x1, x2: " + need
    assert r.stderr.strip() == f"radmatch: {few}: " + need
    with pytest.raises(radmatch.InputError, match="model: E needs the focal lengths"):
        radmatch.estimate(d["x1"], d["x2"], *d["sizes"], model="E")
    with pytest.raises(ValueError, match=r"x1: expected an N×2 array of points, got shape \(400, 3\)"):
        radmatch.estimate(np.zeros((400, 3)), d["x2"], *d["sizes"])
    with pytest.raises(TypeError, match="estimate\\(\\) got an unexpected keyword argument 'treshold'"):
        radmatch.estimate(d["x1"], d["x2"], *d["sizes"], treshold=2)
    with pytest.raises(TypeError, match="seed: expected int, got float"):
        radmatch.estimate(d["x1"], d["x2"], *d["sizes"], seed=1.5)


def test_the_gil_is_released_while_estimating(synthetic_general):
    d = synthetic_general
    span = {}

    def work():
        span["start"] = time.perf_counter()
        radmatch.estimate(d["x1"], d["x2"], *d["sizes"], model="F", solver="f9l1l2", distortion="separate")
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    t.start()
    last, longest_pause = time.perf_counter(), 0.0
    while t.is_alive():
        now = time.perf_counter()
        longest_pause, last = max(longest_pause, now - last), now
    t.join()
    busy = span["end"] - span["start"]
    assert busy > 0.05
    # Held through the C++ work, the GIL would stop this thread for the whole estimate.
    assert longest_pause < 0.5 * busy
