"""radmatch.pair on the bundled example photos, against `radmatch pair`."""

import json

import numpy as np
import pytest

import radmatch
from conftest import ROOT

FOLDER = ROOT / "examples" / "rendered-general"


@pytest.fixture(scope="module")
def reports(cli_json):
    paths = (FOLDER / "image1.jpg", FOLDER / "image2.jpg")
    return radmatch.pair(*map(str, paths), seed=2), cli_json("pair", *paths, "--seed", "2")


def test_pair_matches_the_cli(reports):
    mine, theirs = reports
    assert mine["matcher"] == theirs["matcher"] and mine["putative_matches"] == theirs["putative_matches"]
    assert mine["models"].keys() == theirs["models"].keys()
    for kind, m in mine["models"].items():
        np.testing.assert_allclose(m["matrix"], theirs["models"][kind]["matrix"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(m["lambda"], theirs["models"][kind]["lambda"], rtol=0, atol=1e-12)
    assert set(mine) == set(theirs)


def test_pair_finds_the_true_distortion(reports):
    mine, _ = reports
    truth = json.loads((FOLDER / "truth.json").read_text())
    model = mine["models"][mine["selected_model"]]
    assert abs(model["lambda"][0] - truth["images"][0]["lambda"]) < 0.03


def test_pair_errors(tmp_path, cli):
    missing = tmp_path / "missing.jpg"
    r = cli("pair", missing, FOLDER / "image2.jpg", check=False)
    assert r.returncode == 2
    with pytest.raises(radmatch.InputError) as e:
        radmatch.pair(str(missing), str(FOLDER / "image2.jpg"))
    assert r.stderr.strip() == f"radmatch: {e.value}"
    with pytest.raises(radmatch.InputError, match="matcher: expected one of ncc, sift, auto, got 'orb'"):
        radmatch.pair(str(FOLDER / "image1.jpg"), str(FOLDER / "image2.jpg"), matcher="orb")


def test_pair_guided_rematching_after_sift_unless_turned_off():
    a, b = str(FOLDER / "image1.jpg"), str(FOLDER / "image2.jpg")
    guided = radmatch.pair(a, b, seed=2, matcher="sift")  # on by default, as in `radmatch pair`
    assert guided["guided"]["matches"] > 0
    assert "guided" not in radmatch.pair(a, b, seed=2, matcher="sift", guided=False)
