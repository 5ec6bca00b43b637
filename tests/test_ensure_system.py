"""scripts/ensure-system.sh on a machine that lacks tools: what it asks apt-get for.

The script runs with a PATH that holds only what a bare Debian machine has and a stand-in
apt-get that records its arguments, so the branch that installs (never taken on this
machine, where everything is installed) is checked; the package names are checked to exist
in the real apt's lists where apt-cache is available.
"""
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "ensure-system.sh"
BASE = ("bash", "sh", "mktemp", "rm", "printf", "cut", "cat", "dirname")


def run(tmp_path, present, uid="0"):
    """Run the script with only ``present`` (and the shell's basics) on PATH."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    for tool in (*BASE, *present):
        real = shutil.which(tool)
        if real and not (bin_dir / tool).exists():
            (bin_dir / tool).symlink_to(real)
    log = tmp_path / "apt.log"
    (bin_dir / "apt-get").write_text(f'#!/bin/sh\necho "$@" >> "{log}"\n')
    (bin_dir / "id").write_text(f"#!/bin/sh\necho {uid}\n")
    for stub in ("apt-get", "id"):
        (bin_dir / stub).chmod(0o755)
    proc = subprocess.run(["bash", str(SCRIPT)], env={"PATH": str(bin_dir), "HOME": str(tmp_path)},
                          capture_output=True, text=True, timeout=60)
    calls = log.read_text().splitlines() if log.exists() else []
    return proc, calls


def installed(calls):
    return [pkg for line in calls if line.startswith("install") for pkg in line.split()
            if not pkg.startswith("-") and pkg != "install"]


@pytest.mark.skipif(shutil.which("python3") is None, reason="needs python3")
def test_the_check_tools_missing_are_installed_with_apt(tmp_path):
    proc, calls = run(tmp_path, ("python3", "cc", "c++", "cmake", "make"))
    assert proc.returncode == 0, proc.stderr
    assert calls[0] == "update -qq"
    asked = installed(calls)
    for pkg in ("clang", "lld", "npm", "gcc-arm-none-eabi", "qemu-system-arm", "linuxcnc-uspace-dev", "valgrind", "chromium", "chromium-driver"):
        assert pkg in asked, (pkg, asked)
    assert "warning: not installed" in proc.stderr   # the stand-in installed nothing: it says what is missing


def test_a_missing_build_tool_is_installed_first_or_named(tmp_path):
    proc, calls = run(tmp_path, ("python3", "cc", "c++", "make"))      # no cmake
    assert proc.returncode == 0 and installed(calls[:2])[:1] == ["cmake"], (calls, proc.stderr)
    other = tmp_path / "user"
    other.mkdir()
    proc, calls = run(other, ("python3", "cc", "c++", "make"), uid="1000")   # not root: no apt
    assert proc.returncode == 1 and calls == []
    assert "snapff needs these system packages: cmake" in proc.stderr


@pytest.mark.skipif(shutil.which("apt-cache") is None, reason="needs Debian's apt-cache")
def test_the_package_names_exist(tmp_path):
    _, calls = run(tmp_path, ("python3", "cc", "c++", "cmake", "make"))
    names = sorted(set(installed(calls)))
    # one apt-cache for all (one per name took 12 s): each must have its own record
    proc = subprocess.run(["apt-cache", "show", "--no-all-versions", *names], capture_output=True, text=True,
                          timeout=120)
    records = set(re.findall(r"^Package: (\S+)$", proc.stdout, flags=re.M))
    missing = [name for name in names if name not in records]
    assert names and not missing and proc.returncode == 0, (missing, proc.stderr[-500:])
