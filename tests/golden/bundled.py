"""The bytes of every bundled scenario's records, for refactors that must not change them.

Runs ``cocreate run NAME --seed S`` for every bundled scenario and seeds 0
and 1 (their default durations, with ``decisions.parquet``) and prints, or
checks against ``bundled.json``, the SHA-256 of ``trajectory.parquet`` and
``decisions.parquet`` (the sidecar and ``summary.json`` hold wall times and
paths, so they are left out)::

    python tests/golden/bundled.py --record   # before a refactor
    python tests/golden/bundled.py            # after each step: exit 1 if any moved
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).parent
RECORD = HERE / "bundled.json"
SCENARIOS = Path(__file__).parents[2] / "scenarios"
SEEDS = (0, 1)


def _run(job: tuple[str, int], root: Path) -> tuple[str, dict[str, str]]:
    name, seed = job
    out = root / f"{name}-{seed}"
    cocreate = Path(sys.executable).parent / "cocreate"
    done = subprocess.run(
        [str(cocreate), "run", name, "--seed", str(seed), "--quiet", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    if done.returncode:
        raise SystemExit(f"{name} seed {seed} failed:\n{done.stderr[-2000:]}")
    files = ("trajectory.parquet", "decisions.parquet")
    sums = {
        f: hashlib.sha256((out / f).read_bytes()).hexdigest() for f in files if (out / f).exists()
    }
    return f"{name}/seed{seed}", sums


def hashes() -> dict[str, dict[str, str]]:
    """Every bundled scenario's record hashes, two sessions at a time."""
    jobs = [(p.stem, s) for p in sorted(SCENARIOS.glob("*.toml")) for s in SEEDS]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(2) as pool:
        return dict(pool.map(lambda j: _run(j, Path(tmp)), jobs))


def main() -> int:
    got = hashes()
    if sys.argv[1:] == ["--record"]:
        RECORD.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {RECORD} ({len(got)} sessions)")
        return 0
    want = json.loads(RECORD.read_text())
    moved = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
    print(f"{len(got)} sessions, {len(moved)} moved" + (f": {moved}" if moved else ""))
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
