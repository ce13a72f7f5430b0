"""README's Python example runs as written (from the repository root, with matplotlib drawing
off screen), and prints what it says it prints."""

import os
import re
import subprocess
import sys

from conftest import REPO, SHARED, need


def test_the_readme_example_runs_as_written(tmp_path):
    readme = (REPO / "README.md").read_text()
    block = re.search(r"<!-- python-example -->\s*```python\n(.*?)```", readme, re.S)
    assert block, "README has no <!-- python-example --> block"
    need((SHARED / "scenes" / "meshes" / "stanford-bunny.glb").is_file(), "../shared/scenes is missing")
    script = tmp_path / "example.py"
    script.write_text(block.group(1))
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, script], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    printed = re.search(r"([\d.]+)% of the rays hit, mean FLIP ([\d.]+)", done.stdout)
    assert printed, done.stdout
    assert 20 < float(printed.group(1)) < 90 and float(printed.group(2)) < 0.05
