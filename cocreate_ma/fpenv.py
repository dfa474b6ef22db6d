"""The floating-point environment a session runs in: the same C maths on every CPU.

The agent's own arithmetic does not depend on the CPU
(:mod:`cocreate_ma.agent.kernels`). Two parts of a session call the C
library's maths instead: pybullet's physics (``sin``, ``cos``, ``pow``,
``exp``, ``log``, ``atan2``) and numpy's random generators (``exp`` and
``log`` in the tails of the normal and exponential draws). On x86-64, glibc
picks an implementation of each of these when the process starts: one
compiled for CPUs with fused multiply-add, one for CPUs without. The two
disagree in the last bit for some arguments, and one such bit moves a ball.

glibc's tunable ``glibc.cpu.hwcaps=-FMA,-FMA4`` makes every CPU take the
baseline implementations. It is read once, when the process starts, so the
``cocreate`` command starts itself again with it (:func:`ensure_canonical`);
worker processes of a local pool inherit it. A program that imports
``cocreate_ma`` itself, or a Dask worker, gets it by being started with the
variable set (:data:`TUNABLE` names it). Each record says whether its
process had it (:func:`describe`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from pathlib import Path

__all__ = ["TUNABLE", "canonical_environ", "describe", "ensure_canonical", "is_canonical"]

#: The glibc tunable that makes every x86-64 CPU use the baseline maths.
TUNABLE = "glibc.cpu.hwcaps=-FMA,-FMA4"
#: Set in the re-started process, so that a C library that ignores the
#: tunable cannot make the command start itself again and again.
_GUARD = "COCREATE_FPENV_RESTARTED"
#: Set to 1 to run in the CPU's native maths (the command then starts once).
OPT_OUT = "COCREATE_NATIVE_LIBM"


def _applies() -> bool:
    return sys.platform.startswith("linux") and os.uname().machine in ("x86_64", "AMD64")


def _has_tunable(value: str) -> bool:
    return TUNABLE in value.split(":")


def canonical_environ(environ: Mapping[str, str]) -> dict[str, str]:
    """``environ`` with the tunable added to ``GLIBC_TUNABLES`` (other tunables kept)."""
    env = dict(environ)
    current = env.get("GLIBC_TUNABLES", "")
    if not _has_tunable(current):
        env["GLIBC_TUNABLES"] = f"{current}:{TUNABLE}" if current else TUNABLE
    return env


def _start_environ() -> str:
    """``GLIBC_TUNABLES`` as this process was started with it (not as changed since)."""
    try:
        raw = Path("/proc/self/environ").read_bytes()
    except OSError:
        return os.environ.get("GLIBC_TUNABLES", "")
    for item in raw.split(b"\0"):
        if item.startswith(b"GLIBC_TUNABLES="):
            return item.split(b"=", 1)[1].decode(errors="replace")
    return ""


def is_canonical() -> bool:
    """Whether this process started with the baseline maths (always true off x86-64 Linux)."""
    return not _applies() or _has_tunable(_start_environ())


def describe() -> str:
    """One word for the record: ``"baseline"``, ``"native"`` or ``"not-x86-64-linux"``."""
    if not _applies():
        return "not-x86-64-linux"
    return "baseline" if is_canonical() else "native"


def ensure_canonical() -> None:
    """Start this command again with the baseline maths, unless it has them.

    Call it first thing in a command's entry point, before anything loads
    pybullet; it does not return when it restarts. Nothing happens off
    x86-64 Linux, with ``COCREATE_NATIVE_LIBM=1``, or after one restart.
    """
    if is_canonical() or os.environ.get(OPT_OUT) == "1" or os.environ.get(_GUARD):
        return
    env = canonical_environ(os.environ)
    env[_GUARD] = "1"
    argv = list(getattr(sys, "orig_argv", []) or [sys.executable, *sys.argv])
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *argv[1:]], env)
