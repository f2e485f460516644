#!/usr/bin/env python3
"""The layer check: reads every #include of engine/, server/ and client/ and fails on an arrow
the declared order forbids, or on a cycle between modules (a module is a file pair, x.h and
x.cc).

The order is not written here: it is the ```layers block of docs/architecture.md, so the map
the docs draw is the rule this script enforces.

    tools/check_layers.py [--root DIR] [--verbose]     exit 0 clean, 1 with the offences listed

The block's lines:
    COMPONENT: FLOOR < FLOOR < ...   floors lowest first; a floor is one or more folders (space
                                     separated, "." for the component's top folder); a folder
                                     includes its own files and folders on lower floors, never a
                                     folder beside it on its own floor or one above
    COMPONENT -> TARGET, TARGET ...  what a component may include of the others: a component
                                     ("engine", "proto") or one folder of it ("engine/core")
"""
import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+[<"]([^">]+)[">]')
SOURCES = (".h", ".cc")
# generated or foreign code the components include: the proto's generated headers
PROTO_PREFIX = "sabodem/v1/"


def read_rules(doc_path):
    text = open(doc_path, encoding="utf-8").read()
    m = re.search(r"^```layers\n(.*?)^```", text, re.S | re.M)
    if not m:
        sys.exit(f"check_layers: no ```layers block in {doc_path}")
    floors, allowed = {}, {}
    for n, raw in enumerate(m.group(1).splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if "->" in line:
            src, targets = (s.strip() for s in line.split("->", 1))
            allowed[src] = [t.strip() for t in targets.split(",") if t.strip() and t.strip() != "(nothing)"]
        elif ":" in line:
            comp, order = (s.strip() for s in line.split(":", 1))
            floors[comp] = {}
            for level, floor in enumerate(order.split("<")):
                for folder in floor.split():
                    floors[comp][folder] = level
        else:
            sys.exit(f"check_layers: {doc_path}, layers block line {n}: neither 'C: A < B' nor 'C -> D': {raw!r}")
    return floors, allowed


def where(rel, floors):
    """(component, folder) of a repository path, or None when no component holds it."""
    parts = rel.split("/")
    comp = parts[0]
    if comp not in floors:
        return None
    folder = parts[1] if len(parts) > 2 else "."
    return comp, folder


def resolve(inc, root, floors):
    """The repository path an include names, 'proto' for the generated API, or None (system)."""
    if inc.startswith(PROTO_PREFIX):
        return "proto"
    for candidate in (inc[len("sabodem/"):] if inc.startswith("sabodem/") else None, inc):
        if candidate and candidate.split("/")[0] in floors and os.path.isfile(os.path.join(root, candidate)):
            return candidate
    return None


def sources(root, floors):
    for comp in floors:
        base = os.path.join(root, comp)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = sorted(d for d in dirnames if d not in ("python", "examples", "completion"))
            for f in sorted(filenames):
                if f.endswith(SOURCES):
                    yield os.path.relpath(os.path.join(dirpath, f), root)


def module(rel):
    return os.path.splitext(rel)[0]


def cycles(edges):
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = [0]
    for start in sorted(edges):
        if start in index:
            continue
        work = [(start, iter(sorted(edges.get(start, ()))))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            v, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(edges.get(w, ())))))
                    advanced = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                scc = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    scc.append(w)
                    if w == v:
                        break
                if len(scc) > 1:
                    out.append(sorted(scc))
    return out


def check(root, doc, verbose=False):
    floors, allowed = read_rules(doc)
    problems, edges, arrows = [], {}, 0
    for rel in sources(root, floors):
        src = where(rel, floors)
        comp, folder = src
        if folder not in floors[comp]:
            problems.append(f"{rel}: folder {comp}/{folder} is on no floor of the layers block")
            continue
        for n, line in enumerate(open(os.path.join(root, rel), encoding="utf-8", errors="replace"), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = resolve(m.group(1), root, floors)
            if target is None:
                continue
            arrows += 1
            at = f"{rel}:{n}: #include \"{m.group(1)}\""
            if target == "proto":
                if "proto" not in allowed.get(comp, []):
                    problems.append(f"{at}: {comp} may not include the generated API (proto)")
                continue
            tcomp, tfolder = where(target, floors)
            if module(target) != module(rel):
                edges.setdefault(module(rel), set()).add(module(target))
            if tcomp != comp:
                ok = tcomp in allowed.get(comp, []) or f"{tcomp}/{tfolder}" in allowed.get(comp, [])
                if not ok:
                    problems.append(f"{at}: {comp} may not include {tcomp}/{tfolder} "
                                    f"({comp} -> {', '.join(allowed.get(comp, [])) or 'nothing'})")
                continue
            if tfolder not in floors[comp]:
                problems.append(f"{at}: folder {comp}/{tfolder} is on no floor of the layers block")
                continue
            a, b = floors[comp][folder], floors[comp][tfolder]
            if tfolder != folder and b > a:
                problems.append(f"{at}: an arrow up, {comp}/{folder} (floor {a}) to {comp}/{tfolder} (floor {b})")
            elif tfolder != folder and b == a:
                problems.append(f"{at}: sideways, {comp}/{folder} and {comp}/{tfolder} share floor {a}")
    for scc in cycles(edges):
        problems.append("a cycle between modules: " + " -> ".join(scc + [scc[0]]))
    if verbose or problems:
        for p in problems:
            print(p)
    print(f"check_layers: {arrows} includes between project files, {len(problems)} against "
          f"the layers of {os.path.relpath(doc, root)}")
    return 1 if problems else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    ap.add_argument("--root", default=here, help="the checkout (default: this script's)")
    ap.add_argument("--doc", help="the file with the layers block (default: ROOT/docs/architecture.md)")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    sys.exit(check(root, a.doc or os.path.join(root, "docs", "architecture.md"), a.verbose))


if __name__ == "__main__":
    main()
