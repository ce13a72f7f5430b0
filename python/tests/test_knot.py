"""The shared 1M-triangle knot with the peers' own rays (primary and incoherent): raio.Mesh
hits exactly as many rays as the command line's `raio bench rays` on the same files, and its
answers agree with raio's f64 brute-force reference ray by ray."""

import json
import subprocess

import numpy as np
import pytest

import raio
from conftest import read_glb_mesh, read_rays, report


@pytest.fixture(scope="module")
def knot(knot_files):
    vertices, faces = read_glb_mesh(knot_files["glb"])
    return raio.Mesh(vertices, faces), vertices, faces


@pytest.mark.parametrize("rays", ["primary", "incoherent"])
def test_hits_equal_the_command_line_on_the_same_rays(knot, knot_files, raio_binary, rays):
    mesh = knot[0]
    origins, directions = read_rays(knot_files[rays])
    t, face, _ = mesh.intersect(origins, directions)
    out = subprocess.run(
        [raio_binary, "bench", "rays", "--mesh", knot_files["glb"], "--rays", knot_files[rays],
         "--reps", "1", "--json"],
        check=True, capture_output=True, text=True,
    )
    cli = json.loads(out.stdout)
    hits = int((face >= 0).sum())
    report(f"knot {rays}: raio.Mesh {hits} hits of {len(face)}, raio bench rays {cli['hits']}")
    assert hits == cli["hits"]
    assert np.isfinite(t[face >= 0]).all() and np.isinf(t[face < 0]).all()
    # The peers' figures: 40.6 % of the primary rays, 49.3 % of the incoherent ones hit.
    expected = {"primary": 0.406, "incoherent": 0.493}[rays]
    assert abs(hits / len(face) - expected) < 0.001


@pytest.mark.parametrize("rays", ["primary", "incoherent"])
def test_answers_agree_with_the_f64_reference(knot, knot_files, rays):
    """Tolerance: the same hit or miss and the same face for every ray whose reference hit is
    more than 1e-5 (barycentric) from an edge; |Δt|/t at most 1e-5 over all hits, p99 below
    5e-7."""
    mesh, _, _ = knot
    origins, directions = read_rays(knot_files[rays])
    pick = np.arange(0, len(origins), 97)
    o, d = origins[pick], directions[pick]
    t, face, _ = mesh.intersect(o, d)
    t_ref, face_ref, bary_ref = mesh.intersect_reference(o, d)
    near_edge = (face_ref >= 0) & (bary_ref.min(axis=1) <= 1e-5)
    clear = ~near_edge
    np.testing.assert_array_equal(face[clear], face_ref[clear])
    both = (face >= 0) & (face_ref >= 0)
    rel = np.abs(t[both].astype(np.float64) - t_ref[both]) / t_ref[both]
    report(
        f"knot {rays}, {len(pick)} rays against the f64 reference: {int((face != face_ref).sum())} "
        f"faces differ ({int(near_edge.sum())} rays within 1e-5 of an edge), |Δt|/t max {rel.max():.1e}, "
        f"p99 {np.quantile(rel, 0.99):.1e}"
    )
    assert both.sum() > len(pick) // 3
    assert rel.max() <= 1e-5 and np.quantile(rel, 0.99) < 5e-7
