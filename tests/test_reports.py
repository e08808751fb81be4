"""The experiments' reports (Markdown through pandas) and their progress logging."""

import logging
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from skboostrange.experiments import ExperimentReport, run_leader_experiment
from skboostrange.experiments._report import progress_logger

ROOT = Path(__file__).parents[1]


def parse_tables(text):
    """Every Markdown table of ``text`` as a list of rows of stripped cells."""
    tables, current = [], None
    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if current is None:
                current = [cells]
                tables.append(current)
            elif not all(set(c) <= set(":-") and c for c in cells):
                current.append(cells)
        else:
            current = None
    return tables


def test_markdown_tables_hold_the_formatted_values():
    frame = pd.DataFrame({"accuracy [%]": [93.94123, np.nan, 12345.6],
                          "n": [10, 20, 30], "note": ["a", "", "c"]},
                         index=pd.Index(["x", "y", "z"], name="model"))
    plain = pd.DataFrame({"a": [0.5, 1.25]})  # a RangeIndex is not printed
    text = ExperimentReport("T").add("framed", frame).add("plain", plain).add(
        "text", "some words").to_markdown()
    first, second = parse_tables(text)
    assert first == [["model", "accuracy [%]", "n", "note"],
                     ["x", "93.94", "10", "a"], ["y", "nan", "20", ""],
                     ["z", "12346", "30", "c"]]
    assert second == [["a"], ["0.5"], ["1.25"]]
    assert text.startswith("# T\n\n## framed\n\n|")
    assert "## text\n\nsome words\n" in text and str(ExperimentReport("T")) == "# T\n"
    # the rows of a table are padded to one width, the second line is the separator
    lines = text.splitlines()
    start = lines.index(next(line for line in lines if line.startswith("|")))
    block = lines[start:start + 5]
    assert len({len(line) for line in block}) == 1
    assert set(block[1]) <= set("|:-")


def test_progress_levels(caplog):
    with caplog.at_level(logging.DEBUG, logger="skboostrange.experiments"):
        progress_logger("demo", verbose=0)("quiet step")
        progress_logger("demo", verbose=2)("loud step")
    records = [(r.levelno, r.getMessage()) for r in caplog.records]
    assert records[0][0] == logging.DEBUG and records[0][1].startswith("[demo ")
    assert records[0][1].endswith("s] quiet step")
    assert records[1][0] == logging.INFO and records[1][1].endswith("loud step")
    assert {r.name for r in caplog.records} == {"skboostrange.experiments"}


def test_verbose_without_logging_configured_prints_to_stderr(monkeypatch, capsys):
    logger = logging.getLogger("skboostrange.experiments")
    monkeypatch.setattr(logger, "hasHandlers", lambda: False)
    progress_logger("demo", verbose=1)("shown")
    progress_logger("demo", verbose=0)("hidden")
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip().endswith("shown") and "hidden" not in captured.err


def test_experiment_logs_its_progress(caplog):
    with caplog.at_level(logging.INFO, logger="skboostrange.experiments"):
        run_leader_experiment(simulated=True, quick=True, verbose=1)
    messages = [r.getMessage() for r in caplog.records]
    assert any(m.startswith("[leader") and "cross-validating" in m for m in messages)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="skboostrange.experiments"):
        run_leader_experiment(simulated=True, quick=True, verbose=0)
    assert caplog.records == []


def test_command_line_progress_on_stderr_reports_on_stdout(tmp_path):
    out_file = tmp_path / "report.md"
    run = subprocess.run(
        [sys.executable, "-m", "skboostrange.experiments", "leader", "--quick",
         "--simulated", "-v", "--output", str(out_file)],
        capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "== running the leader experiment ..." in run.stderr
    assert "cross-validating" in run.stderr and f"reports written to {out_file}" in run.stderr
    assert "cross-validating" not in run.stdout and "== " not in run.stdout
    assert run.stdout.startswith("# Leader classification")
    assert out_file.read_text().strip() == run.stdout.strip()
    assert parse_tables(run.stdout)
