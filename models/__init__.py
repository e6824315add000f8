"""Model definitions: each module exposes ``build(**params)``, ``PARAMETERS`` and ``SCENARIOS``
(see :mod:`mbs.app.registry`)."""
