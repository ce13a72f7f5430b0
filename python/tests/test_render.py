"""raio.render, raio.raster and raio.compare against the command line on the same scene and
options: the images are the CLI's PNG bytes (to one 8-bit step where float32 sRGB rounding
lands on the other side), the metrics and the FLIP heat map are `raio compare --json`'s, and bad
options fail with the CLI's messages."""

import json
import subprocess

import numpy as np
import pytest

import raio
from conftest import REPO

matplotlib = pytest.importorskip("matplotlib")
from matplotlib import image as mpimg  # noqa: E402

SCENE = REPO / "scenes" / "default.toml"


def srgb8(linear):
    """Linear RGB to 8-bit sRGB as raio writes PNGs."""
    c = np.clip(np.nan_to_num(linear.astype(np.float32)), 0, 1)
    s = np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, np.float32(1 / 2.4)) - 0.055)
    return (s * 255 + 0.5).astype(np.uint8)


def read_png8(path):
    return np.round(mpimg.imread(path)[..., :3] * 255).astype(np.uint8)


def run_cli(raio_binary, *args):
    return subprocess.run([raio_binary, *map(str, args)], capture_output=True, text=True)


@pytest.mark.parametrize(
    "command, kwargs, flags",
    [
        ("render", {}, []),
        ("render", {"integrator": "path", "max_depth": 3}, ["--integrator", "path", "--max-depth", "3"]),
        ("render", {"spp": 4, "seed": 7, "filter": "box"}, ["--spp", "4", "--seed", "7", "--filter", "box"]),
        ("raster", {"method": "scanline"}, ["--method", "scanline"]),
    ],
)
def test_images_equal_the_command_line(raio_binary, tmp_path, command, kwargs, flags):
    kwargs = {"spp": 1, **kwargs}
    image = getattr(raio, command)(SCENE, 160, 90, **kwargs)
    assert image.shape == (90, 160, 3) and image.dtype == np.float32
    out = tmp_path / "cli.png"
    spp = [] if "--spp" in flags else ["--spp", "1"]
    done = run_cli(raio_binary, command, SCENE, "--width", 160, "--height", 90, *spp, *flags, "-o", out, "--quiet")
    assert done.returncode == 0, done.stderr
    cli = read_png8(out)
    diff = np.abs(srgb8(image).astype(int) - cli.astype(int))
    assert diff.max() <= 1 and (diff > 0).mean() < 0.002, (diff.max(), (diff > 0).mean())
    assert image.mean() > 0.05, "the scene is lit"


def test_aovs_are_depth_and_unit_normals():
    image, layers = raio.render(SCENE, 80, 45, 1, aov=True)
    depth, normal = layers["depth"], layers["normal"]
    assert depth.shape == (45, 80) and normal.shape == (45, 80, 3)
    hit = np.isfinite(depth)
    assert 0.2 < hit.mean() < 1.0
    np.testing.assert_allclose(np.linalg.norm(normal[hit], axis=1), 1.0, atol=1e-5)
    assert (normal[~hit] == 0).all()


def test_compare_equals_raio_compare_json(raio_binary, tmp_path):
    result = raio.compare(SCENE, 160, 90, 1)
    done = run_cli(raio_binary, "compare", SCENE, "--width", 160, "--height", 90, "--spp", 1,
                   "--out-dir", tmp_path, "--json", "--quiet")
    assert done.returncode == 0, done.stderr
    cli = json.loads(done.stdout)
    timings = {"trace_seconds", "raster_seconds"}
    for key in cli.keys() - timings:
        assert result[key] == cli[key], key
    assert result["coverage_agreement"] > 0.99
    np.testing.assert_array_equal(result["heat_map"], read_png8(tmp_path / "diff.png"))
    for name in ("trace", "raster"):
        diff = np.abs(srgb8(result[name]).astype(int) - read_png8(tmp_path / f"{name}.png").astype(int))
        assert diff.max() <= 1


@pytest.mark.parametrize(
    "kwargs, flags, error",
    [
        ({"spp": 0}, ["--spp", "0"], ValueError),
        ({"light_samples": 0}, ["--light-samples", "0"], ValueError),
        ({"adaptive": 5.0}, ["--adaptive", "5"], ValueError),
        ({"camera": "nope"}, ["--camera", "nope"], ValueError),
        ({"crop": (0.5, 0.4, 0, 1)}, ["--crop", "0.5,0.4,0,1"], ValueError),
    ],
)
def test_bad_options_fail_with_the_command_lines_message(raio_binary, tmp_path, kwargs, flags, error):
    with pytest.raises(error) as raised:
        raio.render(SCENE, 32, 18, **{"spp": 1, **kwargs})
    spp = [] if "--spp" in flags else ["--spp", "1"]
    done = run_cli(raio_binary, "render", SCENE, "--width", 32, "--height", 18, *spp, *flags,
                   "-o", tmp_path / "x.png", "--quiet")
    assert done.returncode != 0
    assert str(raised.value) in done.stderr, (str(raised.value), done.stderr)


def test_options_the_cli_does_not_have_are_refused():
    with pytest.raises(ValueError, match="unknown option.*max_dept"):
        raio.render(SCENE, 32, 18, 1, max_dept=3)
    with pytest.raises(ValueError, match="^integrator: 'photon' is not one of whitted, path"):
        raio.render(SCENE, 32, 18, 1, integrator="photon")
    with pytest.raises(ValueError, match="^max_depth: expected"):
        raio.render(SCENE, 32, 18, 1, max_depth=-2)
    with pytest.raises(ValueError, match="^method:"):
        raio.raster(SCENE, 32, 18, 1, method="painter")
    with pytest.raises(ValueError, match="^sphere_error:"):
        raio.compare(SCENE, 32, 18, 1, sphere_error=0)
    with pytest.raises(ValueError, match="^time: NaN: expected a finite number"):
        raio.render(SCENE, 32, 18, 1, time=float("nan"))
    with pytest.raises(FileNotFoundError, match="missing.glb"):
        raio.render(REPO / "missing.glb", 32, 18, 1)
