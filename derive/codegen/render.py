"""Strict Jinja rendering and the formatters run after it (STYLE.md §4-6)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from functools import cache
from pathlib import Path

import jinja2

ROOT = Path(__file__).resolve().parents[2]
TEMPLATES = ROOT / "templates"
RUNTIME = Path(__file__).resolve().parent / "runtime"
"""Real Python sources of the generated packages' runtime (``generated/`` mirrored), which
the pipeline copies with the stamp: see :func:`stamped`."""


@cache
def environment() -> jinja2.Environment:
    """The one Jinja environment: StrictUndefined, trimmed blocks, kept trailing newline."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


def render(template: str, spec: object) -> str:
    """Render ``templates/<template>`` with one spec object (named ``spec``)."""
    return environment().get_template(template).render(spec=spec, template=template)


def stamped(source: str, stamp: str) -> str:
    """The text of ``derive/codegen/runtime/<source>`` with ``stamp`` as the second paragraph
    of its module docstring (a one-line docstring becomes two paragraphs).

    Raises ``ValueError`` naming the file unless it is Python that opens with a docstring.
    """
    path = RUNTIME / source
    text = path.read_text(encoding="utf-8")
    first, _, rest = text.partition("\n")
    if path.suffix != ".py" or not first.startswith('"""') or len(first) < 4:
        raise ValueError(f"{path}: expected a Python file opening with a docstring line")
    line = f"{stamp}; source derive/codegen/runtime/{source}."
    if first.endswith('"""') and len(first) > 6:  # one-line docstring
        return f'{first[:-3]}\n\n{line}\n"""\n{rest}'
    if rest.startswith('"""'):
        return f"{first}\n\n{line}\n{rest}"
    if not rest.startswith("\n"):
        raise ValueError(f"{path}: the docstring's first line must be followed by a blank line")
    return f"{first}\n\n{line}\n{rest}"


def _tool(name: str) -> str:
    """A formatter from the project's environment (next to the running Python) or PATH."""
    local = Path(sys.executable).parent / name
    found = str(local) if local.exists() else shutil.which(name)
    if not found:
        raise RuntimeError(f"formatter {name!r} not found: install the project's dev extras")
    return found


def format_python(paths: list[Path]) -> None:
    """ruff format (the pinned version, the project's pyproject settings)."""
    if paths:
        subprocess.run(
            [
                _tool("ruff"),
                "format",
                "--quiet",
                "--config",
                str(ROOT / "pyproject.toml"),
                *map(str, paths),
            ],
            check=True,
        )


def format_c(paths: list[Path]) -> None:
    """clang-format (the pinned version, the project's .clang-format)."""
    if paths:
        style = f"file:{ROOT / '.clang-format'}"
        subprocess.run(
            [_tool("clang-format"), "-i", f"--style={style}", *map(str, paths)], check=True
        )
