"""Fixtures of the Python suite: the vergence binary (VERGENCE_BINARY), the source tree
(VERGENCE_SOURCE_DIR), and a helper that runs the CLI and reads what it wrote."""

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

SOURCE_DIR = Path(os.environ.get("VERGENCE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("VERGENCE_BINARY", str(SOURCE_DIR / "build" / "bin" / "vergence"))
PAPER_RIG = str(SOURCE_DIR / "data" / "rigs" / "paper.json")
REAL = SOURCE_DIR / "data" / "real"
CALIBRATION = SOURCE_DIR / "data" / "calibration"


class Cli:
    """Runs `vergence ARGS` in a temporary folder."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, name):
        return str(self.folder / name)

    def run(self, *args, expect=0):
        p = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True,
                           cwd=self.folder)
        assert p.returncode == expect, f"vergence {' '.join(map(str, args))}: {p.stderr}"
        return p

    def json(self, name):
        with open(self.folder / name) as f:
            return json.load(f)

    def csv(self, name):
        """Columns of a CSV as float arrays (empty fields: NaN), words as string arrays."""
        with open(self.folder / name) as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        return {h: number_column([r[i] for r in body]) for i, h in enumerate(header)}

    def error(self, *args):
        """The message after 'vergence: error: ' of a command that must exit 2."""
        p = self.run(*args, expect=2)
        line = p.stderr.strip().splitlines()[0]
        assert line.startswith("vergence: error: "), p.stderr
        return line[len("vergence: error: "):]


def number_column(fields):
    try:
        return np.array([float(v) if v != "" else np.nan for v in fields])
    except ValueError:
        return np.array(fields)


@pytest.fixture
def cli(tmp_path):
    return Cli(tmp_path)


@pytest.fixture(scope="session")
def calibrated(tmp_path_factory):
    """The committed simulated log calibrated by the CLI (a rig with a covariance)."""
    c = Cli(tmp_path_factory.mktemp("calibrated"))
    c.run("calibrate", "--log", CALIBRATION / "paper_log.csv", "--init",
          CALIBRATION / "paper_nominal.json", "-o", "cal.json", "--report", "report.json", "-q")
    return c


def without_timing(doc):
    """A summary document without its wall-clock fields (they differ between runs)."""
    timing = {"compute_seconds", "points_per_second", "seconds", "sampled_seconds",
              "classify_seconds", "classify_points_per_second", "gain_seconds", "solve_seconds",
              "total_seconds", "threads", "threads_used"}
    if isinstance(doc, dict):
        return {k: without_timing(v) for k, v in doc.items() if k not in timing}
    if isinstance(doc, list):
        return [without_timing(v) for v in doc]
    return doc
