"""What the source-tree checks (check_no_issue_citations.py, check_measured_figures.py) share:
the command line (--source-dir, --self-test) and the self-test's verdict on planted cases."""
import argparse
import pathlib


def run(doc, check_tree, self_test):
    """Parses the command line and runs `self_test()` or `check_tree(source_dir)`, either
    returning the exit code."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--source-dir", default=str(pathlib.Path(__file__).resolve().parent.parent))
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    if args.self_test:
        return self_test()
    return check_tree(pathlib.Path(args.source_dir))


def planted_found(got, want):
    """True when the check flagged exactly the planted cases; otherwise prints what it missed
    and what it flagged wrongly."""
    if got == want:
        return True
    print("self-test: missed " + ", ".join(sorted(want - got)) + "; flagged wrongly "
          + ", ".join(sorted(got - want)))
    return False
