#!/usr/bin/env python3
"""Fails when a report, code comment, test, script, document or claim text cites an issue of
the project's issue tracker instead of describing the thing itself ("Stability maps (issue 2:
planar >= 100 M points/s)" must read "Stability maps (target: planar >= 100 M points/s)").

Scanned: every text file under src, apps, python, tests, scripts, reports, docs, data,
examples, cmake, .ci and the top-level README.md, CONTRIBUTING.md and CMakeLists.txt (in a git
checkout, the files git would commit: ignored ones such as installed node_modules are not the
project's text). Skipped:
files that are not UTF-8 text (figures, binary recordings) and fuzzing corpora (tests/fuzz/
corpus/: generated inputs, not prose), and this script (it names the patterns).

A line fails when it matches, case-insensitively, one of
  - an issue number: "issue 12", "issues 3", "issue #4", "Issue 11." (`issues? #?N`);
  - an unnumbered citation: "(issue)", "(issues)";
  - "the issue" / "the issue's" (the tracker's entry, as in "the issue asks for >= 20");
  - "issue target(s)";
  - the tracker itself: "issue tracker", "issue-tracker", "tracker issue", "GitHub issue".
"The tracker" meaning the image tracker (imaging/) is not a citation and is not matched; the
verb ("the command the simulator issues") is not matched either.

Usage: check_no_issue_citations.py [--source-dir DIR] [--self-test]
Exit 1 listing FILE:LINE: text for every citation; 0 when there is none. --self-test runs the
check on a scratch tree with planted citations and clean look-alikes and fails unless exactly
the planted ones are found."""
import pathlib
import re
import subprocess
import sys
import tempfile

import source_check

FOLDERS = ["src", "apps", "python", "tests", "scripts", "reports", "docs", "data", "examples",
           "cmake", ".ci"]
FILES = ["README.md", "CONTRIBUTING.md", "CMakeLists.txt"]
SKIP_PARTS = [("tests", "fuzz", "corpus")]
SELF = pathlib.Path("scripts") / "check_no_issue_citations.py"

CITATION = re.compile(
    r"\bissues?\s*#?\s*\d+"
    r"|\(issues?\)"
    r"|\bthe issue(?:'s)?(?![\w-])"
    r"|\bissue targets?\b"
    r"|\bissue[- ]tracker\b"
    r"|\btracker issues?\b"
    r"|\bgithub issues?\b",
    re.IGNORECASE)


def skipped(rel):
    parts = rel.parts
    for skip in SKIP_PARTS:
        for i in range(len(parts) - len(skip) + 1):
            if tuple(parts[i:i + len(skip)]) == skip:
                return True
    return rel == SELF


def git_files(root):
    """The files git would commit under root (tracked, or untracked and not ignored), or None
    when root is not a git checkout. Ignored files (installed node_modules, build folders) are
    not the project's text."""
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--cached", "--others",
                              "--exclude-standard"], capture_output=True, check=True).stdout
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"],
                             capture_output=True, check=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    if pathlib.Path(top).resolve() != root.resolve():
        return None  # a folder inside some other checkout: walk it
    return sorted({root / name for name in out.decode("utf-8", "replace").split("\0") if name})


def candidates(root):
    listed = git_files(root)
    if listed is not None:
        folders = tuple(FOLDERS)
        for p in listed:
            rel = p.relative_to(root)
            if (str(rel) in FILES or rel.parts[0] in folders) and p.is_file() \
                    and not p.is_symlink():
                yield p
        return
    for name in FILES:
        p = root / name
        if p.is_file():
            yield p
    for folder in FOLDERS:
        base = root / folder
        if not base.is_dir():
            continue
        for p in sorted(base.rglob("*")):
            if p.is_file() and not p.is_symlink():
                yield p


def citations(root):
    """(relative path, line number, line) of every citation under root."""
    found = []
    for p in candidates(root):
        rel = p.relative_to(root)
        if skipped(rel):
            continue
        data = p.read_bytes()
        if b"\0" in data:
            continue
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if CITATION.search(line):
                found.append((rel, number, line.strip()))
    return found


def self_test():
    planted = {
        "src/vergence/a/x.cc": ["// Certified maps (issue 14 §1: a 600 x 600 map)", True],
        "tests/b_test.cc": ["constexpr double kTol = 0.3;  // the issue: within 30 %", True],
        "reports/r.md": ["| (issue 5) the sampled map agrees | yes |", True],
        "docs/d.md": ["See (issue) for the bound.", True],
        "scripts/s.sh": ["# from issue #4 §5", True],
        "data/README.md": ["Servo loop throughput (issue targets: 1 M steps/s)", True],
        "python/p.py": ['"""Filed in the issue tracker."""', True],
        "README.md": ["The issue's check: yaw against ry.", True],
        "src/vergence/a/y.cc": ["// the command the simulator issues, and the tracker's corner", False],
        "tests/c_test.cc": ["// the tracker holds at 185 px/s (issues no warning)", False],
        "reports/q.md": ["Tissue 3 and reissue 2 are words, not citations.", False],
        "tests/fuzz/corpus/t/input": ["issue 1", False],
    }
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for rel, (line, _) in planted.items():
            p = root / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text("first line\n" + line + "\n")
        (root / "reports" / "figure.png").write_bytes(b"\x89PNG\0issue 3")
        got = {str(rel) for rel, _, _ in citations(root)}
        want = {rel for rel, (_, bad) in planted.items() if bad}
        if not source_check.planted_found(got, want):
            return 1
    print(f"self-test: the {len(want)} planted citations found, the look-alikes passed")
    return 0


def check_tree(source_dir):
    found = citations(source_dir)
    for rel, number, line in found:
        print(f"{rel}:{number}: {line}")
    if found:
        print(f"{len(found)} issue citation(s): describe the thing itself instead")
        return 1
    print("no issue citations")
    return 0


if __name__ == "__main__":
    sys.exit(source_check.run(__doc__, check_tree, self_test))
