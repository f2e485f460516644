"""setuptools glue (the project's metadata is in pyproject.toml): build_py also generates the gRPC
stubs from proto/ into the built package (build_stubs.py), so they are never in the source tree;
setuptools' own build/ and *.egg-info go to a temporary directory, so a build from this
directory (pip install ./client/python) writes nothing into it."""
import atexit
import os
import shutil
import sys
import tempfile

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import build_stubs  # noqa: E402


class BuildPyWithStubs(build_py):
    """build_py, then the stubs: sabodem_client/_proto/ in the build directory."""

    def run(self):
        super().run()
        if not self.dry_run:
            build_stubs.generate(os.path.join(self.build_lib, build_stubs.PACKAGE))


_scratch = tempfile.mkdtemp(prefix="sabodem-client-build-")
atexit.register(shutil.rmtree, _scratch, True)

setup(
    cmdclass={"build_py": BuildPyWithStubs},
    options={"build": {"build_base": os.path.join(_scratch, "build")},
             "egg_info": {"egg_base": _scratch}},
)
