"""``mbs.ground``: the short import path of :mod:`mbs.excitation.ground` (ground motion of
any model and its base loads).

Importing it gives that module itself (the module puts it in its own place in ``sys.modules``),
so ``from mbs.ground import ...`` and ``mbs.ground.NAME`` are the same objects as in
``mbs.excitation.ground``.
"""

import sys

from .excitation import ground as _module

sys.modules[__name__] = _module
