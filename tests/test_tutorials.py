"""The tutorials in docs/ run as written: each in a scratch directory, as a user would.

A fenced block ``python file=NAME`` (or any language with ``file=NAME``) is
written to NAME; a plain ``python`` block runs as a script in that
directory; in a ``bash`` block, each line that starts with ``cocreate``
runs as a command. Blocks run in document order and each must exit 0.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).parent.parent / "docs"
TUTORIALS = sorted(DOCS.glob("tutorial_*.md"))
FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```$", re.MULTILINE | re.DOTALL)
BIN = Path(sys.executable).parent


def blocks(text):
    """(language, file name or None, body) of each fenced block."""
    for match in FENCE.finditer(text):
        language, info, body = match.groups()
        named = re.search(r"file=(\S+)", info)
        yield language, named.group(1) if named else None, body


def run(argv, cwd, what):
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    env.pop("PYTHONPATH", None)  # the tutorial must work without it
    proc = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{what} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_there_are_three_tutorials():
    assert [p.name for p in TUTORIALS] == [
        "tutorial_detector.md",
        "tutorial_partner.md",
        "tutorial_rl.md",
    ]


@pytest.mark.slow
@pytest.mark.parametrize("tutorial", TUTORIALS, ids=lambda p: p.stem)
def test_tutorial_runs(tutorial, tmp_path):
    ran = 0
    for i, (language, name, body) in enumerate(blocks(tutorial.read_text())):
        where = f"{tutorial.name} block {i} ({language})"
        if name is not None:
            (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / name).write_text(body)
        elif language == "python":
            script = tmp_path / f"_block_{i}.py"
            script.write_text(body)
            run([sys.executable, script.name], tmp_path, where)
            ran += 1
        elif language == "bash":
            for line in body.splitlines():
                if line.startswith("cocreate "):
                    run([str(BIN / "cocreate"), *shlex.split(line)[1:]], tmp_path, where)
                    ran += 1
    assert ran >= 3, f"{tutorial.name}: only {ran} runnable blocks"
