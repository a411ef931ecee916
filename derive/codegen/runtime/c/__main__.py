"""``python -m generated.c``: compile (or load from the cache) every model's C backend."""

import importlib

from generated import MODELS
from generated.c import _build

for _name in MODELS:
    importlib.import_module(f"generated.c.{_name}")
    print(f"generated.c.{_name}: built")
_active, _reason = _build.fastcall_status()
print("generated.c fast lane: " + ("active" if _active else f"off ({_reason}); cffi serves all"))
