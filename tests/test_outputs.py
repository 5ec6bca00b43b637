"""Outputs touch nothing but themselves: regular files replaced atomically, links followed,
FIFOs and devices written through (never replaced), folders whole or not at all, and an
interrupted command leaves nothing behind and never exits 0."""
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import snapff
from snapff import _output
from snapff.cli import main

ROOT = Path(__file__).resolve().parents[1]
AXIS_FILE = str(ROOT / "examples" / "xy_table.toml")
PLAN = ["plan", "--distance", "0.01", "--v-max", "0.5", "--a-max", "10", "--ts", "0.00025"]


def small_trace():
    t = np.arange(50) * 1e-3
    return snapff.Trace(t, np.sin(t), 1e-9 * np.cos(t))


def hidden(folder: Path) -> list:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def command():
    """The console script (its signal handlers run before snapff is imported)."""
    script = Path(sys.executable).parent / "snapff"
    return [str(script)] if script.exists() else [sys.executable, "-c",
                                                   "import sys, snapff_cli; sys.exit(snapff_cli.main())"]


# -- single files ---------------------------------------------------------------------

def test_a_symlink_is_followed_and_stays_a_link(tmp_path):
    real = tmp_path / "real.csv"
    real.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    snapff.write_trace(link, small_trace())
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert snapff.read_trace(real).error[3] == small_trace().error[3]
    assert main(PLAN + ["--csv", str(link), "--plot", str(tmp_path / "p.png")]) == 0
    assert link.is_symlink() and real.read_text().startswith("t [s],pos [m]")
    assert hidden(tmp_path) == []


def test_a_dangling_symlink_makes_its_target(tmp_path):
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "new.csv")
    snapff.write_frf(link, snapff.FRF(np.arange(1.0, 9.0), np.ones(8) + 1j))
    assert link.is_symlink() and (tmp_path / "new.csv").is_file()


def _read_fifo(fd, got, deadline):
    """Read what a writer writes into the FIFO open at ``fd``, until it closes it."""
    import select

    while time.monotonic() < deadline:
        if select.select([fd], [], [], 0.05)[0]:
            chunk = os.read(fd, 1 << 16)
            if chunk:
                got.append(chunk)
            elif got:
                break                                 # the writer closed it
    os.close(fd)


def test_a_fifo_is_written_through_never_replaced(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)   # a reader, before the writer comes
    reader = threading.Thread(target=_read_fifo, args=(fd, got, time.monotonic() + 60))
    reader.start()
    rc = main(PLAN + ["--csv", str(fifo)])
    reader.join(70)
    assert rc == 0
    assert b"".join(got).decode().startswith("t [s],pos [m]")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert hidden(tmp_path) == []


def test_a_fifo_without_reader_is_refused_not_waited_for(tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(snapff.InputError, match="pipe: cannot write: it is a FIFO with no reader"):
        snapff.write_trace(fifo, small_trace())
    assert main(PLAN + ["--csv", str(fifo)]) == 2
    assert "it is a FIFO with no reader" in capsys.readouterr().err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert hidden(tmp_path) == []


@pytest.fixture
def full_device(tmp_path):
    """A private copy of /dev/full's node (1, 7): writes to it fail with ENOSPC."""
    node = tmp_path / "full"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("making a device node needs root")
    return node


def test_a_full_device_is_a_clear_error_and_stays_a_device(full_device, capsys):
    rc = main(PLAN + ["--csv", str(full_device)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert f"{full_device}: cannot write: No space left on device" in err[0]
    assert stat.S_ISCHR(os.lstat(full_device).st_mode)
    with pytest.raises(snapff.InputError, match="No space left on device"):
        snapff.write_trace(full_device, small_trace())
    assert stat.S_ISCHR(os.lstat(full_device).st_mode)


def test_a_full_device_leaves_the_other_output_as_it_was(full_device, tmp_path):
    png = tmp_path / "old.png"
    png.write_bytes(b"old")
    assert main(PLAN + ["--csv", str(full_device), "--plot", str(png)]) == 2
    assert png.read_bytes() == b"old"
    assert hidden(tmp_path) == []


def test_dev_stdout_is_written_through():
    proc = subprocess.run(command() + PLAN + ["--csv", "/dev/stdout"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "t [s],pos [m],vel [m/s]" in proc.stdout
    assert os.path.islink("/dev/stdout") or not os.path.exists("/dev/stdout") or \
        stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_dev_null_is_written_through():
    snapff.write_trace("/dev/null", small_trace())
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)


@pytest.mark.parametrize("make, what", [
    (lambda p: p.mkdir(), "it is a folder"),
])
def test_what_cannot_be_a_file_is_refused(tmp_path, make, what):
    target = tmp_path / "x.csv"
    make(target)
    with pytest.raises(snapff.InputError, match=what):
        snapff.write_trace(target, small_trace())


def test_a_socket_is_refused(tmp_path):
    import socket

    path = tmp_path / "s"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
        with pytest.raises(snapff.InputError, match="s: cannot write: it is a socket"):
            snapff.write_trace(path, small_trace())
        assert stat.S_ISSOCK(os.lstat(path).st_mode)


def test_an_existing_file_keeps_its_permissions(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old")
    os.chmod(target, 0o640)
    snapff.write_trace(target, small_trace())
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640


# -- folders --------------------------------------------------------------------------

def test_a_folder_is_whole_or_not_at_all_when_one_file_cannot_be_replaced(tmp_path, capsys):
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "compare.png").write_bytes(b"old png")
    (out / "traces.csv").mkdir()                      # cannot become a file
    rc = main(["compare", AXIS_FILE, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert f"{out / 'traces.csv'}: cannot write: it is a folder" in err[0]
    assert (out / "compare.png").read_bytes() == b"old png"
    assert hidden(tmp_path) == [] and hidden(out) == []


def test_a_failed_move_puts_back_what_was_moved(tmp_path, monkeypatch):
    out = tmp_path / "rep"
    out.mkdir()
    for name in ("a.txt", "b.txt", "c.txt"):
        (out / name).write_text(f"old {name}")
    (out / "mine.txt").write_text("the user's")
    real_replace = os.replace

    def failing(src, dst):
        if Path(dst).name == "c.txt":
            raise PermissionError(1, "Operation not permitted")
        return real_replace(src, dst)

    monkeypatch.setattr(_output.os, "replace", failing)
    with pytest.raises(snapff.InputError) as exc:
        with _output.OutputFolder(out) as folder:
            for name in ("a.txt", "b.txt", "c.txt"):
                folder.path(name).write_text(f"new {name}")
    assert str(exc.value) == f"{out / 'c.txt'}: cannot write: Operation not permitted; nothing was changed"
    assert [(out / n).read_text() for n in ("a.txt", "b.txt", "c.txt", "mine.txt")] == \
        ["old a.txt", "old b.txt", "old c.txt", "the user's"]
    assert hidden(out) == [] and hidden(tmp_path) == []


def test_a_folder_replaces_its_files_and_keeps_the_others(tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "a.txt").write_text("old")
    (out / "mine.txt").write_text("the user's")
    with _output.OutputFolder(out) as folder:
        folder.path("a.txt").write_text("new")
    assert (out / "a.txt").read_text() == "new" and (out / "mine.txt").read_text() == "the user's"
    assert hidden(out) == [] and hidden(tmp_path) == []


@pytest.mark.parametrize("path, why", [("", "is not a file name \\(it is empty\\)"),
                                       ("/", "is the root of the file system")])
def test_out_empty_or_root_is_refused(path, why, capsys):
    for cmd in (["page", "--out", path], ["compare", AXIS_FILE, "--out", path], ["reproduce", "--out", path]):
        assert main(cmd) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error: --out = " in err[0], err
        assert __import__("re").search(why, err[0])
    assert not os.path.exists("/index.html")


# -- interruptions ----------------------------------------------------------------------

def _handles_sigterm(pid) -> bool:
    """Whether the process catches SIGTERM yet (Python does not by itself: snapff_cli does)."""
    with open(f"/proc/{pid}/status") as f:
        caught = next(int(line.split()[1], 16) for line in f if line.startswith("SigCgt:"))
    return bool(caught & (1 << (signal.SIGTERM - 1)))


def _interrupt(cmd, cwd, sig, after):
    """Run the command, send ``sig`` ``after`` seconds after its handlers are in place (the
    interpreter's own start, before the entry point runs, is not snapff's to handle)."""
    proc = subprocess.Popen(command() + cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not _handles_sigterm(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.001)
    time.sleep(after)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_an_interrupted_folder_output_leaves_nothing(tmp_path, sig):
    rc, err = _interrupt(["reproduce", "--out", "res", "--quiet"], tmp_path, sig, 2.0)
    assert rc == 128 + sig, err
    assert err.strip().splitlines()[-1] == f"snapff: interrupted ({signal.Signals(sig).name})"
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize("after", [0.0, 0.01, 0.03, 0.06, 0.1, 0.2, 0.4])
def test_an_early_interrupt_is_one_line_and_not_exit_0(tmp_path, after):
    rc, err = _interrupt(["reproduce", "--out", "res", "--quiet"], tmp_path, signal.SIGINT, after)
    assert rc == 130, err
    assert "Traceback" not in err, err
    # the interruption is one line (the command's notes, printed before it, aside)
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("snapff: note:")]
    assert len(lines) <= 1, err
    assert list(tmp_path.iterdir()) == []


def test_notes_once_per_command_and_none_before_an_error(tmp_path, capsys):
    # the reference axis has a mode above Nyquist: one note, however often it is warned
    assert main(["compare", AXIS_FILE]) == 0
    err = capsys.readouterr().err
    assert err.count("above the Nyquist") == 1, err
    assert main(["compare", AXIS_FILE, "--settling-band", "-1"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_a_file_that_cannot_be_written_into_a_folder_is_named_by_the_users_path(tmp_path, monkeypatch):
    out = tmp_path / "cmp"
    real_savetxt = np.savetxt

    def full(path, *args, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(np, "savetxt", full)
    with pytest.raises(snapff.InputError) as exc:
        with _output.OutputFolder(out) as folder:
            np.savetxt(folder.path("traces.csv"), np.zeros(3))
    assert str(exc.value) == f"cannot write {out / 'traces.csv'}: No space left on device"
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setattr(np, "savetxt", real_savetxt)


def test_an_interruption_swallowed_on_the_way_commits_nothing(tmp_path, monkeypatch):
    """If a SIGINT reached the entry point's handler but something swallowed the exception it
    raised (an optional import's fallback), the command's files are not committed: the
    commit raises the interruption and leaves nothing (seen once in a full run: a reproduce
    interrupted at its start that went on and wrote its folder)."""
    import snapff_cli

    from snapff._output import OutputFolder, OutputSet

    monkeypatch.setattr(snapff_cli, "received", signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with OutputFolder(tmp_path / "res", field="--out") as out:
            (out.tmp / "a.txt").write_text("x")
    with pytest.raises(KeyboardInterrupt):
        with OutputSet() as files:
            files.declare(tmp_path / "f.csv", field="--csv")
            files.write(tmp_path / "f.csv", lambda f: f.write("x"))
    assert sorted(p.name for p in tmp_path.iterdir()) == []
