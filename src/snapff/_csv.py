"""CSV files of measured data (FRF, traces): reading their text as the readers need it (UTF-8
with an optional BOM, line numbers as an editor counts them, comments and blank lines left
out). Every failure is an InputError that names the file (and the line). Writing is
``_output.write_file``'s."""

from __future__ import annotations

import os
import re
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
