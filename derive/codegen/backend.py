"""The backend pattern, stated once: what the pipeline asks of every backend module.

A backend is a module of ``derive/codegen/`` (``numpy_backend``, ``casadi_backend``,
``c_backend``, ``equations_backend``) with four things:

- ``TEMPLATES``: ``(template, output pattern)`` pairs rendered once per model, the pattern
  formatted with ``model=<name>`` (e.g. ``("c/model.h.jinja", "c/{model}.h")``);
- ``PACKAGE_TEMPLATES``: ``(template, output path)`` pairs rendered once per derivation, with a
  :class:`~derive.pipeline.PackageSpec` (package files that need a template, e.g. the fast
  lane's C, whose dispatch table is written by loops);
- ``PACKAGE_FILES``: ``(source, output path)`` pairs copied once per derivation from
  ``derive/codegen/runtime/<source>`` (real, linted Python: the runtime helpers shared by the
  models of a backend), the stamp added to the docstring (:func:`~derive.codegen.render.stamped`);
- ``module_spec(model, lowered)``: the one frozen dataclass every template of ``TEMPLATES``
  receives as ``spec``, computed in Python from the model (:class:`ModelSpec`) and its lowered
  functions (:class:`Lowered`, after CSE). Templates only print what the spec holds.

:data:`BACKENDS` is the order in which the pipeline renders them. See
``derive/codegen/README.md`` for the flow and the steps to add a backend or a function kind.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from derive.codegen import c_backend, casadi_backend, equations_backend, numpy_backend
from derive.codegen.cse import Lowered
from derive.codegen.spec import ModelSpec


@runtime_checkable
class Backend(Protocol):
    """A code-generation backend (a module satisfying this protocol)."""

    TEMPLATES: tuple[tuple[str, str], ...]
    PACKAGE_TEMPLATES: tuple[tuple[str, str], ...]
    PACKAGE_FILES: tuple[tuple[str, str], ...]

    def module_spec(self, model: ModelSpec, lowered: tuple[Lowered, ...]) -> object:
        """The frozen spec that each template in ``TEMPLATES`` renders."""
        ...


BACKENDS: tuple[Backend, ...] = (numpy_backend, casadi_backend, c_backend, equations_backend)
