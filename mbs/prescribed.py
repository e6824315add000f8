"""``mbs.prescribed``: the short import path of :mod:`mbs.core.prescribed` (prescribed-motion laws).

Importing it gives that module itself (the module puts it in its own place in ``sys.modules``),
so ``from mbs.prescribed import ...`` and ``mbs.prescribed.NAME`` are the same objects as in
``mbs.core.prescribed``.
"""

import sys

from .core import prescribed as _module

sys.modules[__name__] = _module
