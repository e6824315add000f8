"""``mbs.flexible``: the short import path of :mod:`mbs.flex.flexible` (modally reduced
flexible bodies).

Importing it gives that module itself (the module puts it in its own place in ``sys.modules``),
so ``from mbs.flexible import ...`` and ``mbs.flexible.NAME`` are the same objects as in
``mbs.flex.flexible``.
"""

import sys

from .flex import flexible as _module

sys.modules[__name__] = _module
