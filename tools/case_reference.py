#!/usr/bin/env python3
"""docs/case-reference.md from proto/sabodem/v1/case.proto: every message of a case file, each
field with its type, its default (the comment beside it) and the comment lines above it.

    tools/case_reference.py            write docs/case-reference.md
    tools/case_reference.py --check    exit 1 when docs/case-reference.md differs (ctest)
"""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
PROTO = os.path.join(ROOT, "proto", "sabodem", "v1", "case.proto")
DOC = os.path.join(ROOT, "docs", "case-reference.md")

FIELD = re.compile(r"^\s*(optional\s+|repeated\s+)?([A-Za-z0-9_.]+)\s+([a-z0-9_]+)\s*=\s*(\d+);\s*(//\s*(.*))?$")
ENUM_VALUE = re.compile(r"^\s*([A-Z0-9_]+)\s*=\s*(\d+);\s*(//\s*(.*))?$")


def parse(text):
    blocks, stack, pending = [], [], []
    trailing = None  # (the item, the column of its trailing comment): continuation lines
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("//") and trailing and line.index("//") == trailing[1]:
            key = "default" if "default" in trailing[0] else "doc"
            trailing[0][key] = (trailing[0][key] + " " + s[2:].strip()).strip()
            continue
        trailing = None
        m = re.match(r"^(message|enum)\s+(\w+)\s*\{", s)
        if m:
            block = {"kind": m.group(1), "name": m.group(2), "doc": " ".join(pending), "items": []}
            blocks.append(block)
            stack.append(block)
            pending = []
            continue
        if s == "}" and stack:
            stack.pop()
            pending = []
            continue
        if s.startswith("//"):
            pending.append(s[2:].strip())
            continue
        if not s:
            pending = []
            continue
        if not stack:
            pending = []
            continue
        block = stack[-1]
        m = FIELD.match(line) if block["kind"] == "message" else ENUM_VALUE.match(line)
        if m and block["kind"] == "message":
            label = (m.group(1) or "").strip()
            block["items"].append({"name": m.group(3), "type": ("repeated " if label == "repeated" else "") + m.group(2),
                                   "default": m.group(6) or "", "doc": " ".join(pending)})
        elif m:
            block["items"].append({"name": m.group(1), "number": m.group(2), "doc": " ".join(
                pending + ([m.group(4)] if m.group(4) else []))})
        if m and "//" in line:
            trailing = (block["items"][-1], line.index("//"))
        pending = []
    return blocks


def cell(text):
    return text.replace("|", "\\|").strip()


def render(blocks):
    out = ["# Case file reference",
           "",
           "Generated from `proto/sabodem/v1/case.proto` by `tools/case_reference.py` (ctest",
           "`docs.case_reference_is_current` fails when the two differ). A case file is the proto3 JSON",
           "of `Case`: field names as below, absent fields take the default (the paper's 1/40 flume).",
           "Ranges and relations: `sabodem schema`, `sabodem validate`. A guide: docs/cases.md.",
           ""]
    for b in blocks:
        out.append(f"## {b['name']}" + (" (enum)" if b["kind"] == "enum" else ""))
        out.append("")
        if b["doc"]:
            out.append(b["doc"])
            out.append("")
        if b["kind"] == "message":
            out.append("| field | type | default / meaning | notes |")
            out.append("|---|---|---|---|")
            for f in b["items"]:
                out.append(f"| `{f['name']}` | {cell(f['type'])} | {cell(f['default'])} | {cell(f['doc'])} |")
        else:
            out.append("| value | meaning |")
            out.append("|---|---|")
            for v in b["items"]:
                out.append(f"| `{v['name']}` | {cell(v['doc'])} |")
        out.append("")
    return "\n".join(out)


def main():
    with open(PROTO) as f:
        doc = render(parse(f.read()))
    if "--check" in sys.argv:
        try:
            with open(DOC) as f:
                current = f.read()
        except FileNotFoundError:
            current = ""
        if current != doc:
            sys.stderr.write("docs/case-reference.md is not what case.proto says: run "
                             "tools/case_reference.py and commit the result\n")
            return 1
        print("docs/case-reference.md: current")
        return 0
    with open(DOC, "w") as f:
        f.write(doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
