#!/usr/bin/python3
"""Generates the gRPC stubs of sabodem_client from the repository's proto/ at build time.

The stubs are never committed: `pip install` runs this through setup.py (build_py), and

    python3 client/python/build_stubs.py --out DIR

builds an importable copy of the package without pip (DIR/sabodem_client, stubs included; then
PYTHONPATH=DIR). Neither writes into the source tree.

Inputs (the same include paths as the C++ build, proto/CMakeLists.txt):
  - proto/sabodem/v1/{case,service}.proto: $SABODEM_PROTO_DIR, else ../../proto beside this file
  - google/rpc/{status,error_details}.proto (the rich error model): $SABODEM_GOOGLEAPIS_PROTO_DIR,
    else Debian's golang-github-gogo-googleapis-dev (/usr/share/gocode/src/github.com/gogo/googleapis)
Compiler: Debian's protoc with grpc_python_plugin (protobuf-compiler, protobuf-compiler-grpc);
without them `python3 -m grpc_tools.protoc` if its protoc is 3.15 or newer (Debian 12's
python3-grpc-tools 1.14 bundles protoc 3.5.1, which refuses proto3 `optional`: case.proto has it).

The generated modules go to sabodem_client/_proto/ with their imports made package-relative
(`from sabodem_client._proto.sabodem.v1 import ...`), so they never claim the top-level names
`sabodem` or `google.rpc`.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = "sabodem_client"
SABODEM_PROTOS = ["sabodem/v1/case.proto", "sabodem/v1/service.proto"]
RPC_PROTOS = ["google/rpc/status.proto", "google/rpc/error_details.proto"]
GOOGLEAPIS_DEFAULT = "/usr/share/gocode/src/github.com/gogo/googleapis"


class BuildError(RuntimeError):
    pass


def proto_dir():
    d = os.environ.get("SABODEM_PROTO_DIR") or os.path.normpath(os.path.join(HERE, "..", "..", "proto"))
    if not os.path.isfile(os.path.join(d, SABODEM_PROTOS[1])):
        raise BuildError(f"{SABODEM_PROTOS[1]} not found in {d}: build from a sabodem checkout "
                         "(client/python beside proto/) or set SABODEM_PROTO_DIR")
    return d


def googleapis_dir():
    d = os.environ.get("SABODEM_GOOGLEAPIS_PROTO_DIR") or GOOGLEAPIS_DEFAULT
    if not os.path.isfile(os.path.join(d, RPC_PROTOS[1])):
        raise BuildError(f"{RPC_PROTOS[1]} not found in {d}: install Debian's "
                         "golang-github-gogo-googleapis-dev or set SABODEM_GOOGLEAPIS_PROTO_DIR")
    return d


def _compilers():
    """Command prefixes to try, best first."""
    out = []
    protoc = shutil.which("protoc")
    plugin = shutil.which("grpc_python_plugin") or (
        "/usr/bin/grpc_python_plugin" if os.access("/usr/bin/grpc_python_plugin", os.X_OK) else None)
    if protoc and plugin:
        out.append(("protoc + grpc_python_plugin",
                    [protoc, f"--plugin=protoc-gen-grpc_python={plugin}"]))
    try:
        import grpc_tools  # noqa: F401
        from importlib import resources
        include = str(resources.files("grpc_tools") / "_proto")
        out.append(("grpc_tools.protoc", [sys.executable, "-m", "grpc_tools.protoc", f"-I{include}"]))
    except Exception:  # absent, or too old for importlib.resources
        pass
    return out


_IMPORT = re.compile(r"^(\s*)from (sabodem\.v1|google\.rpc) import ", re.M)


def generate(package_dir):
    """Writes the stubs into package_dir/_proto (package_dir: a built sabodem_client); returns
    the files written."""
    sources = proto_dir()
    googleapis = googleapis_dir()
    compilers = _compilers()
    if not compilers:
        raise BuildError("no protobuf compiler: install Debian's protobuf-compiler and "
                         "protobuf-compiler-grpc (protoc, grpc_python_plugin)")
    errors = []
    with tempfile.TemporaryDirectory(prefix="sabodem-stubs-") as tmp:
        for name, cmd in compilers:
            full = cmd + [f"-I{sources}", f"-I{googleapis}", f"--python_out={tmp}",
                          f"--grpc_python_out={tmp}"] + SABODEM_PROTOS + RPC_PROTOS
            p = subprocess.run(full, capture_output=True, text=True)
            if p.returncode == 0:
                break
            errors.append(f"{name}: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}")
        else:
            raise BuildError("could not compile the protos:\n  " + "\n  ".join(errors))
        target = os.path.join(package_dir, "_proto")
        written = []
        for root, _, files in os.walk(tmp):
            rel = os.path.relpath(root, tmp)
            dest = os.path.normpath(os.path.join(target, rel))
            os.makedirs(dest, exist_ok=True)
            for f in sorted(files):
                if not f.endswith(".py"):
                    continue
                with open(os.path.join(root, f)) as fh:
                    text = fh.read()
                text = _IMPORT.sub(rf"\1from {PACKAGE}._proto.\2 import ", text)
                path = os.path.join(dest, f)
                with open(path, "w") as fh:
                    fh.write(text)
                written.append(path)
        # every directory a regular package (grpc_python_out writes no __init__.py)
        for root, _, _ in os.walk(target):
            init = os.path.join(root, "__init__.py")
            if not os.path.exists(init):
                with open(init, "w") as fh:
                    fh.write("# generated by client/python/build_stubs.py: do not edit\n")
                written.append(init)
    return written


def build(out_dir):
    """An importable sabodem_client in out_dir (a copy of the sources plus the stubs), for use
    without installation: sys.path.insert(0, out_dir). Returns out_dir/sabodem_client."""
    src = os.path.join(HERE, PACKAGE)
    dest = os.path.join(out_dir, PACKAGE)
    if os.path.exists(dest):
        shutil.rmtree(dest)
    shutil.copytree(src, dest, ignore=shutil.ignore_patterns("__pycache__", "_proto", "*.pyc"))
    generate(dest)
    return dest


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="directory to build the package into (PYTHONPATH)")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    try:
        dest = build(os.path.abspath(args.out))
    except BuildError as e:
        print(f"build_stubs.py: {e}", file=sys.stderr)
        return 1
    print(dest)
    return 0


if __name__ == "__main__":
    sys.exit(main())
