"""Where numba caches the engine's compiled kernels: a directory per version of the kernels'
source, so that a changed kernel is never run from a stale cache.

numba keys a cached function by the source file of that function only. A kernel that inlines
another one from a different file (the assembly inlines the flexible-body kernels) keeps the
machine code of the old callee after the callee's file changes — with a changed array layout
that would compute wrong numbers without a word. So the cache directory is
``<base>/kernels-<hash>-o<level>``, the hash taken over the contents of every module of
``mbs`` that defines numba code and ``<level>`` numba's optimization level (``NUMBA_OPT``,
default :data:`DEFAULT_OPT` here); ``<base>`` is ``NUMBA_CACHE_DIR`` when set, else the
user's cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``) ``/mbs/numba``. This runs when
``mbs`` is imported, before numba is; when numba was imported first, its configuration is left
as it is.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

#: numba's optimization level for the engine when ``NUMBA_OPT`` is not set (see :func:`configure`).
DEFAULT_OPT = 1
#: The modules of ``mbs`` that define numba code (relative to the package): the hash reads
#: these only, so that ``import mbs`` stays quick. ``tests/test_kernel_cache.py`` checks that
#: the list names every module that imports numba or decorates with ``hot``, and no other.
KERNEL_MODULES = (
    "base/jit.py", "base/signatures.py", "base/spatial.py", "base/views.py", "core/entry.py",
    "core/kernels.py",
    "core/kernels_aba.py", "core/kernels_assembly.py", "core/kernels_composite.py",
    "core/kernels_forces.py", "core/kernels_kinematics.py", "core/kernels_solve.py",
    "core/motion.py", "core/specialise.py", "flex/kernels.py", "solve/batch.py", "solve/chunk.py",
    "solve/explicit.py", "solve/genalpha.py",
)


def kernel_source_hash(root: Path, modules: tuple[str, ...] = KERNEL_MODULES) -> str:
    """The first 16 hex digits of the SHA-256 of the ``modules`` under ``root`` (their
    relative paths and contents, in order)."""
    digest = hashlib.sha256()
    for name in modules:
        digest.update(name.encode())
        digest.update((root / name).read_bytes())
    return digest.hexdigest()[:16]


def configure() -> None:
    """Point ``NUMBA_CACHE_DIR`` at the directory of this version of the kernels."""
    if "numba" in sys.modules or os.environ.get("MBS_KERNEL_CACHE_SET"):
        return
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                ".cache")
        base = os.path.join(home, "mbs", "numba")
    try:
        stamp = kernel_source_hash(Path(__file__).resolve().parent)
    except OSError:  # an unreadable installation: numba's own default
        return
    # LLVM's optimization level 1 instead of numba's default 3: the first run's compile takes
    # 14 % less (rotor_column 33.6 → 28.9 s cold on 2 cores), an evaluation 4–5 % more
    # (benchmarks/bench_compile.py); NUMBA_OPT set by the user wins (3 for the last 5 %)
    os.environ.setdefault("NUMBA_OPT", str(DEFAULT_OPT))
    opt = os.environ["NUMBA_OPT"]
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(base, f"kernels-{stamp}-o{opt}")
    # worker processes inherit the environment: they must not nest another level
    os.environ["MBS_KERNEL_CACHE_SET"] = "1"
