"""``mbs.fem``: the short import path of :mod:`mbs.flex.fem` (beam finite elements and modal
reduction).

Importing it gives that module itself (the module puts it in its own place in ``sys.modules``),
so ``from mbs.fem import ...`` and ``mbs.fem.NAME`` are the same objects as in
``mbs.flex.fem``.
"""

import sys

from .flex import fem as _module

sys.modules[__name__] = _module
