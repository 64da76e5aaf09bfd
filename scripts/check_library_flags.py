#!/usr/bin/env python3
"""Fails when a library source under src/vergence names a command-line flag ("--world") in a
string literal: libraries name the parameter (util/error.h: Param("world"),
InputError(Parameter{"world"}, ...)) and the command renders it as its flag, the Python module
as its keyword argument. Comments may mention flags. Exempt, with the reason:
  - the flags of another tool that a file format holds (ROS static_transform_publisher
    arguments in tf launch files, read and written by interop/transforms.cc);
  - the report writers, which quote the `vergence COMMAND ...` line that regenerates a report
    (a command line, not a message about a parameter);
  - a bare "--" (a prefix the batch manifests put before a command's option names to run it,
    Markdown rules, HTML comments).
Usage: check_library_flags.py [--source-dir DIR]; exit 1 listing FILE:LINE: literal."""
import argparse
import pathlib
import re
import sys

FOREIGN = {
    "interop/transforms.cc": {"--x", "--y", "--z", "--qx", "--qy", "--qz", "--qw", "--roll",
                              "--pitch", "--yaw", "--frame-id", "--child-frame-id",
                              "--ros-args", "--"},
}
REPORT_WRITERS = {
    "paper/paper_report.cc", "paper/servo_experiments.cc", "evidence/calibration_markdown.cc",
    "report/calibration_report.cc",
}
FLAG = re.compile(r"(?<![A-Za-z0-9-])--(?:[a-z][a-z0-9-]*)?")


def literals(text):
    """(line, content) of each string literal, comments and character literals skipped."""
    i, n, line = 0, len(text), 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            line += text.count("\n", i, j)
            i = j
        elif c == "R" and text.startswith('R"', i) and not (text[i - 1].isalnum() or text[i - 1] == "_"):
            k = text.index("(", i)
            delim = ")" + text[i + 2:k] + '"'
            j = text.index(delim, k)
            yield line, text[k + 1:j]
            line += text.count("\n", i, j)
            i = j + len(delim)
        elif c == '"':
            j = i + 1
            while text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            yield line, text[i + 1:j]
            i = j + 1
        elif c == "'" and not text[i - 1].isalnum():  # a char literal (not a digit separator)
            j = i + 1
            while text[j] != "'":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
        else:
            i += 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source-dir", default=pathlib.Path(__file__).resolve().parent.parent)
    args = ap.parse_args()
    root = pathlib.Path(args.source_dir) / "src" / "vergence"
    bad = []
    files = sorted(p for p in root.rglob("*") if p.suffix in (".cc", ".h"))
    for path in files:
        rel = path.relative_to(root).as_posix()
        if rel in REPORT_WRITERS:
            continue
        allowed = FOREIGN.get(rel, set())
        for line, lit in literals(path.read_text()):
            flags = [f for f in FLAG.findall(lit) if f not in allowed and f != "--"]
            if flags:
                bad.append(f"src/vergence/{rel}:{line}: \"{lit}\" names {', '.join(flags)}")
    if not files:
        print(f"check_library_flags: no sources under {root}", file=sys.stderr)
        return 1
    for b in bad:
        print(b)
    if bad:
        print(f"{len(bad)} library string(s) name a command-line flag: name the parameter "
              "(util/error.h, Param) and let the command add the flag", file=sys.stderr)
        return 1
    print(f"check_library_flags: {len(files)} library sources name no flag")
    return 0


if __name__ == "__main__":
    sys.exit(main())
