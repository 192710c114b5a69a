"""Writing a file the user will read, whole or not at all (INTERFACE.md
section 3: the certificate, reports, pictures and plans the command writes).

A regular file is replaced atomically (a temporary file beside it, then a
rename), with the mode a new file would have or the one it replaces; a
symbolic link keeps pointing at the file it names, which is the one written;
a device or pipe (``/dev/stdout``, ``/dev/null``) is written into, never
replaced by a file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_text_atomically"]


def write_text_atomically(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` (module docstring)."""
    target = Path(path)
    if target.exists() and not target.is_file():
        with open(target, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)
        return
    if target.is_symlink():
        target = target.resolve()
    parent = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=parent)
    try:
        # mkstemp makes the file private (0600): give it the mode a new file
        # would have, or keep the mode of the file it replaces
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, target.stat().st_mode & 0o777 if target.exists() else 0o666 & ~umask)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
