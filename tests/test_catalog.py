"""``mbs models`` reads the built-in models' scenarios from their source: the same as importing
them, and without loading the engine."""

from __future__ import annotations

import subprocess
import sys

from mbs.app.registry import list_models, load_model, model_catalog


def test_the_catalog_read_from_source_equals_the_imported_models():
    catalog = model_catalog()
    assert [name for name, _, _ in catalog] == list_models()
    for name, doc, scenarios in catalog:
        module = load_model(name)
        assert doc == module.__doc__.strip().splitlines()[0]
        assert scenarios == module.SCENARIOS


def test_mbs_models_answers_without_numba_or_scipy():
    code = ("import sys; from mbs.app.cli import main; main(['models']); "
            "print('loaded:', 'numba' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "rotor_column:" in out and "nrel_5mw:" in out
    assert out.strip().endswith("loaded: False False")
