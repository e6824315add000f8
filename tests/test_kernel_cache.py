"""The kernels' cache directory follows the kernels' source: a changed kernel never runs from a
stale numba cache (numba keys a cached function by its own file only, not by the files of the
kernels it inlines)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import mbs
from mbs._kernel_cache import KERNEL_MODULES, kernel_source_hash

PACKAGE = Path(mbs.__file__).resolve().parent


def test_the_list_names_every_module_with_numba_code():
    """Read from the source: the modules that import numba or decorate with ``hot``."""
    markers = (b"from numba", b"import numba", b"@hot")
    found = {p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py")
             if p.name != "_kernel_cache.py" and any(m in p.read_bytes() for m in markers)}
    assert found == set(KERNEL_MODULES)


def test_the_hash_changes_with_a_kernel_and_not_with_other_code(tmp_path):
    root = tmp_path / "mbs"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__"))
    first = kernel_source_hash(root)
    cli = root / "app" / "cli.py"
    cli.write_text(cli.read_text() + "\n# an edit outside the kernels\n")
    assert kernel_source_hash(root) == first
    kernels = root / "flex" / "kernels.py"
    kernels.write_text(kernels.read_text() + "\n# an edit of a kernel module\n")
    assert kernel_source_hash(root) != first


def test_import_points_numba_at_a_directory_of_this_version(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "MBS_KERNEL_CACHE_SET"}
    env.pop("NUMBA_OPT", None)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    code = "import mbs, numba, os; print(numba.config.CACHE_DIR, int(numba.config.OPT))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    assert out == [str(tmp_path / "cache" / f"kernels-{kernel_source_hash(PACKAGE)}-o1"), "1"]
    env["NUMBA_OPT"] = "3"  # the user's choice wins, in a cache of its own
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    assert out[0].endswith("-o3") and out[1] == "3"
