#!/usr/bin/env python3
"""The layer check catches what it is for: in a copy of the tree, each deliberately bad include
below must fail tools/check_layers.py with a message naming it, and the untouched copy must pass
(ctest tools.layer_check_catches_bad_includes)."""
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
CHECK = os.path.join(ROOT, "tools", "check_layers.py")

# (what, file to change, the line put after its first include, text the failure must hold)
BAD = [
    ("an arrow up in engine/", "engine/core/math.h", '#include "sabodem/engine/world/world.h"',
     "an arrow up, engine/core"),
    ("a stage beside another", "engine/flow/water_flow.cc", '#include "sabodem/engine/integrate/integrator.h"',
     "sideways, engine/flow and engine/integrate"),
    ("the engine reaching the server", "engine/scene/case_builder.cc",
     '#include "sabodem/server/case/case_mapping.h"', "engine may not include server/case"),
    ("the engine reaching the proto", "engine/core/result.cc", '#include "sabodem/v1/case.pb.h"',
     "engine may not include the generated API"),
    ("jobs reaching the executors", "server/jobs/job_manager.cc",
     '#include "sabodem/server/executors/local_executor.h"', "an arrow up, server/jobs"),
    ("the client reaching past engine/core", "client/cli_support.cc",
     '#include "sabodem/engine/world/world.h"', "client may not include engine/world"),
    ("a cycle inside one folder", "server/case/proto_json.cc", '#include "sabodem/server/case/case_mapping.h"',
     "a cycle between modules"),
]


def copy_tree(dst):
    for d in ("engine", "server", "client"):
        shutil.copytree(os.path.join(ROOT, d), os.path.join(dst, d),
                        ignore=shutil.ignore_patterns("python", "examples", "*.js", "*.css", "*.html"))
    os.makedirs(os.path.join(dst, "docs"))
    shutil.copy(os.path.join(ROOT, "docs", "architecture.md"), os.path.join(dst, "docs"))


def run(root):
    p = subprocess.run([sys.executable, CHECK, "--root", root], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def inject(path, line):
    text = open(path, encoding="utf-8").read().splitlines(keepends=True)
    at = next(i for i, l in enumerate(text) if l.startswith("#include"))
    text.insert(at + 1, line + "\n")
    open(path, "w", encoding="utf-8").write("".join(text))


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "clean")
        copy_tree(clean)
        rc, out = run(clean)
        if rc != 0:
            failures.append(f"the untouched tree fails:\n{out}")
        for what, rel, line, expect in BAD:
            tree = os.path.join(tmp, rel.replace("/", "_"))
            copy_tree(tree)
            inject(os.path.join(tree, rel), line)
            rc, out = run(tree)
            if rc == 0:
                failures.append(f"{what}: {rel} with {line} passes")
            elif expect not in out:
                failures.append(f"{what}: fails, but without '{expect}':\n{out}")
            else:
                print(f"caught: {what} ({out.splitlines()[0]})")
    for f in failures:
        print("FAIL:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
