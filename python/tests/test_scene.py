"""raio.Scene: a scene file loaded once and rendered from memory gives the very arrays a render
of the file gives (at the rest pose and re-posed at other times), keeps working once the file is
gone (it is not read again), and a raio.Mesh renders as a scene too; bad scene arguments and
sizes are refused naming the argument."""

import shutil
import warnings

import numpy as np
import pytest

import raio
from conftest import REPO, SHARED, need

TOML = REPO / "scenes" / "default.toml"
ANIMATED = SHARED / "scenes" / "khronos" / "BoxAnimated" / "glTF-Binary" / "BoxAnimated.glb"


@pytest.fixture
def animated(tmp_path):
    need(ANIMATED.exists(), f"{ANIMATED} is missing")
    copy = tmp_path / "BoxAnimated.glb"
    shutil.copy(ANIMATED, copy)
    return copy


def test_a_loaded_toml_scene_renders_what_its_file_renders():
    scene = raio.Scene(TOML)
    for integrator in ("whitted", "path"):
        from_file = raio.render(TOML, 96, 54, 2, integrator=integrator)
        from_memory = raio.render(scene, 96, 54, 2, integrator=integrator)
        np.testing.assert_array_equal(from_memory, from_file)
    np.testing.assert_array_equal(raio.raster(scene, 96, 54, 1), raio.raster(TOML, 96, 54, 1))
    assert raio.compare(scene, 64, 36, 1)["coverage_agreement"] > 0.99


def test_a_loaded_gltf_file_is_posed_again_without_reading_it(animated):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = raio.Scene(animated)
        expected = {t: raio.render(animated, 64, 64, 1, time=t) for t in (None, 0.5, 1.5)}
    animated.unlink()
    for t in (0.5, None, 1.5, 0.5):
        np.testing.assert_array_equal(raio.render(scene, 64, 64, 1, time=t), expected[t])
    # The times give different pictures, so the test can tell a pose from another.
    assert np.abs(expected[0.5] - expected[1.5]).max() > 0.1
    # The file is gone: rendering its path now fails, naming it.
    with pytest.raises(FileNotFoundError, match="BoxAnimated.glb"):
        raio.render(animated, 64, 64, 1)


def test_a_scene_tells_what_it_holds():
    scene = raio.Scene(TOML)
    assert scene.path == TOML
    assert scene.triangle_count > 0 and scene.light_count >= 1
    lo, hi = scene.bounds
    assert all(a < b for a, b in zip(lo, hi))
    assert "raio.Scene(" in repr(scene) and "triangles" in repr(scene)
    assert isinstance(scene.cameras, list)


def test_a_mesh_renders_as_a_scene_lit_by_the_default_light():
    # An octahedron: its depth layer covers the pixels its own rays hit.
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    mesh = raio.Mesh(v, f)
    image, layers = raio.render(mesh, 64, 64, 1, aov=True)
    hit = np.isfinite(layers["depth"])
    assert 0.1 < hit.mean() < 0.9
    seen = image[hit].max(axis=1)
    # The faces the key light reaches, and the others by the ambient term alone.
    assert (seen > 0.09).mean() > 0.25 and seen.min() > 0.02
    background = image[~hit]
    assert (background == background[0]).all() and (seen > background.max()).all()


def test_bad_scene_arguments_are_refused_naming_them(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.glb"):
        raio.Scene(tmp_path / "nothing.glb")
    broken = tmp_path / "broken.gltf"
    broken.write_text("{ not json")
    with pytest.raises(ValueError, match="broken.gltf"):
        raio.Scene(broken)
    with pytest.raises(ValueError, match="unknown scene format"):
        raio.Scene(REPO / "README.md")
    with pytest.raises(TypeError, match="^scene: expected a file path, a raio.Scene or a raio.Mesh, got int"):
        raio.render(42, 32, 18, 1)
    with pytest.raises(ValueError, match="^time: "):
        raio.Scene(TOML, time=float("inf"))


@pytest.mark.parametrize("name, args", [("width", (-5, 18, 1)), ("height", (32, -1, 1)), ("spp", (32, 18, -3)),
                                        ("width", (2**40, 18, 1))])
def test_sizes_no_unsigned_number_holds_are_value_errors_naming_them(name, args):
    with pytest.raises(ValueError, match=f"^{name}: .* is out of range"):
        raio.render(TOML, *args)


def test_one_animation_plays_alone_when_named():
    fox = SHARED / "gltf-corpus" / "anim-materials" / "Fox" / "Fox.glb"
    need(fox.exists(), f"{fox} is missing")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walk = raio.render(fox, 48, 36, 1, time=0.5, animation="Walk")
        together = raio.render(fox, 48, 36, 1, time=0.5)
        scene = raio.Scene(fox, animation="Walk")
        np.testing.assert_array_equal(raio.render(scene, 48, 36, 1, time=0.5), walk)
        np.testing.assert_array_equal(raio.render(scene, 48, 36, 1, time=0.5, animation=1), walk)
    assert np.abs(walk - together).max() > 0.05
    with pytest.raises(ValueError, match="no animation 'Trot'.*1 'Walk'"):
        raio.render(fox, 48, 36, 1, time=0.5, animation="Trot")


def write_variants_file(folder):
    """A two-triangle glTF file whose left triangle has the variant 'Red' (white by default)."""
    import json
    import struct

    def triangle(x0):
        return struct.pack("<9f", x0, -0.5, 0, x0 + 1, -0.5, 0, x0 + 0.5, 0.5, 0)

    (folder / "two.bin").write_bytes(triangle(-1.2) + triangle(0.2))
    material = lambda name, rgb: {"name": name, "pbrMetallicRoughness": {
        "baseColorFactor": [*rgb, 1], "metallicFactor": 0}}
    accessor = lambda view, x0: {"bufferView": view, "componentType": 5126, "count": 3,
                                 "type": "VEC3", "min": [x0, -0.5, 0], "max": [x0 + 1, 0.5, 0]}
    document = {
        "asset": {"version": "2.0"}, "scene": 0,
        "extensionsUsed": ["KHR_materials_variants"],
        "extensions": {"KHR_materials_variants": {"variants": [{"name": "Red"}]}},
        "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
        "materials": [material("white", [1, 1, 1]), material("red", [1, 0, 0])],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0}, "material": 0, "extensions": {
                "KHR_materials_variants": {"mappings": [{"material": 1, "variants": [0]}]}}}]},
            {"primitives": [{"attributes": {"POSITION": 1}, "material": 0}]}],
        "buffers": [{"uri": "two.bin", "byteLength": 72}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
        "accessors": [accessor(0, -1.2), accessor(1, 0.2)],
    }
    path = folder / "variants.gltf"
    path.write_text(json.dumps(document))
    return path


def test_a_material_variant_is_shown_when_named(tmp_path):
    path = write_variants_file(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = raio.render(path, 60, 30, 1)
        red = raio.render(path, 60, 30, 1, variant="Red")
        scene = raio.Scene(path, variant="Red")
        np.testing.assert_array_equal(raio.render(scene, 60, 30, 1), red)
        np.testing.assert_array_equal(raio.render(raio.Scene(path), 60, 30, 1, variant=0), red)
    changed = np.any(plain != red, axis=-1)
    assert changed.sum() > 20
    # Only the left triangle changes, and it loses its green.
    assert not changed[:, 30:].any()
    assert (red[changed][:, 1] < 0.05 * plain[changed][:, 1]).all()
    with pytest.raises(ValueError, match="no material variant 'Blue'.*0 'Red'"):
        raio.render(path, 60, 30, 1, variant="Blue")
