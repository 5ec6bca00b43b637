"""Output files that touch nothing but themselves.

Every file snapff writes (``write_trace``, ``write_frf``, the report, the command line's
``--csv``, ``--plot`` and ``--out`` folders) goes through this module, by these rules:

- A regular file, new or old, is written under a temporary name beside it and moved into
  place (``os.replace``): a reader sees the old file or the new one, never a part of one.
  An existing file keeps its permission bits; a new one gets 0o666 less the umask.
- A symbolic link is followed: the file it points to is written, the link stays a link.
- A FIFO or a character device (``/dev/null``, a terminal, ``/dev/stdout``, also when it is
  a shell redirection to a file) is written through, as a shell redirection would write
  it; it is never replaced. A FIFO with no reader is refused rather than waited for.
  Folders, block devices and sockets are refused.
- The files of one command are committed together (:class:`OutputSet`): every target is
  checked before anything is moved, and if a move fails those already moved are put back,
  so the old files stay as they were. A folder (:class:`OutputFolder`) is written into a
  hidden temporary folder beside it, then either moved into place (a new folder) or its
  files committed into the old one as a set.
- SIGINT and SIGTERM are held while files are moved, so a signal cannot leave half a set.

Every failure is an :class:`~snapff.InputError` that names the path as the user gave it.
"""

from __future__ import annotations

import contextlib
import io
import os
import secrets
import shutil
import signal
import sys
import stat
import tempfile
import threading
from pathlib import Path

from .checks import show
from .errors import InputError

__all__ = ["OutputSet", "OutputFolder", "write_file"]

_REFUSED = {stat.S_IFDIR: "a folder", stat.S_IFBLK: "a block device", stat.S_IFSOCK: "a socket"}


def _why(exc: BaseException) -> str:
    return getattr(exc, "strerror", None) or str(exc)


def _file_name(path, field: str = "path") -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"{field} = {show(path)} is not a file name")
    name = os.fspath(path)
    name = os.fsdecode(name) if isinstance(name, bytes) else name
    if name == "":
        raise InputError(f"{field} = '' is not a file name (it is empty)")
    if "\0" in name:
        raise InputError(f"{show(name)} is not a file name: it holds a NUL character")
    return name


def _through_proc(name: str) -> bool:
    """Whether ``name`` leads through /proc (``/dev/stdout`` -> ``/proc/self/fd/1``): the file
    of another open file description, written through, never replaced."""
    p = os.path.abspath(name)
    for _ in range(40):                           # the kernel's own limit on a link chain
        if os.path.realpath(os.path.dirname(p)).startswith("/proc/") or p.startswith("/proc/"):
            return True
        try:
            link = os.readlink(p)
        except OSError:
            return False
        p = os.path.normpath(os.path.join(os.path.dirname(p), link))
    return False


class _Target:
    """Where one output goes: ``real`` (the file a link points to) and whether it is written
    through (a FIFO, a device) rather than replaced. ``shown`` is the user's name for it."""

    def __init__(self, path, shown: str | None = None, field: str = "path"):
        name = _file_name(path, field)
        self.shown = name if shown is None else shown
        try:
            st = os.stat(name)                     # follows links
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise InputError(f"{self.shown}: cannot write: {_why(exc)}") from None
        kind = None if st is None else stat.S_IFMT(st.st_mode)
        if kind in _REFUSED:
            raise InputError(f"{self.shown}: cannot write: it is {_REFUSED[kind]}")
        if kind in (stat.S_IFIFO, stat.S_IFCHR) or (kind == stat.S_IFREG and _through_proc(name)):
            self.real, self.through, self.mode = Path(name), True, None
            return
        if kind not in (None, stat.S_IFREG):
            raise InputError(f"{self.shown}: cannot write: it is not a regular file, FIFO or device")
        self.real, self.through = Path(os.path.realpath(name)), False
        self.mode = None if st is None else stat.S_IMODE(st.st_mode)
        if not self.real.parent.is_dir():
            raise InputError(f"{self.shown}: cannot write: folder {self.real.parent} does not exist")

    def open_through(self):
        """The FIFO or device, open for writing (appending to a regular file behind /proc)."""
        flags = os.O_WRONLY | os.O_NONBLOCK | (os.O_APPEND if self.real.is_file() else 0)
        try:
            fd = os.open(self.real, flags)
        except OSError as exc:
            if exc.errno == 6:                     # ENXIO: a FIFO nobody reads
                raise InputError(f"{self.shown}: cannot write: it is a FIFO with no reader") from None
            raise InputError(f"{self.shown}: cannot write: {_why(exc)}") from None
        os.set_blocking(fd, True)
        return os.fdopen(fd, "wb")


def _temporary_beside(real: Path) -> Path:
    """A new, empty file of a free hidden name in ``real``'s folder (0o666 less the umask)."""
    for _ in range(100):
        tmp = real.parent / f".{real.name}.{secrets.token_hex(4)}.tmp"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {real}")


@contextlib.contextmanager
def signals_held():
    """SIGINT and SIGTERM wait inside the block; delivered after it (the first that came).

    They are deferred by Python handlers that record them, not by the thread's signal mask:
    the kernel gives a process's signal to any thread that does not block it, and once numpy's
    BLAS threads run, a mask on the main thread holds nothing (Python's handlers still run in
    the main thread, whichever thread took the signal)."""
    if threading.current_thread() is not threading.main_thread():
        yield                                      # signals go to the main thread anyway
        return
    pending = []

    def record(signum, _frame):
        pending.append(signum)

    old = {s: signal.signal(s, record) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        if pending:
            handler = old[pending[0]]
            if callable(handler):
                handler(pending[0], None)          # snapff_cli's, or Python's KeyboardInterrupt
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), pending[0])   # the default action, now


def pyplot_agg():
    """matplotlib.pyplot on the Agg backend, imported with SIGINT and SIGTERM held: an
    interruption inside the initialisation of matplotlib's C++ extension modules (pybind11)
    left them half made, and the interpreter then died at exit ("Fatal Python error:
    PyThreadState_Get", exit -6, in about 1 of 80 Ctrl-Cs 0.3 s into `snapff reproduce`).
    Held, the signal arrives right after the import and ends the command as any other."""
    with signals_held():
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    return plt


def _interrupted_already() -> None:
    """Raise the interruption the command's entry point (snapff_cli) recorded, if one came and
    was swallowed on the way (an extension module's import turns it into an ImportError, and
    an optional import falls back): nothing is committed then. Called with the signals held,
    so that none can arrive between this check and the files moving."""
    cli = sys.modules.get("snapff_cli")
    got = getattr(cli, "received", None) if cli is not None else None
    if got is not None:
        raise cli.Interrupted(got)


class _Staged:
    """One output written, waiting for the commit: in a temporary file beside its target
    (a regular file) or in an anonymous temporary file (a FIFO or device)."""

    def __init__(self, target: _Target, tmp: Path | None = None, spool=None):
        self.target, self.tmp, self.spool = target, tmp, spool

    def discard(self) -> None:
        if self.spool is not None:
            self.spool.close()
        if self.tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.tmp)


class OutputSet:
    """Files written together, whole or not at all (see the module's rules).

    ``declare`` each path first (checked, nothing written), ``write`` them, then ``commit``;
    used as a context manager, the set commits when the block ends without an exception
    and is discarded otherwise.
    """

    def __init__(self):
        self._targets: dict[str, _Target] = {}   # by the file written (links followed)
        self._declared: dict[str, _Target] = {}  # by the name given to declare
        self._staged: list[_Staged] = []

    def declare(self, path, shown: str | None = None, field: str = "path") -> _Target:
        """Check that ``path`` can be written (nothing is written yet)."""
        t = _Target(path, shown, field)
        key = str(t.real)
        if key in self._targets and not t.through:
            raise InputError(f"{t.shown}: given twice (as {self._targets[key].shown} too)")
        self._targets[key] = t
        self._declared[os.fspath(path)] = t
        return t

    def write(self, path, write, *, text: bool = True, shown: str | None = None) -> None:
        """Write the output ``path`` through ``write(file)`` (a UTF-8 text file with "\\n" line
        ends, or a binary one with ``text=False``); it appears at :meth:`commit`."""
        name = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
        t = self._declared.get(name) or _Target(path, shown)   # declared: checked already, not again
        try:
            if t.through:
                staged = _Staged(t, spool=tempfile.TemporaryFile())
                f = staged.spool
            else:
                staged = _Staged(t, tmp=_temporary_beside(t.real))
                f = open(staged.tmp, "wb")
            self._staged.append(staged)
            with contextlib.ExitStack() as stack:
                if staged.tmp is not None:
                    stack.enter_context(f)
                out = io.TextIOWrapper(f, encoding="utf-8", newline="\n", write_through=True) if text else f
                write(out)
                out.flush()
                if text:
                    out.detach()
                if staged.tmp is not None:
                    os.fsync(f.fileno())
            if t.mode is not None:
                os.chmod(staged.tmp, t.mode)
        except OSError as exc:
            raise InputError(f"{t.shown}: cannot write: {_why(exc)}") from None

    def adopt(self, written: Path, path, shown: str) -> None:
        """Take a file already written at ``written`` as the output ``path``."""
        t = self.declare(path, shown)
        if t.through:
            spool = tempfile.TemporaryFile()
            with open(written, "rb") as f:
                shutil.copyfileobj(f, spool)
            self._staged.append(_Staged(t, spool=spool))
            return
        try:
            tmp = _temporary_beside(t.real)
            self._staged.append(_Staged(t, tmp=tmp))
            try:
                os.replace(written, tmp)           # the same file system: a rename
            except OSError:
                shutil.copyfile(written, tmp)      # another one (a link out of the folder)
            if t.mode is not None:
                os.chmod(tmp, t.mode)
        except OSError as exc:
            raise InputError(f"{t.shown}: cannot write: {_why(exc)}") from None

    def commit(self) -> None:
        """Move every written file into place: FIFOs and devices first (written through;
        a failure there leaves every regular file as it was), then the regular files, each
        with a way back until the last is in place."""
        staged, self._staged = self._staged, []
        try:
            with signals_held():
                _interrupted_already()
                for s in staged:
                    if s.target.through:
                        s.spool.seek(0)
                        try:
                            with s.target.open_through() as dev:
                                shutil.copyfileobj(s.spool, dev)
                        except OSError as exc:
                            raise InputError(f"{s.target.shown}: cannot write: {_why(exc)}") from None
                _replace_all([s for s in staged if not s.target.through])
        finally:
            for s in staged:
                s.discard()

    def discard(self) -> None:
        for s in self._staged:
            s.discard()
        self._staged = []

    def __enter__(self):
        return self

    def __exit__(self, kind, *_):
        if kind is None:
            self.commit()
        self.discard()


def _replace_all(staged) -> None:
    """os.replace each staged file onto its target; if one fails, put back those moved."""
    keep = len(staged) > 1
    moved = []                                     # (staged, backup or None if it was new)
    try:
        for s in staged:
            backup = _backup(s.target.real) if keep else None
            try:
                os.replace(s.tmp, s.target.real)
            except BaseException:
                if backup is not None:
                    os.unlink(backup)
                raise
            moved.append((s, backup))
            s.tmp = None
    except OSError as exc:
        failed = s
        for done, backup in reversed(moved):
            with contextlib.suppress(OSError):
                if backup is not None:
                    os.replace(backup, done.target.real)
                else:
                    os.unlink(done.target.real)
        undone = "; nothing was changed" if keep else ""
        raise InputError(f"{failed.target.shown}: cannot write: {_why(exc)}{undone}") from None
    for _, backup in moved:
        if backup is not None:
            with contextlib.suppress(OSError):
                os.unlink(backup)


def _backup(real: Path) -> Path | None:
    """A second name (a hard link, else a copy) of the file at ``real`` before it is replaced;
    None if there is none."""
    if not real.exists():
        return None
    for _ in range(100):
        backup = real.parent / f".{real.name}.{secrets.token_hex(4)}.old"
        try:
            os.link(real, backup)
            return backup
        except FileExistsError:
            continue
        except OSError:                            # no hard links here: a copy
            shutil.copy2(real, backup)
            return backup
    raise FileExistsError(f"no free temporary name beside {real}")


def write_file(path, write, *, text: bool = True) -> None:
    """Write one file by the module's rules (see :meth:`OutputSet.write`)."""
    with OutputSet() as out:
        out.declare(path)
        out.write(path, write, text=text)


class OutputFolder:
    """A folder of outputs written whole or not at all.

    The files go into a hidden temporary folder beside it (:meth:`path`); at the commit it
    becomes the folder (a new one), or its files replace those of the same names in the old
    one as an :class:`OutputSet` (other files in it stay). On failure nothing of it remains.
    The file system's root and the empty name are refused.
    """

    def __init__(self, path, field: str = "--out"):
        name = _file_name(path, field)
        self.shown = name
        real = Path(os.path.realpath(name))
        if real == Path(real.anchor):
            raise InputError(f"{field} = {name!r} is the root of the file system: give a folder of its own")
        if real.exists() and not real.is_dir():
            raise InputError(f"cannot write into {name}: it is a file")
        if not real.parent.is_dir():
            raise InputError(f"cannot write into {name}: folder {real.parent} does not exist")
        self.real = real
        try:
            self.tmp = Path(tempfile.mkdtemp(dir=real.parent, prefix=f".{real.name}."))
        except OSError as exc:
            raise InputError(f"cannot write into {name}: {_why(exc)}") from None

    def path(self, name: str) -> Path:
        """Where to write the file ``name`` now (in the temporary folder)."""
        return self.tmp / name

    def commit(self) -> None:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.tmp, 0o777 & ~umask)         # mkdtemp makes 0700
        with signals_held():
            _interrupted_already()
        if not self.real.exists():
            with signals_held():
                try:
                    os.rename(self.tmp, self.real)
                    return
                except OSError:
                    if not self.real.is_dir():     # made meanwhile: go on as an old folder
                        raise
        files = OutputSet()
        try:
            for item in sorted(self.tmp.iterdir()):
                files.adopt(item, self.real / item.name, shown=os.path.join(self.shown, item.name))
            files.commit()
        finally:
            files.discard()

    def discard(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, _tb):
        try:
            if kind is None:
                self.commit()
            elif issubclass(kind, OSError) and exc.filename is not None:
                # a file of the block that could not be written: named by the user's path, not the
                # temporary folder's (which is gone when this message is read)
                where = os.path.relpath(os.fsdecode(exc.filename), self.tmp)
                shown = self.shown if where == "." or where.startswith("..") else os.path.join(self.shown, where)
                raise InputError(f"cannot write {shown}: {_why(exc)}") from None
        except OSError as err:
            raise InputError(f"cannot write into {self.shown}: {_why(err)}") from None
        finally:
            self.discard()
