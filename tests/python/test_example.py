"""The README's Python example: it runs as printed there, and draws its figure."""

import os
import re
import subprocess
import sys


def test_the_readme_example_runs_and_plots(tmp_path, source_dir):
    example = source_dir / "python" / "examples" / "train_point_circle.py"
    code = example.read_text()
    readme = (source_dir / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert code in blocks, "the README's Python example is not python/examples/train_point_circle.py"
    assert len(code.strip().splitlines()) <= 20
    out = tmp_path / "example"
    done = subprocess.run([sys.executable, str(example), str(out), "3"], cwd=source_dir,
                          env=dict(os.environ), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert [line.split(":")[0] for line in done.stdout.splitlines()] == [
        "iteration 1", "iteration 2", "iteration 3"]
    png = out / "return_and_cost.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
