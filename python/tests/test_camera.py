"""The division model on points and images, and undistort against `radmatch undistort`."""

import re

import numpy as np
import pytest

import radmatch


def test_points_both_ways_normalised():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, size=(200, 2))
    p = radmatch.undistort_points(x, -0.3)
    r2 = (x**2).sum(axis=1, keepdims=True)
    np.testing.assert_allclose(p, x / (1 - 0.3 * r2), rtol=0, atol=1e-15)
    np.testing.assert_allclose(radmatch.distort_points(p, -0.3), x, rtol=0, atol=1e-12)


def test_points_both_ways_in_pixels():
    rng = np.random.default_rng(2)
    size, center = (640, 480), (300.0, 250.0)
    x = rng.uniform(0, 480, size=(100, 2))
    p = radmatch.undistort_points(x, -0.2, size=size, center=center)
    s = max(size) / 2
    xn = (x - center) / s
    expected = center + s * xn / (1 - 0.2 * (xn**2).sum(axis=1, keepdims=True))
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(radmatch.distort_points(p, -0.2, size=size, center=center), x, rtol=0, atol=1e-9)


def test_points_outside_the_domain_are_nan():
    # λ > 0: undistort folds back beyond r = 1/√λ, distort has no root beyond r_p = 1/(2√λ).
    out = radmatch.undistort_points([[0.1, 0.0], [1.5, 0.0]], 1.0)
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()
    out = radmatch.distort_points([[0.1, 0.0], [0.6, 0.0]], 1.0)
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()


@pytest.fixture(scope="module")
def rendered_png(cli, tmp_path_factory):
    folder = tmp_path_factory.mktemp("synth")
    cli("synth", "--scene", "plane", "--render", "--size1", "320x240", "--size2", "320x240", "--supersample", "1",
        "--lambda1", "-0.3", "--lambda2", "-0.3", "--out", folder)
    return folder / "image1.png"


@pytest.mark.parametrize("fit,interp", [("same", "linear"), ("full", "cubic"), ("crop", "lanczos")])
def test_undistort_matches_the_cli(cli, rendered_png, tmp_path, fit, interp):
    cli("undistort", rendered_png, "--out", tmp_path, "--lambda", "-0.3", "--fit", fit, "--interp", interp)
    theirs = radmatch.read_image(tmp_path / rendered_png.name)
    image = radmatch.read_image(rendered_png)
    mine = radmatch.undistort(image, -0.3, fit=fit, interp=interp)
    assert mine.dtype == theirs.dtype and mine.shape == theirs.shape
    assert np.array_equal(mine, theirs)
    if fit == "full":
        assert mine.shape[0] > image.shape[0] and mine.shape[1] > image.shape[1]


def test_distort_undoes_undistort():
    rng = np.random.default_rng(3)
    image = (rng.uniform(0, 1, size=(60, 80)) ** 4 * 65535).astype(np.uint16)
    image = np.ascontiguousarray(np.kron(image, np.ones((4, 4), np.uint16)))  # smooth enough to resample
    # fit "same" keeps the size, so both warps share the centre and the scale s = max(W, H)/2.
    back = radmatch.distort(radmatch.undistort(image, -0.2), -0.2)
    assert back.shape == image.shape
    inner = (slice(40, -40), slice(40, -40))
    assert np.median(np.abs(back[inner].astype(float) - image[inner])) < 0.02 * 65535


def test_image_errors(cli, rendered_png, tmp_path):
    image = radmatch.read_image(rendered_png)
    with pytest.raises(radmatch.InputError, match="fit: expected one of crop, full, same, got 'wide'"):
        radmatch.undistort(image, -0.3, fit="wide")
    with pytest.raises(ValueError, match="image: expected an image of uint8, uint16 or float32 pixels, got float64"):
        radmatch.undistort(image.astype(np.float64), -0.3)
    # A fit that cannot exist: the CLI names its flag, Python its keyword.
    r = cli("undistort", rendered_png, "--out", tmp_path, "--lambda", "2", "--fit", "full", check=False)
    with pytest.raises(radmatch.InputError) as e:
        radmatch.undistort(image, 2.0, fit="full")
    assert "fit='full'" in str(e.value)
    assert f"{rendered_png}: " + re.sub(r"fit='(\w+)'", r"--fit \1", str(e.value)) in r.stderr
    with pytest.raises(radmatch.InputError, match="nothing.png: no such file"):
        radmatch.read_image(tmp_path / "nothing.png")


def write_bmp(path, bgr):
    """A 24-bit BMP (rows bottom-up, each padded to 4 bytes)."""
    h, w, _ = bgr.shape
    row = w * 3 + (-w * 3) % 4
    pixels = np.zeros((h, row), np.uint8)
    pixels[:, : w * 3] = bgr[::-1].reshape(h, w * 3)
    header = b"BM" + (54 + pixels.size).to_bytes(4, "little") + bytes(4) + (54).to_bytes(4, "little")
    info = (40).to_bytes(4, "little") + w.to_bytes(4, "little") + h.to_bytes(4, "little") + (1).to_bytes(2, "little")
    info += (24).to_bytes(2, "little") + bytes(24)
    path.write_bytes(header + info + pixels.tobytes())


def test_formats_beyond_jpeg_and_png_load_through_the_codec_module(tmp_path):
    # BMP is decoded by libradmatch_opencv_codecs.so, installed beside the extension.
    rng = np.random.default_rng(4)
    bgr = rng.integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    write_bmp(tmp_path / "small.bmp", bgr)
    assert np.array_equal(radmatch.read_image(tmp_path / "small.bmp"), bgr)
