"""Shared fixtures of the Python tests: the peers' benchmark knot and its ray files (generated
with ../shared/peers/gen_mesh.py and dump_rays.py), the raio binary, and a report that every
test may add lines to, printed at the end of the run. Outside CI a missing input skips the test
that needs it; in CI (CI=true) it fails."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
PEERS = SHARED / "peers"
REPORT = []


def need(condition, why):
    """Skips (or, in CI, fails) the calling test unless `condition` holds."""
    if condition:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"{why}, and CI needs it")
    pytest.skip(why)


def report(line):
    """A line for the summary printed after the tests."""
    REPORT.append(line)


def pytest_terminal_summary(terminalreporter):
    if REPORT:
        terminalreporter.section("raio report")
        for line in REPORT:
            terminalreporter.write_line(line)


def read_glb_mesh(path):
    """(vertices float32 (n, 3), faces int64 (m, 3)) of a knot file, by the peers' own reader."""
    sys.path.insert(0, str(PEERS))
    from common import load_glb

    vertices, faces = load_glb(str(path))
    return vertices, faces.astype(np.int64)


def read_rays(path):
    """(origins, directions) float32 (k, 3) of a ray file in the peers' format."""
    data = np.fromfile(path, dtype="<u4", count=1)
    n = int(data[0])
    floats = np.fromfile(path, dtype="<f4", offset=4)
    return floats[: 3 * n].reshape(n, 3), floats[3 * n :].reshape(n, 3)


@pytest.fixture(scope="session")
def knot_files(tmp_path_factory):
    """The 1M knot (.glb) and its primary and incoherent ray files."""
    need((PEERS / "gen_mesh.py").is_file(), f"{PEERS}/gen_mesh.py is missing")
    out = tmp_path_factory.mktemp("knot")
    glb = out / "knot_1m.glb"
    run = lambda *args: subprocess.run([sys.executable, *map(str, args)], check=True, capture_output=True)
    run(PEERS / "gen_mesh.py", "--preset", "1m", "-o", glb)
    run(PEERS / "dump_rays.py", "--mesh", glb, "--outdir", out)
    return {
        "glb": glb,
        "primary": out / "rays_primary.bin",
        "incoherent": out / "rays_incoherent_knot_1m.bin",
    }


@pytest.fixture(scope="session")
def raio_binary():
    """The raio command line: $RAIO_BIN, else the release build of this checkout, else PATH."""
    candidates = [os.environ.get("RAIO_BIN"), os.environ.get("CARGO_TARGET_DIR")]
    paths = [Path(candidates[0])] if candidates[0] else []
    if candidates[1]:
        paths.append(Path(candidates[1]) / "release" / "raio")
    paths.append(REPO / "target" / "release" / "raio")
    for path in paths:
        if path.is_file():
            return path
    found = shutil.which("raio")
    need(found is not None, "no raio binary (cargo build --release, or set RAIO_BIN)")
    return Path(found)
