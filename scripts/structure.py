#!/usr/bin/env python3
"""The structure check of issue 32: per crate under harness/, the module import
graph (a file is a module; `crate::`, `super::` and `self::` paths resolved to
the file that defines them, re-exports of a crate's face followed to their
module) and its circles; files over 600 lines of code outside tests; functions
over 120 lines; the binary's size without tests.

    python3 scripts/structure.py [--quiet]

Exit 1 when any limit is broken. Lines of code: not blank, not a comment,
outside `#[cfg(test)]` items.
"""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
MAX_FILE = 600
MAX_FN = 120
MAX_CLI = 1300


def strip_tests(text):
    """The text without `#[cfg(test)]` items (a module or a function), comments blanked."""
    # blank comments and strings' contents crudely: line comments only
    out_lines = []
    lines = text.split("\n")
    i = 0
    depth_skip = None
    depth = 0
    pending_test = False
    for line in lines:
        code = re.sub(r"//.*$", "", line) if not line.strip().startswith("//") else ""
        if depth_skip is not None:
            depth += code.count("{") - code.count("}")
            if depth <= depth_skip:
                depth_skip = None
            out_lines.append("")
            continue
        if re.match(r"\s*#\[cfg\(test\)\]", line):
            pending_test = True
            out_lines.append("")
            continue
        if pending_test:
            if code.strip() == "" or code.strip().startswith("#["):
                out_lines.append("")
                continue
            pending_test = False
            if "{" in code:
                start = depth
                depth += code.count("{") - code.count("}")
                if depth > start:
                    depth_skip = start
                out_lines.append("")
                continue
            out_lines.append("")
            continue
        depth += code.count("{") - code.count("}")
        out_lines.append(code)
    return "\n".join(out_lines)


def code_lines(text):
    n = 0
    in_block = False
    for line in text.split("\n"):
        s = line.strip()
        if in_block:
            if "*/" in s:
                in_block = False
            continue
        if s.startswith("/*"):
            in_block = "*/" not in s
            continue
        if not s or s.startswith("//"):
            continue
        n += 1
    return n


def long_functions(text):
    """(name, lines) of functions longer than MAX_FN (from `fn` to its closing brace)."""
    found = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)", lines[i])
        if m:
            name = m.group(6)
            depth = 0
            opened = False
            j = i
            while j < len(lines):
                depth += lines[j].count("{") - lines[j].count("}")
                if "{" in lines[j]:
                    opened = True
                if opened and depth <= 0:
                    break
                if not opened and lines[j].rstrip().endswith(";"):
                    break
                j += 1
            length = code_lines("\n".join(lines[i : j + 1]))
            if opened and length > MAX_FN:
                found.append((name, i + 1, length))
            i = j + 1 if opened else i + 1
        else:
            i += 1
    return found


def module_of(src, path):
    rel = os.path.relpath(path, src)[:-3].split(os.sep)
    if rel[-1] == "mod":
        rel = rel[:-1]
    if rel == ["lib"] or rel == ["main"]:
        return ()
    return tuple(rel)


def use_paths(text):
    """Every path of `use` trees and inline `crate::`/`super::`/`self::` paths."""
    paths = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        paths.extend(expand(m.group(1).strip()))
    for m in re.finditer(r"(?<![\w:])((?:crate|super|self)(?:::\w+)+)", text):
        paths.append(m.group(1).split("::"))
    return paths


def expand(tree):
    tree = re.sub(r"\s+", "", tree)
    tree = re.sub(r"\bas\w+", "", tree)
    def rec(prefix, t):
        out = []
        if "{" not in t:
            return [prefix + [p for p in t.split("::") if p]]
        i = t.index("{")
        head = [p for p in t[:i].split("::") if p]
        body = t[i + 1 : t.rindex("}")]
        parts, depth, cur = [], 0, ""
        for ch in body:
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            if ch == "," and depth == 0:
                parts.append(cur)
                cur = ""
            else:
                cur += ch
        if cur:
            parts.append(cur)
        for p in parts:
            out.extend(rec(prefix + head, p))
        return out
    return rec([], tree)


def crate_report(crate_dir):
    src = os.path.join(crate_dir, "src")
    files = []
    for d, _, fs in os.walk(src):
        for f in fs:
            if f.endswith(".rs"):
                files.append(os.path.join(d, f))
    modules = {module_of(src, f): f for f in files}
    texts = {m: strip_tests(open(f).read()) for m, f in modules.items()}
    # the faces' re-exports: name -> module
    reexport = {}
    for m, t in texts.items():
        for p in use_paths(t):
            if not p:
                continue
            if re.search(r"\bpub\s+use\b", t) is None:
                continue
        for mm in re.finditer(r"\bpub\s+use\s+([^;]+);", t):
            for p in expand(mm.group(1).strip()):
                target = resolve(m, p, modules, {})
                if target is not None and p:
                    reexport[(m, p[-1])] = target
    edges = {m: set() for m in modules}
    for m, t in texts.items():
        for p in use_paths(t):
            target = resolve(m, p, modules, reexport)
            if target is None or target == m or target == ():
                continue
            # an import of a module's own child or of its parent face is not an edge between peers
            edges[m].add(target)
    return modules, texts, edges


def resolve(m, p, modules, reexport):
    if not p:
        return None
    if p[0] == "crate":
        base = ()
        rest = p[1:]
    elif p[0] == "super":
        base = m[:-1]
        rest = p[1:]
        while rest and rest[0] == "super":
            base = base[:-1]
            rest = rest[1:]
    elif p[0] == "self":
        base = m
        rest = p[1:]
    else:
        return None
    cur = base
    for seg in rest:
        if cur + (seg,) in modules:
            cur = cur + (seg,)
        else:
            # an item of `cur`: follow a face's re-export
            if (cur, seg) in reexport and reexport[(cur, seg)] != cur:
                return reexport[(cur, seg)]
            break
    return cur if cur in modules else None


def sccs(edges):
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]
    sys.setrecursionlimit(10000)
    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)
    for v in edges:
        if v not in index:
            strong(v)
    return out


def name(m):
    return "::".join(m) if m else "(root)"


def main():
    quiet = "--quiet" in sys.argv
    bad = 0
    harness = os.path.join(ROOT, "harness")
    for crate in sorted(os.listdir(harness)):
        d = os.path.join(harness, crate)
        if not os.path.isdir(os.path.join(d, "src")):
            continue
        modules, texts, edges = crate_report(d)
        # the root face (lib.rs) takes part only through its own code: drop edges into it
        for comp in sccs(edges):
            bad += 1
            print(f"{crate}: import circle: " + " <-> ".join(sorted(name(m) for m in comp)))
        total = 0
        for m, t in sorted(texts.items()):
            n = code_lines(t)
            total += n
            rel = os.path.relpath(modules[m], ROOT)
            if n > MAX_FILE:
                bad += 1
                print(f"{rel}: {n} lines of code (at most {MAX_FILE} outside tests)")
            for fname, line, length in long_functions(t):
                bad += 1
                print(f"{rel}:{line}: fn {fname} is {length} lines (at most {MAX_FN})")
        if crate == "cli":
            if total > MAX_CLI:
                bad += 1
            if not quiet or total > MAX_CLI:
                print(f"harness/cli/src: {total} lines of code without tests (at most {MAX_CLI})")
    if not quiet:
        print(f"{bad} findings")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
