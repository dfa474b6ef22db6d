"""Study files: find one by name or path, read it, check every key (:mod:`.definition`).

Bundled studies live in ``cocreate_ma/studies/bundled/``; a study file given
by path may sit anywhere. Errors are :class:`StudyFileError`, a
:class:`~cocreate_ma.scenario.ScenarioError` that names the file, the key and
the reason; every problem of a file is collected (``errors``).
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from cocreate_ma import scenario
from cocreate_ma.scenario.checks import seat as check_seat
from cocreate_ma.studies.analyses import KINDS
from cocreate_ma.studies.definition import Analysis, Cell, Study, frozen
from cocreate_ma.studies.job import SeatOverride
from cocreate_ma.studies.table import MEASURES
from cocreate_ma.suggest import did_you_mean
from cocreate_ma.world.config import unknown_world

__all__ = ["StudyFileError", "available", "find", "is_study_file", "load", "parse"]

STUDY_KEYS = {
    "description",
    "seeds",
    "first_seed",
    "duration_s",
    "shared_seeds",
    "default_cells",
    "measures",
    "detectors",
    "plugin_path",
}
CELL_KEYS = {
    "scenario",
    "world",
    "description",
    "seats",
    "sessions",
    "seeds_of",
    "baseline",
    "game",
    "reference",
}
ANALYSIS_KEYS = {"kind", "higher", "lower", "games", "cells"}
REPORT_KEYS = {"title", "representatives", "entropy_cells"}
MAX_SESSIONS = 100_000
EXPECTED = "expected a study file (TOML with a [study] table and [cells.NAME] tables)"


class StudyFileError(scenario.ScenarioError):
    """A study that cannot be found or is malformed: file, key and reason."""

    def __reduce__(self) -> tuple[Any, ...]:
        return (StudyFileError, (self.source, self.key, self.reason))


def available() -> dict[str, Path]:
    """Bundled study names -> files."""
    root = resources.files("cocreate_ma.studies.bundled")
    return {
        Path(e.name).stem: Path(str(e))
        for e in sorted(root.iterdir(), key=lambda e: e.name)
        if e.name.endswith(".toml")
    }


def find(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a study given by path or bundled name.

    Raises:
        StudyFileError: Not found (with the nearest names).
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or os.sep in text:
        if not path.is_file():
            raise StudyFileError(text, "", "no such study file")
        return path
    known = available()
    if text in known:
        return known[text]
    hint = did_you_mean(text, known, n=3)
    raise StudyFileError(text, "", f"unknown study{hint} (bundled: {', '.join(known)})")


def is_study_file(path: str | os.PathLike[str]) -> bool:
    """Whether a TOML file is a study (it has a ``[study]`` or ``[cells]`` table)."""
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        return False
    return "study" in data or "cells" in data


def load(name_or_path: str | os.PathLike[str]) -> Study:
    """Find, read and check a study.

    Raises:
        StudyFileError: Not found, not TOML, or invalid (file, key and reason).
    """
    path = find(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise StudyFileError(str(path), "", f"not valid TOML: {exc} ({EXPECTED})") from None
    except UnicodeDecodeError:
        raise StudyFileError(str(path), "", f"not UTF-8 text: {EXPECTED}") from None
    except RecursionError:
        raise StudyFileError(str(path), "", "not readable: nested too deeply") from None
    return parse(data, str(path), path.stem)


class _Checker:
    """Collects a file's errors; each check returns its value or a default."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.errors: list[scenario.ScenarioError] = []

    def fail(self, key: str, reason: str) -> None:
        self.errors.append(StudyFileError(self.source, key, reason))

    def table(self, key: str, value: Any) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(key, f"must be a table, got {type(value).__name__} {value!r}")
            return {}
        return value

    def keys(self, prefix: str, table: Mapping[str, Any], valid: set[str]) -> None:
        for key in table:
            if key not in valid:
                valid_list = ", ".join(sorted(valid))
                self.fail(
                    prefix + key, f"unknown key{did_you_mean(key, valid)} (valid: {valid_list})"
                )

    def typed(
        self,
        key: str,
        value: Any,
        kind: type,
        default: Any,
        check: Callable[[Any], str] | None = None,
    ) -> Any:
        ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if not ok:
            self.fail(key, f"must be {_KIND[kind]}, got {type(value).__name__} {value!r}")
            return default
        problem = check(value) if check else ""
        if problem:
            self.fail(key, problem)
            return default
        return value

    def names(self, key: str, value: Any) -> tuple[str, ...]:
        if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
            self.fail(key, f"must be a list of names, got {value!r}")
            return ()
        return tuple(value)


_KIND = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def _count(low: int, high: int) -> Callable[[Any], str]:
    return lambda v: "" if low <= v <= high else f"{v!r} is out of range [{low}, {high}]"


def parse(data: Mapping[str, Any], source: str, study_id: str) -> Study:
    """Check parsed TOML data as a study.

    Raises:
        StudyFileError: Every problem found (``errors``), each naming its key.
    """
    if "seats" in data and "cells" not in data:
        raise StudyFileError(
            source,
            "",
            "a scenario file, not a study: run it with cocreate run or cocreate "
            "sweep, or name it as a cell's scenario in a study file",
        )
    c = _Checker(source)
    c.keys("", data, {"study", "cells", "analyses", "report"})
    head = c.table("study", data.get("study", {}))
    c.keys("study.", head, STUDY_KEYS)
    opts: dict[str, Any] = {}
    if "description" in head:
        opts["description"] = c.typed("study.description", head["description"], str, "")
    if "seeds" in head:
        opts["seeds"] = c.typed("study.seeds", head["seeds"], int, 1, _count(1, MAX_SESSIONS))
    if "first_seed" in head:
        opts["first_seed"] = c.typed(
            "study.first_seed", head["first_seed"], int, 0, _count(0, scenario.MAX_SEED)
        )
    if "duration_s" in head:
        opts["duration_s"] = c.typed("study.duration_s", head["duration_s"], float, None, _duration)
    if "shared_seeds" in head:
        opts["shared_seeds"] = c.typed("study.shared_seeds", head["shared_seeds"], bool, True)
    for key in ("default_cells", "measures", "detectors", "plugin_path"):
        if key in head:
            opts[key] = c.names(f"study.{key}", head[key])
    for m in opts.get("measures", ()):
        if m not in MEASURES:
            c.fail(
                "study.measures",
                f"unknown measure {m!r}{did_you_mean(m, MEASURES)} (known: {', '.join(MEASURES)})",
            )
    base = Path(source).parent
    opts["plugin_path"] = tuple(str((base / p).resolve()) for p in opts.get("plugin_path", ()))
    cells_table = c.table("cells", data.get("cells", {}))
    if not cells_table and not c.errors:
        c.fail("cells", "missing: a study has at least one cell ([cells.NAME] with a scenario)")
    from cocreate_ma.players import registry

    with registry.plugin_path(list(opts["plugin_path"])):  # the players the cells name
        cells = {name: _cell(c, name, value) for name, value in cells_table.items()}
    shared = opts.get("shared_seeds", True)
    for cell in cells.values():
        if cell.seeds_of is not None and shared:
            c.fail(f"cells.{cell.name}.seeds_of", "needs study.shared_seeds = false")
        elif cell.seeds_of is not None and cell.seeds_of not in cells:
            c.fail(
                f"cells.{cell.name}.seeds_of",
                f"no cell {cell.seeds_of!r}{did_you_mean(cell.seeds_of, cells)}",
            )
        elif cell.seeds_of is not None and cells[cell.seeds_of].seeds_of is not None:
            c.fail(
                f"cells.{cell.name}.seeds_of",
                f"{cell.seeds_of!r} takes another cell's seeds itself (or is this cell): "
                "name a cell with seeds of its own",
            )
    dirs: dict[str, str] = {}
    for name in cells:
        # Each cell's sessions are kept under a directory named after it.
        if not name.strip() or "|" in name:
            c.fail(f"cells.{name}", "a cell's name must be non-empty and hold no '|'")
        other = dirs.setdefault(name.replace(" ", "_").replace("/", "_"), name)
        if other != name:
            c.fail(f"cells.{name}", f"names the same session directory as cell {other!r}")
    if "own_game" in opts.get("measures", ()):
        for cell in cells.values():
            if cell.game is None:
                c.fail(
                    f"cells.{cell.name}.game", "missing: measure own_game needs every cell's game"
                )
    for name in opts.get("default_cells", ()):
        if name not in cells:
            c.fail("study.default_cells", f"no cell {name!r}{did_you_mean(name, cells)}")
    analyses = _analyses(c, data.get("analyses", []), cells)
    report = c.table("report", data.get("report", {}))
    c.keys("report.", report, REPORT_KEYS)
    if "title" in report:
        opts["title"] = c.typed("report.title", report["title"], str, "")
    if "representatives" in report:
        opts["representatives"] = c.typed(
            "report.representatives", report["representatives"], bool, False
        )
    if "entropy_cells" in report:
        opts["entropy_cells"] = c.names("report.entropy_cells", report["entropy_cells"])
        for name in opts["entropy_cells"]:
            if name not in cells:
                c.fail("report.entropy_cells", f"no cell {name!r}{did_you_mean(name, cells)}")
    if c.errors:
        raise StudyFileError.of(c.errors) if len(c.errors) > 1 else c.errors[0]
    return Study(id=study_id, source=source, cells=frozen(cells), analyses=analyses, **opts)


def _duration(value: float) -> str:
    # At least one control step at the default 20 Hz, as cocreate run --duration.
    if not math.isfinite(value) or not 0.05 <= value <= scenario.MAX_DURATION_S:
        return f"{value!r} is out of range [0.05, {scenario.MAX_DURATION_S}]"
    return ""


def _world(c: _Checker, key: str, value: Any) -> str | None:
    name: str | None = c.typed(key, value, str, None)
    if name is not None and (reason := unknown_world(name)):
        c.fail(key, reason)
        return None
    return name


def _cell(c: _Checker, name: str, value: Any) -> Cell:
    prefix = f"cells.{name}"
    table = c.table(prefix, value)
    c.keys(prefix + ".", table, CELL_KEYS)
    if "scenario" not in table:
        c.fail(prefix + ".scenario", "missing: every cell names its scenario")
    where = c.typed(prefix + ".scenario", table.get("scenario", ""), str, "")
    if where.endswith(".toml") or os.sep in where:  # a file: found beside the study file
        where = str((Path(c.source).parent / where).resolve())
    if where:
        try:
            scenario.find(where)
        except scenario.ScenarioError as exc:
            c.fail(prefix + ".scenario", exc.reason)
    seats: list[SeatOverride] = [None, None]
    seats_table = c.table(prefix + ".seats", table.get("seats", {}))
    c.keys(prefix + ".seats.", seats_table, set(scenario.spec.SEATS))
    for i, seat_name in enumerate(scenario.spec.SEATS):
        if seat_name in seats_table:
            try:
                spec = check_seat(c.source, seat_name, seats_table[seat_name], f"{prefix}.seats")
            except scenario.ScenarioError as exc:
                c.errors += [StudyFileError(e.source, e.key, e.reason) for e in exc.errors]
                continue
            seats[i] = (spec.player, dict(spec.params))
    sessions = None
    if "sessions" in table:
        sessions = c.typed(
            prefix + ".sessions", table["sessions"], int, None, _count(1, MAX_SESSIONS)
        )
    reference = None
    if "reference" in table:
        ref = c.table(prefix + ".reference", table["reference"])
        n_ref = ref.get("n")
        if "n" not in ref:
            c.fail(prefix + ".reference.n", "missing: the reference's number of sessions")
        else:
            n_ref = c.typed(prefix + ".reference.n", n_ref, int, None, _count(1, MAX_SESSIONS))
        for k, v in ref.items():
            if k != "n":
                high = n_ref if isinstance(n_ref, int) else MAX_SESSIONS
                c.typed(f"{prefix}.reference.{k}", v, int, 0, _count(0, high))
        reference = frozen(ref)
    return Cell(
        name=name,
        scenario=where,
        seats=(seats[0], seats[1]),
        world=_world(c, prefix + ".world", table["world"]) if "world" in table else None,
        description=c.typed(prefix + ".description", table.get("description", ""), str, ""),
        sessions=sessions,
        seeds_of=c.typed(prefix + ".seeds_of", table["seeds_of"], str, None)
        if "seeds_of" in table
        else None,
        baseline=c.typed(prefix + ".baseline", table.get("baseline", False), bool, False),
        game=c.typed(prefix + ".game", table["game"], str, None) if "game" in table else None,
        reference=reference,
    )


def _analyses(c: _Checker, value: Any, cells: Mapping[str, Cell]) -> tuple[Analysis, ...]:
    if not isinstance(value, list):
        c.fail("analyses", "must be an array of tables ([[analyses]])")
        return ()
    out = []
    for i, item in enumerate(value):
        prefix = f"analyses[{i}]"
        table = c.table(prefix, item)
        c.keys(prefix + ".", table, ANALYSIS_KEYS)
        kind = c.typed(prefix + ".kind", table.get("kind", ""), str, "")
        if kind not in KINDS:
            c.fail(prefix + ".kind", f"must be one of {', '.join(KINDS)}, got {kind!r}")
            continue
        games = c.names(prefix + ".games", table["games"]) if "games" in table else ("any",)
        if ("each" in games and len(games) > 1) or not games:
            c.fail(prefix + ".games", 'either ["each"] or a non-empty list of games (and "any")')
        a = Analysis(
            kind=kind,
            higher=c.typed(prefix + ".higher", table.get("higher", ""), str, None) or None,
            lower=c.typed(prefix + ".lower", table.get("lower", ""), str, None) or None,
            games=games,
            cells=c.names(prefix + ".cells", table["cells"]) if "cells" in table else (),
        )
        if kind != "second_cycle" and (a.higher is None or a.lower is None):
            c.fail(prefix, f"a {kind} names the two cells it compares: higher and lower")
        elif a.higher is not None and a.higher == a.lower:
            c.fail(prefix + ".lower", "compares a cell with itself")
        for listed in a.cells:
            if listed not in cells:
                c.fail(f"{prefix}.cells", f"no cell {listed!r}{did_you_mean(listed, cells)}")
        for key, named in (("higher", a.higher), ("lower", a.lower)):
            if named is not None and named not in cells:
                c.fail(f"{prefix}.{key}", f"no cell {named!r}{did_you_mean(named, cells)}")
        out.append(a)
    return tuple(out)
