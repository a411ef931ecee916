"""legdyn's generated code: ``generated.numpy``, ``generated.casadi``, ``generated.c``.

``MODELS`` lists the models whose modules are here.
"""

import pkgutil
from pathlib import Path

MODELS = tuple(
    sorted(
        m.name
        for m in pkgutil.iter_modules([str(Path(__file__).parent / "numpy")])
        if not m.name.startswith("_")
    )
)
