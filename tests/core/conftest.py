"""Test helpers for ``core``: registers ``reference.py`` as the module ``core_reference``.

Pytest runs with ``--import-mode=importlib``, so sibling modules of the tests are not on
``sys.path``. The independent references are loaded here, under a name that cannot clash
with helpers of other test packages, before any test module of this folder is imported.
"""

import importlib.util
import sys
from pathlib import Path

_NAME = "core_reference"

if _NAME not in sys.modules:
    _spec = importlib.util.spec_from_file_location(_NAME, Path(__file__).with_name("reference.py"))
    _module = importlib.util.module_from_spec(_spec)
    sys.modules[_NAME] = _module
    _spec.loader.exec_module(_module)
