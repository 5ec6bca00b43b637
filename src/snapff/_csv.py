"""CSV files of measured data (FRF, traces): reading their text as the readers need it (UTF-8
with an optional BOM, line numbers as an editor counts them, comments and blank lines left
out). Every failure is an InputError that names the file (and the line). Writing is
``_output.write_file``'s."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from . import _core
from .checks import show
from .errors import InputError
from .memory import check_memory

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


def head_line(path) -> tuple[int, str, int] | None:
    """(line number, text, byte offset after it) of the file's first line that is neither
    blank nor a comment (the header), reading only as far as it; None if it cannot tell (a
    file it cannot read or decode there, or no such line): :func:`content_lines` then reads
    the whole file and names the fault.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    """
    try:
        with open(path, "rb") as f:
            data = b""
            while True:
                chunk = f.read(1 << 16)
                data += chunk
                pos, lineno = 0, 1
                for m in re.finditer(rb"\r\n|\r|\n", data):
                    if m.end() == len(data) and chunk and m.group() == b"\r":
                        break                           # perhaps CR LF across the read: read on
                    raw = data[pos:m.start()]
                    text = raw.decode("utf-8-sig" if pos == 0 else "utf-8")
                    if (start := text.lstrip()) and start[0] != "#":
                        return lineno, text, m.end()
                    pos, lineno = m.end(), lineno + 1
                if not chunk or len(data) > 1 << 24:     # no header in 16 MiB: let the slow path say
                    return None
    except (OSError, ValueError, UnicodeDecodeError):
        return None


def native_table(path, offset: int, ncol: int, what: str):
    """The data lines after ``offset`` as a float64 table of shape (ncol, rows), one
    contiguous row per column of the file, read by the core's binding (bindings/table.cpp)
    when every line is ``ncol`` plain decimal numbers; None
    otherwise (the line-by-line reader then reads the file and names any fault). The memory
    of the table is checked before it is allocated.

    Parameters
    ----------
    path : str or os.PathLike
    offset : int
        Byte offset of the first data line.
    ncol : int
        Values per line.
    what : str
        For the memory message ("the trace").
    """
    name = os.fsencode(path)
    rows = _core.table_rows(name, offset)
    if rows < 0:
        return None
    check_memory(f"{what} {os.fsdecode(name)}", rows * ncol)
    table = np.empty((ncol, rows))
    filled = _core.table_fill(name, offset, table)
    return None if filled < 0 else table[:, :filled]
