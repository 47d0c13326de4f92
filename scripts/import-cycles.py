#!/usr/bin/env python3
"""Fail when a crate of the workspace has an import cycle between its files.

The graph: one node per source file of `crates/*/src`; an edge A -> B when file A names a path
into the module of file B, by `use crate::...`, `use super::...` (at the top level of A) or an
inline `crate::a::b::Item` path in A's code (comments and strings left out). A path resolves to
the file of the deepest module it names (`crate::sweep::meta::SweepMeta` -> sweep/meta.rs,
`crate::controllers::ControllerKind` -> controllers/mod.rs: a re-export is not followed, so a
file names the file that holds what it takes). Not edges: a module file's own `mod` declarations
and its `pub use` of its own children (a parent presenting its children), a file's paths into
itself, and the unit tests (`#[cfg(test)]` to the end of the file). A cycle is a strongly connected component of more than one file; each is printed
with the names that tie it.

Usage: python3 scripts/import-cycles.py [CRATE_SRC_DIR ...]   (default: every crates/*/src)
Exit status: 0 without cycles, 1 with.
"""

import pathlib
import re
import sys


def module_path(src: pathlib.Path, f: pathlib.Path):
    rel = f.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("lib", "main", "mod"):
        parts = parts[:-1]
    return tuple(parts)


def strip_comments_and_strings(text: str) -> str:
    out, i, n = [], 0, len(text)
    # One pass, left to right: comments, char literals, raw and plain strings each skipped whole
    # (a quote inside a comment or a char literal never starts a string).
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
        elif c == "'" and re.match(r"'(?:\\.|[^'\\\n]|\\u\{[0-9a-fA-F]+\})'", text[i:i + 12]):
            m = re.match(r"'(?:\\.|[^'\\\n]|\\u\{[0-9a-fA-F]+\})'", text[i:i + 12])
            out.append("' '")
            i += m.end()
        elif c == "r" and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")) and re.match(r'r#*"', text[i:]):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + len(hashes) + 2)
            out.append('""')
            i = n if end < 0 else end + 1 + len(hashes)
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append('""')
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand(tree: str):
    """`a::{b::{c, d}, e}` -> [a::b::c, a::b::d, a::e] (split at top-level commas)."""
    tree = tree.strip()
    m = re.match(r"^(.*?)::\{(.*)\}$", tree, flags=re.S)
    if not m:
        return [re.sub(r"\s+as\s+\w+$", "", tree).strip()]
    head, body = m.group(1), m.group(2)
    items, depth, cur = [], 0, ""
    for ch in body:
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    items.append(cur)
    out = []
    for it in items:
        it = it.strip()
        if not it:
            continue
        if it == "self":
            out.append(head)
        else:
            out.extend(expand(f"{head}::{it}"))
    return out


def analyse(src: pathlib.Path):
    files = sorted(p for p in src.rglob("*.rs"))
    mods = {module_path(src, f): f for f in files}
    edges = {}

    def resolve(segments):
        for n in range(len(segments), -1, -1):
            if tuple(segments[:n]) in mods:
                return mods[tuple(segments[:n])], segments[n:]
        return None, []

    for f in files:
        me = module_path(src, f)
        is_mod_file = f.name in ("mod.rs", "lib.rs", "main.rs")
        own_dir = me if is_mod_file else me
        parent = me if is_mod_file else me[:-1]
        children = set()
        text = strip_comments_and_strings(f.read_text(encoding="utf-8"))
        # The unit tests (a `#[cfg(test)]` module, at the end of a file by convention) are left
        # out: what a test imports is not a dependency of the code.
        text = text.split("#[cfg(test)]")[0]
        for m in re.finditer(r"^[ \t]*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", text, flags=re.M):
            children.add(m.group(1))
        paths = []  # (segments, name)
        for m in re.finditer(r"^([ \t]*)(pub(?:\([^)]*\))?\s+)?use\s+([^;]+);", text, flags=re.M):
            indent, vis, tree = m.group(1), m.group(2), m.group(3)
            for p in expand(tree):
                segs = [s.strip() for s in p.split("::") if s.strip()]
                if not segs:
                    continue
                if segs[0] == "crate":
                    base, rest = [], segs[1:]
                elif segs[0] == "super" and not indent:
                    base, rest = list(parent), segs[1:]
                    while rest and rest[0] == "super":
                        base, rest = base[:-1], rest[1:]
                elif segs[0] == "self" and not indent:
                    base, rest = list(own_dir) if is_mod_file else list(me), segs[1:]
                elif segs[0] in children and not indent and is_mod_file:
                    continue  # `pub use child::...` / `use child::...`: a parent and its children
                else:
                    continue
                if vis and is_mod_file and rest and rest[0] in children and base == list(me):
                    continue
                paths.append(base + rest)
        for m in re.finditer(r"(?<![\w:])crate((?:::\w+)+)", text):
            segs = [s for s in m.group(1).split("::") if s]
            paths.append(segs)
        for segs in paths:
            target, names = resolve(segs)
            if target is None or target == f:
                continue
            name = names[0] if names else segs[-1] if segs else "?"
            edges.setdefault(f, {}).setdefault(target, set()).add(name)
    return files, edges


def sccs(nodes, edges):
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                visit(w)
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
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            visit(v)
    return [c for c in out if len(c) > 1]


def main():
    root = pathlib.Path(__file__).resolve().parent.parent
    dirs = [pathlib.Path(a) for a in sys.argv[1:]] or sorted(root.glob("crates/*/src"))
    bad = 0
    for src in dirs:
        files, edges = analyse(src)
        cycles = sccs(files, edges)
        for c in cycles:
            bad += 1
            names = sorted(str(f.relative_to(root) if f.is_relative_to(root) else f) for f in c)
            print(f"import cycle in {src}: {', '.join(names)}")
            members = set(c)
            for a in sorted(c):
                for b, why in sorted(edges.get(a, {}).items()):
                    if b in members:
                        print(f"  {a.relative_to(src)} -> {b.relative_to(src)}: {', '.join(sorted(why))}")
        print(f"{src}: {len(files)} files, {sum(len(v) for v in edges.values())} file imports, {len(cycles)} cycles")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
