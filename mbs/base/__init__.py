"""The primitives every layer uses: errors, integer codes, the hot-kernel decorator, quaternions,
and the signatures of user functions. Imports nothing of ``mbs``."""
