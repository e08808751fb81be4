"""Every Python code block of the user guide runs: they are ``testcode`` blocks, run
here by Sphinx's doctest builder (the gallery is not executed for it)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
GUIDE = DOCS / "user_guide"

pytest.importorskip("sphinx")
pytest.importorskip("sphinx_gallery")
pytest.importorskip("numpydoc")
pytest.importorskip("pydata_sphinx_theme")
pytest.importorskip("matplotlib")
pytest.importorskip("rosbags")

# shell commands (a ROS installation, long trainings) are shown, not run
_SHELL = {"bash", "console", "shell", "sh"}


def _blocks(text):
    """(kind, first line) of every literal or directive code block of an rst text."""
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        m = re.match(r"\.\. (code-block|code|sourcecode)::\s*(\S*)", stripped)
        if m:
            found.append((m.group(2) or "default", number))
        elif stripped == ".. testcode::":
            found.append(("testcode", number))
        elif stripped.endswith("::") and not stripped.startswith(".."):
            found.append(("literal", number))
    return found


def test_every_python_block_of_the_user_guide_is_tested():
    untested = []
    n_tested = 0
    for path in sorted(GUIDE.glob("*.rst")):
        for kind, line in _blocks(path.read_text()):
            if kind == "testcode":
                n_tested += 1
            elif kind not in _SHELL:
                untested.append(f"{path.name}:{line} ({kind})")
    assert not untested, f"code blocks not run by the doctest builder: {untested}"
    assert n_tested >= 16


@pytest.mark.timeout(600)
def test_user_guide_code_blocks_run(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-b", "doctest", "-D", "plot_gallery=0", "-q",
         str(DOCS), str(tmp_path / "doctest")],
        capture_output=True, text=True, cwd=DOCS.parent)
    report = (tmp_path / "doctest" / "output.txt")
    summary = report.read_text() if report.exists() else ""
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    n = int(re.search(r"(\d+) tests", summary.split("Doctest summary")[-1]).group(1))
    expected = sum(kind == "testcode" for path in GUIDE.glob("*.rst")
                   for kind, _ in _blocks(path.read_text()))
    assert n == expected
    assert re.search(r"\b0 failures in tests", summary)
    # a block that uses a deprecated name would break with the name's removal
    assert "FutureWarning" not in result.stderr, result.stderr[-3000:]
