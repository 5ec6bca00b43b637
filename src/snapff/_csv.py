"""CSV files of measured data (FRF, traces): reading their text as the readers need it (UTF-8
with an optional BOM, line numbers as an editor counts them, comments and blank lines left
out) and writing them atomically. Every failure is an InputError that names the file (and
the line)."""

from __future__ import annotations

import os
import re
import secrets
import stat
from pathlib import Path

from .errors import InputError, show

#: Only CR, LF and CRLF end a line (not the form feeds and separators str.splitlines knows),
#: so that line numbers are an editor's.
LINE_BREAK = re.compile(r"\r\n|\r|\n")


def content_lines(path, example_header: str) -> tuple[Path, list]:
    """(the path, [(line number, line)]) of the lines that are neither blank nor ``#`` comments.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    example_header : str
        A header line of the format, for the message when the file has none.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"path = {show(path)} is not a file name")
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:                         # a NUL in the name
        raise InputError(f"{show(str(path))} is not a file name: {exc}") from None
    try:
        text = data.decode("utf-8-sig")               # a BOM, as spreadsheets write, is fine
    except UnicodeDecodeError as exc:
        line = len(LINE_BREAK.split(data[:exc.start].decode("utf-8", "replace")))
        raise InputError(f"{p}: line {line}: not a text (UTF-8) file: byte {exc.start} "
                         f"(0x{data[exc.start]:02x}) cannot be decoded") from None
    content = [(i + 1, ln) for i, ln in enumerate(LINE_BREAK.split(text))
               if (start := ln.lstrip()) and start[0] != "#"]    # not blank, not a comment
    if not content:
        raise InputError(f"{p}: empty file: no header line ({example_header})")
    return p, content


def write_atomic(path, write) -> None:
    """Write a text file through ``write(file)``, atomically: under a temporary name beside
    the target, then moved into place (``os.replace``), so a failure leaves the target as it
    was and no temporary file. A new file gets 0o666 less the umask (as any new file; mkstemp
    would make it private); an existing target keeps its permissions; a symbolic link is
    written through.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    write : callable
        Called with the open text file (UTF-8, "\\n" line ends).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"path = {show(path)} is not a file name")
    try:
        target = Path(os.path.realpath(path))
    except ValueError as exc:
        raise InputError(f"{show(str(path))} is not a file name: {exc}") from None
    if target.is_dir():
        raise InputError(f"{path}: cannot write: it is a folder")
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        mode = None
    tmp = None
    try:
        for _ in range(100):
            tmp = target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp"
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
                break
            except FileExistsError:
                tmp = None
        else:
            raise FileExistsError(f"no free temporary name beside {target}")
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
