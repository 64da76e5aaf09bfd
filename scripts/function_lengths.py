#!/usr/bin/env python3
"""Function bodies longer than N lines (default 150) in the C++ sources: a brace matcher that
strips comments and strings, for keeping functions to one job (CONTRIBUTING.md).

  scripts/function_lengths.py [N] [ROOT...]     default roots: src apps python
"""
import re, sys, pathlib
N = int(sys.argv[1]) if len(sys.argv) > 1 else 150
roots = sys.argv[2:] or ["src", "apps", "python"]
def strip(text):
    # remove comments and strings
    out = re.sub(r'//[^\n]*', '', text)
    out = re.sub(r'/\*.*?\*/', lambda m: '\n' * m.group(0).count('\n'), out, flags=re.S)
    out = re.sub(r'R"(\w*)\((.*?)\)\1"', lambda m: '""' + '\n' * m.group(0).count('\n'), out, flags=re.S)
    out = re.sub(r'"(\\.|[^"\\\n])*"', '""', out)
    out = re.sub(r"'(\\.|[^'\\\n])*'", "''", out)
    return out
for root in roots:
    for p in sorted(pathlib.Path(root).rglob("*")):
        if p.suffix not in (".cc", ".h", ".cpp"): continue
        t = strip(p.read_text())
        lines = t.split("\n")
        # find '{' that opens a function: preceded by ')' (with qualifiers) at scope not inside a function
        depth_stack = []  # each: (kind, start_line, name)
        i = 0; pos = 0
        line_of = []
        idx = 0
        for ln, l in enumerate(lines): line_of.extend([ln+1]*(len(l)+1))
        in_func = 0
        for m in re.finditer(r'[{}]', t):
            c = m.group(0); at = m.start()
            if c == '{':
                before = t[max(0, at-300):at]
                kind = 'block'
                if not any(k == 'func' for k, _, _ in depth_stack):
                    b = before.rstrip()
                    if re.search(r'\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s*&]+|\s)*$', b) and not re.search(r'\b(if|for|while|switch|catch)\s*\([^;{}]*\)\s*$', b):
                        name = re.findall(r'([\w:~]+)\s*\([^()]*(?:\([^()]*\)[^()]*)*\)[^()]*$', b)
                        kind = 'func'; nm = name[-1] if name else '?'
                        depth_stack.append((kind, line_of[at], nm)); continue
                depth_stack.append((kind, line_of[at], ''))
            else:
                if not depth_stack: continue
                kind, start, nm = depth_stack.pop()
                if kind == 'func':
                    n = line_of[at] - start + 1
                    if n > N: print(f"{n:5d} {p}:{start} {nm}")
