"""The README's Python example ("From Python") runs as written, from the repository's root,
and stays at most 15 lines."""

import os
import re
import subprocess
import sys

from conftest import ROOT


def test_readme_example_runs(tmp_path):
    text = open(os.path.join(ROOT, "README.md")).read()
    section = text[text.index("## From Python") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 15, "the README's example grew past 15 lines"
    script = tmp_path / "example.py"
    # The study writes into a temporary directory (skyarm.montecarlo's default); run from the root.
    script.write_text(code)
    result = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "of 4 unstable at k = 1" in result.stdout
