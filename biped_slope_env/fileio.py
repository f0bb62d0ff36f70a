"""Files written so that a crash never leaves half of one: a temporary file, then a rename.

``atomic_path`` is the one pattern; every writer of the project (results, plots, videos, SB3
models and VecNormalize statistics) goes through it, text by ``atomic_write_text`` and figures
by ``save_figure``.
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import tempfile
from collections.abc import Iterator

__all__ = ["atomic_path", "atomic_write_text", "save_figure", "yaml_error_text"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = "") -> Iterator[pathlib.Path]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` when the block ends.

    If the block raises, the temporary file is removed and ``path`` is left as it was.
    ``suffix`` keeps an extension that a writer insists on (``model.save`` adds ``.zip`` to a
    name without it; imageio picks the format from it).
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    tmp = pathlib.Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp makes it private; results are for sharing
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def save_figure(fig, path: str | os.PathLike, dpi: int = 110) -> pathlib.Path:
    """``fig.savefig`` (a matplotlib figure; the format from the name) through ``atomic_path``."""
    path = pathlib.Path(path)
    with atomic_path(path, suffix=path.suffix) as tmp:
        fig.savefig(tmp, dpi=dpi)
    return path


def yaml_error_text(e: Exception) -> str:
    """A YAML error in one line, with its line and column (1-based) where YAML gives them."""
    mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
    what = getattr(e, "problem", None) or str(e).splitlines()[0]
    if mark is None:
        return what
    return f"line {mark.line + 1}, column {mark.column + 1}: {what}"
