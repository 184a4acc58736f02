"""The scan: model variants × ℓ0 × μ × seed, one ``rodd --batch`` run per point (issue 10).

A *variant* is a named TOML fragment of engine parameters, ``analysis/variants/<name>.toml``:
flat keys exactly as ``rodd --print-config`` names them, plus an optional ``[scan]`` table the
tool reads instead of the engine:

    # analysis/variants/wall-friction.toml
    nu_cw = 0.8
    [scan]
    description = "Coulomb friction at the side walls"
    set = ["69:mu=0.8"]          # timed live changes, passed as rodd --set T:NAME=VALUE

A *grid* names the variants and the values of ℓ0, μ and the seed, and the end time of every
run. Each point's parameters are, later entries winning: the engine's defaults, the variant's
keys, then the grid's ``ell0``, ``mu`` and ``seed`` (a grid that leaves out ℓ0 or μ takes the
variant's value, else the engine's default); the variant's ``set`` changes act during the run.

Everything about the scan's out directory lives here too: ``scan.json`` (every run the
directory holds, with its parameters, so that a later invocation can add points, continue runs
further, and refuse a run name that would now mean another configuration), ``configs/``,
``runs/<name>/`` (rodd's data directory, with the launcher's ``done`` marker, or a ``failed``
marker when rodd stopped on an error), and ``retired/`` (runs set aside by ``--retry-failed``
or ``--replace-changed``).
The tables and pictures are ``scan_metrics`` and ``scan_pictures``.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import re
import shutil
import subprocess
import tomllib
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from . import launcher, study
from .study import Change, RunSpec

kManifest = "scan.json"
kInvocations = "invocations.txt"  # one line per invocation that ran the grid, oldest first
kLockFile = ".scan.lock"
kFailedMarker = "failed"
kRetiredDir = "retired"
kScanTable = "scan"           # the [scan] table of a variant file
kDefaultTEnd = 150.0
kDefaultSeeds = (1,)
kDefaultAutosave = 50.0
# rodd --batch's exit code when the simulation itself stopped on an error (server/exit_codes.hpp:
# kExitSoftware), e.g. an overlap beyond max_overlap: a result of the model, not retried.
kExitSimulationError = 70
kVariantKeys = ("base", "set", "description")
kGridKeys = ("variants", "ell0", "mu", "seeds", "t_end", "jobs", "threads")
kNamePattern = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


class ScanError(RuntimeError):
    """A scan that cannot go on; the message says what to change."""


# ---------------------------------------------------------------------------------------------
# Variants


@dataclass(frozen=True)
class Variant:
    """One variant file: engine parameters, timed changes, a one-line description."""

    name: str
    path: str
    params: Dict[str, object]
    changes: Tuple[Change, ...] = ()
    description: str = ""


def available_variants(directory: str) -> List[str]:
    try:
        files = os.listdir(directory)
    except FileNotFoundError:
        return []
    return sorted(f[:-5] for f in files if f.endswith(".toml") and not f.startswith("."))


def parse_value(text: str):
    """A --set value as rodd reads it (server/schedule.cpp): true/false, an integer, a float,
    else the text (an enum choice)."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_change(text: str, where: str) -> Change:
    """'T:NAME=VALUE' (rodd --set) as a Change; ScanError naming ``where`` otherwise."""
    m = re.fullmatch(r"\s*([^:]+):([A-Za-z_][A-Za-z0-9_]*)=(\S+)\s*", str(text))
    if not m:
        raise ScanError(f"{where}: set entry {text!r} is not TIME:NAME=VALUE (e.g. \"69:mu=0.8\")")
    try:
        t = float(m.group(1))
    except ValueError:
        t = float("nan")
    if not (math.isfinite(t) and t >= 0):
        raise ScanError(f"{where}: set entry {text!r}: the time {m.group(1)!r} is not a "
                        "non-negative number")
    return Change(t, m.group(2), parse_value(m.group(3)))


def load_variant(name: str, directory: str, _within: Tuple[str, ...] = ()) -> Variant:
    """Reads ``directory/<name>.toml``; ScanError listing the variants there if it is absent.

    ``[scan] base = "other"``: the other variant's keys first, this one's over them; its set
    changes before this one's."""
    if name in _within:
        raise ScanError(f"variant {name}: its base chain loops: {' -> '.join(_within + (name,))}")
    path = os.path.join(directory, name + ".toml")
    if not kNamePattern.match(name) or not os.path.isfile(path):
        have = available_variants(directory)
        raise ScanError(
            f"unknown variant {name!r}: no {path}; available: "
            + (", ".join(have) if have else f"none (no .toml files in {directory})"))
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except tomllib.TOMLDecodeError as err:
        raise ScanError(f"variant {name} ({path}): not valid TOML: {err}") from None
    scan = doc.pop(kScanTable, {})
    if not isinstance(scan, dict):
        raise ScanError(f"variant {name} ({path}): '{kScanTable}' must be a table ([scan])")
    for key, value in doc.items():
        if isinstance(value, (dict, list)):
            raise ScanError(f"variant {name} ({path}): '{key}' is a table or list; engine "
                            "parameters are flat keys (as rodd --print-config prints them) and "
                            f"only [{kScanTable}] may be a table")
    unknown = sorted(set(scan) - set(kVariantKeys))
    if unknown:
        raise ScanError(f"variant {name} ({path}): unknown key(s) {unknown} in [{kScanTable}]; "
                        f"it knows {list(kVariantKeys)}")
    sets = scan.get("set", [])
    if isinstance(sets, str) or not isinstance(sets, list):
        raise ScanError(f"variant {name} ({path}): [{kScanTable}] set must be a list of strings, "
                        "e.g. set = [\"69:mu=0.8\"]")
    own = [parse_change(s, f"variant {name} ({path})") for s in sets]
    params, inherited = dict(doc), []
    if "base" in scan:
        base = load_variant(str(scan["base"]), directory, _within + (name,))
        params = {**base.params, **doc}
        inherited = list(base.changes)
    changes = tuple(sorted(inherited + own, key=lambda c: c.time))
    return Variant(name, path, params, changes, str(scan.get("description", "")))


# ---------------------------------------------------------------------------------------------
# The grid


@dataclass(frozen=True)
class Grid:
    """What to run. ``ell0`` or ``mu`` None: the variant's value, else the engine's default."""

    variants: Tuple[str, ...]
    ell0: Optional[Tuple[float, ...]]
    mu: Optional[Tuple[float, ...]]
    seeds: Tuple[int, ...] = kDefaultSeeds
    t_end: float = kDefaultTEnd
    jobs: int = 2
    threads: int = 1


def _number(option: str, value, integer: bool = False):
    if isinstance(value, bool):
        raise ScanError(f"{option}: {value!r} is not a number")
    if integer:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        try:
            return int(str(value).strip())
        except ValueError:
            raise ScanError(f"{option}: {value!r} is not an integer") from None
    try:
        x = float(str(value).strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        raise ScanError(f"{option}: {value!r} is not a number") from None
    if not math.isfinite(x):
        raise ScanError(f"{option}: {value!r} is not a finite number")
    return x


def number_list(option: str, value, integer: bool = False) -> Tuple:
    """'2,4' (the command line), or a number or list of numbers (a grid file) as a tuple;
    duplicates dropped, order kept."""
    if isinstance(value, str):
        items = [v for v in value.split(",") if v.strip()]
    elif isinstance(value, (list, tuple)):
        items = list(value)
    else:
        items = [value]
    if not items:
        raise ScanError(f"{option}: empty list (expected e.g. {option} 2,4)")
    out = []
    for item in items:
        x = _number(option, item, integer)
        if x not in out:
            out.append(x)
    return tuple(out)


def name_list(option: str, value) -> Tuple[str, ...]:
    items = value.split(",") if isinstance(value, str) else list(value)
    names = tuple(dict.fromkeys(str(v).strip() for v in items if str(v).strip()))
    if not names:
        raise ScanError(f"{option}: no variant named (expected e.g. {option} default,old)")
    return names


def read_grid_file(path: str) -> Dict[str, object]:
    """The keys of a grid file (``analysis/scans/<name>.toml``), checked by name."""
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise ScanError(f"--grid {path}: no such file") from None
    except tomllib.TOMLDecodeError as err:
        raise ScanError(f"--grid {path}: not valid TOML: {err}") from None
    unknown = sorted(set(doc) - set(kGridKeys))
    if unknown:
        raise ScanError(f"--grid {path}: unknown key(s) {unknown}; a grid file has "
                        f"{', '.join(kGridKeys)}")
    return doc


def make_grid(file_values: Dict[str, object], cli_values: Dict[str, object]) -> Grid:
    """A Grid from a grid file's keys and the command line's (given options win)."""
    merged = dict(file_values)
    merged.update({k: v for k, v in cli_values.items() if v is not None})
    where = {k: ("--" + k.replace("_", "-")) for k in kGridKeys}
    if "variants" not in merged:
        raise ScanError("no variants: give --variants NAME[,NAME...] or a --grid file with "
                        "variants = [...]")
    grid = Grid(
        variants=name_list(where["variants"], merged["variants"]),
        ell0=number_list(where["ell0"], merged["ell0"]) if "ell0" in merged else None,
        mu=number_list(where["mu"], merged["mu"]) if "mu" in merged else None,
        seeds=number_list(where["seeds"], merged.get("seeds", kDefaultSeeds), integer=True),
        t_end=_number(where["t_end"], merged.get("t_end", kDefaultTEnd)),
        jobs=_number(where["jobs"], merged.get("jobs", 2), integer=True),
        threads=_number(where["threads"], merged.get("threads", 1), integer=True),
    )
    checks = [
        (grid.t_end > 0, "t_end", grid.t_end, "must be positive"),
        (grid.jobs >= 1, "jobs", grid.jobs, "must be at least 1"),
        (grid.threads >= 1, "threads", grid.threads, "must be at least 1"),
        (all(x > 0 for x in grid.ell0 or ()), "ell0", grid.ell0, "must be positive"),
        (all(x >= 0 for x in grid.mu or ()), "mu", grid.mu, "must be non-negative"),
        (all(s >= 0 for s in grid.seeds), "seeds", grid.seeds, "must be non-negative"),
    ]
    for ok, key, value, why in checks:
        if not ok:
            raise ScanError(f"{where[key]}: {value} {why}")
    return grid


# ---------------------------------------------------------------------------------------------
# Runs


@dataclass(frozen=True)
class ScanRun:
    """One point of the scan: its name, coordinates, config and end time."""

    name: str
    variant: str
    ell0: float
    mu: float
    seed: int
    params: Dict[str, object]
    changes: Tuple[Change, ...]
    until: float

    def spec(self) -> RunSpec:
        return RunSpec(self.name, "scan", self.params, self.until, 0.0, self.changes)

    def to_json(self) -> dict:
        return {"name": self.name, "variant": self.variant, "ell0": self.ell0, "mu": self.mu,
                "seed": self.seed, "params": self.params, "until": self.until,
                "set": [c.option() for c in self.changes]}

    @staticmethod
    def from_json(d: dict) -> "ScanRun":
        changes = tuple(parse_change(s, f"{kManifest}: run {d['name']}") for s in d.get("set", []))
        return ScanRun(d["name"], d["variant"], float(d["ell0"]), float(d["mu"]), int(d["seed"]),
                       dict(d["params"]), changes, float(d["until"]))

    def sort_key(self):
        return (self.variant, self.ell0, self.mu, self.seed)


def run_name(variant: str, ell0: float, mu: float, seed: int) -> str:
    """``<variant>-l<ell0>-mu<mu>-s<seed>``, numbers as short decimals: default-l4-mu0.45-s1."""
    return f"{variant}-l{study._num(ell0)}-mu{study._num(mu)}-s{seed}"


def expand(grid: Grid, variants: Dict[str, Variant], engine_defaults: Dict[str, object]) -> List[ScanRun]:
    """Every run of the grid (variants in the grid's order, then ℓ0, μ, seed)."""
    runs: Dict[str, ScanRun] = {}
    for vname in grid.variants:
        v = variants[vname]
        ell0s = grid.ell0 or (float(v.params.get("ell0", engine_defaults["ell0"])),)
        mus = grid.mu or (float(v.params.get("mu", engine_defaults["mu"])),)
        for ell0 in ell0s:
            for mu in mus:
                for seed in grid.seeds:
                    params = {k: val for k, val in v.params.items() if k not in ("ell0", "mu", "seed")}
                    params.update({"ell0": ell0, "mu": mu, "seed": seed})
                    run = ScanRun(run_name(vname, ell0, mu, seed), vname, ell0, mu, seed, params,
                                  v.changes, grid.t_end)
                    old = runs.get(run.name)
                    if old is not None and old != run:
                        raise ScanError(f"run name {run.name} stands for two points of the grid "
                                        f"(ℓ0 {old.ell0!r} and {ell0!r}, μ {old.mu!r} and {mu!r}): "
                                        "give values that differ in their first 10 digits")
                    runs[run.name] = run
    return list(runs.values())


def check_names(variants: Dict[str, Variant], engine_defaults: Dict[str, object]) -> None:
    """Every key and every set change of the variants names an engine parameter."""
    known = ", ".join(engine_defaults)
    for v in variants.values():
        for key in v.params:
            if key not in engine_defaults:
                raise ScanError(f"variant {v.name} ({v.path}): unknown parameter '{key}'; "
                                f"rodd knows: {known}")
        for c in v.changes:
            if c.name not in engine_defaults:
                raise ScanError(f"variant {v.name} ({v.path}): set entry '{c.option()}': unknown "
                                f"parameter '{c.name}'; rodd knows: {known}")


def engine_defaults(rodd: str) -> Dict[str, object]:
    """The parameters rodd runs with when a config leaves them out (``rodd --print-config``)."""
    text = _rodd_output([rodd, "--print-config"], "rodd --print-config")
    return tomllib.loads(text)


def _rodd_output(cmd: List[str], what: str) -> str:
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except OSError as err:
        raise ScanError(f"{what}: cannot run {cmd[0]}: {err}") from None
    if done.returncode != 0:
        lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
        raise ScanError(f"{what} exited {done.returncode}: " + (lines[-1] if lines else "no message"))
    return done.stdout


def check_config(rodd: str, config_path: str, run: ScanRun) -> None:
    """rodd's own check of a config file (unknown keys, ranges); ScanError naming the variant."""
    try:
        _rodd_output([rodd, "--print-config", "--config", config_path],
                     f"variant {run.variant} (run {run.name})")
    except ScanError as err:
        raise ScanError(f"{err}\n(the config is {config_path}; fix analysis/variants/"
                        f"{run.variant}.toml or the grid)") from None


# ---------------------------------------------------------------------------------------------
# The out directory


def _differences(a: dict, b: dict) -> List[str]:
    keys = sorted(set(a) | set(b))
    return [f"{k}: {a.get(k, '(unset)')!r} then, {b.get(k, '(unset)')!r} now"
            for k in keys if a.get(k, None) != b.get(k, None) or (k in a) != (k in b)]


@dataclass
class Manifest:
    """``scan.json``: every run of an out directory by name."""

    out: str
    runs: Dict[str, ScanRun] = field(default_factory=dict)

    @staticmethod
    def load(out: str) -> "Manifest":
        path = os.path.join(out, kManifest)
        if not os.path.exists(path):
            return Manifest(out)
        try:
            with open(path, encoding="utf-8") as f:
                doc = json.load(f)
            runs = [ScanRun.from_json(r) for r in doc["runs"]]
        except (ValueError, KeyError, TypeError) as err:
            raise ScanError(f"{path} is not a scan manifest ({err}); is {out} a scan's --out?") from None
        return Manifest(out, {r.name: r for r in runs})

    def save(self) -> None:
        """Writes scan.json when it changed (its time stamp says when the run list did)."""
        os.makedirs(self.out, exist_ok=True)
        runs = [r.to_json() for r in sorted(self.runs.values(), key=ScanRun.sort_key)]
        text = json.dumps({"version": 1, "runs": runs}, indent=1) + "\n"
        path = os.path.join(self.out, kManifest)
        try:
            with open(path, encoding="utf-8") as f:
                if f.read() == text:
                    return
        except FileNotFoundError:
            pass
        study._write_atomic(path, text)

    def merge(self, new: Sequence[ScanRun], log: Callable[[str], None] = print,
              replace_changed: bool = False) -> List[ScanRun]:
        """Adds the grid's runs; returns them as they will run (a run already in the directory
        keeps the longer of its end times). A name that would get another config is a ScanError,
        or with ``replace_changed`` its old run directory moves to ``retired/`` (nothing is
        deleted) and the new config takes the name."""
        conflicts, merged = [], []

        def changed(run: ScanRun, diff: List[str]) -> None:
            """A name whose configuration changed: refused (collected), or replaced."""
            if not replace_changed:
                conflicts.append(f"{run.name}: {'; '.join(diff)}")
                return
            where = retire(self.out, run) if os.path.isdir(run_dir(self.out, run)) else None
            log(f"  {run.name} changed ({'; '.join(diff)}): "
                + (f"the old run moved to {where}" if where else "it had not run"))
            self.runs[run.name] = run
            merged.append(run)

        for run in new:
            old = self.runs.get(run.name)
            if old is None:
                stored = self._stray(run.name)
                if stored is not None and stored != run.params:
                    changed(run, _differences(stored, run.params))
                    continue
                self.runs[run.name] = run
                merged.append(run)
                continue
            diff = _differences(old.params, run.params)
            if old.changes != run.changes:
                diff.append(f"set: {[c.option() for c in old.changes]} then, "
                            f"{[c.option() for c in run.changes]} now")
            if diff:
                changed(run, diff)
                continue
            if run.until < old.until:
                log(f"  {run.name} is kept to t = {old.until:g} (asked for {run.until:g})")
            keep = old if old.until >= run.until else run
            self.runs[run.name] = keep
            merged.append(keep)
        if conflicts:
            raise ScanError(
                f"{self.out} already holds runs of these names with another configuration "
                "(a variant file or a value changed since they ran):\n  " + "\n  ".join(conflicts)
                + "\nuse another --out, give the changed variant a new name, or pass "
                "--replace-changed (the old runs move to DIR/retired/)")
        return merged

    def _stray(self, name: str) -> Optional[Dict[str, object]]:
        """The config of a run directory that scan.json does not list (None: no such run)."""
        if not os.path.isdir(os.path.join(self.out, study.kRunDir, name)):
            return None
        path = os.path.join(self.out, study.kConfigDir, name + ".toml")
        try:
            with open(path, "rb") as f:
                return tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError):
            raise ScanError(f"{os.path.join(self.out, study.kRunDir, name)} holds a run that "
                            f"{kManifest} does not list and whose config {path} is unreadable: "
                            "move it away or use another --out") from None


def lock_out_dir(out: str):
    """Holds DIR/.scan.lock for this process (returns the open file: keep it): one scan at a
    time writes a directory. ScanError naming the other one's pid."""
    os.makedirs(out, exist_ok=True)
    f = open(os.path.join(out, kLockFile), "a+", encoding="utf-8")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        pid = f.read().strip() or "?"
        f.close()
        raise ScanError(f"another analysis/scan (pid {pid}) is running in {out}: wait for it, or "
                        "use another --out (--report-only may run beside it)") from None
    f.seek(0)
    f.truncate()
    f.write(f"{os.getpid()}\n")
    f.flush()
    return f


def config_path(out: str, run: ScanRun) -> str:
    return os.path.join(out, study.kConfigDir, run.name + ".toml")


def write_config(out: str, run: ScanRun) -> str:
    path = config_path(out, run)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    study._write_atomic(path, study.config_text(run.spec(), writer=f"analysis/scan (variant {run.variant})"))
    return path


def run_dir(out: str, run: ScanRun) -> str:
    return launcher.run_dir(out, run.spec())


@dataclass(frozen=True)
class Failure:
    """A ``failed`` marker: rodd's exit code and its error line, the step it names."""

    exit_code: int
    message: str
    step: Optional[int] = None

    @property
    def simulation_error(self) -> bool:
        return self.exit_code == kExitSimulationError


def read_failure(out: str, run: ScanRun) -> Optional[Failure]:
    try:
        with open(os.path.join(run_dir(out, run), kFailedMarker), encoding="utf-8") as f:
            d = json.load(f)
        return Failure(int(d["exit_code"]), str(d["message"]), d.get("step"))
    except FileNotFoundError:
        return None
    except (ValueError, KeyError, TypeError):
        return Failure(-1, "unreadable failed marker")


def error_line(log_path: str) -> str:
    """The error rodd logged in its last attempt (``rodd.log``; spdlog's timestamp and level
    dropped), else the attempt's last line."""
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return ""
    starts = [k for k, ln in enumerate(lines) if ln.startswith("# ")]
    attempt = [ln for ln in lines[starts[-1] + 1 if starts else 0:] if ln.strip()]
    errors = [ln for ln in attempt if re.match(r"^\S+\s+(error|critical)\s", ln)]
    line = (errors or attempt or [""])[-1]
    m = re.match(r"^\S+\s+(?:trace|debug|info|warn|warning|error|critical)\s+(.*)$", line)
    return m.group(1) if m else line


def step_of(message: str) -> Optional[int]:
    m = re.search(r"\bstep (\d+)", message)
    return int(m.group(1)) if m else None


def record_failure(out: str, outcome: launcher.Outcome) -> Failure:
    d = launcher.run_dir(out, outcome.spec)
    code = outcome.exit_code if outcome.exit_code is not None else -1
    message = (f"killed by signal {-code}" if code < 0 else
               error_line(os.path.join(d, "rodd.log")) or f"rodd exited {code}")
    failure = Failure(code, message, step_of(message))
    study._write_atomic(os.path.join(d, kFailedMarker),
                        json.dumps({"exit_code": failure.exit_code, "message": failure.message,
                                    "step": failure.step, "wall_s": round(outcome.wall_s, 1)}) + "\n")
    return failure


def retire(out: str, run: ScanRun) -> str:
    """Moves a run's directory to ``retired/<name>.<k>`` (``--retry-failed``); returns where."""
    src = run_dir(out, run)
    base = os.path.join(out, kRetiredDir, run.name)
    k = 1
    while os.path.exists(f"{base}.{k}"):
        k += 1
    os.makedirs(os.path.dirname(base), exist_ok=True)
    shutil.move(src, f"{base}.{k}")
    return f"{base}.{k}"


# ---------------------------------------------------------------------------------------------
# Running


@dataclass
class ScanResult:
    outcomes: List[launcher.Outcome]
    skipped_failures: List[str]
    stopped_by: int = 0


def prepare(out: str, runs: Sequence[ScanRun], rodd: str) -> None:
    """Writes each run's config and has rodd check the ones that will run (before scan.json
    lists them, so that a rejected variant can be fixed under the same name)."""
    for run in runs:
        path = write_config(out, run)
        if not launcher.is_done(out, run.spec()) and read_failure(out, run) is None:
            check_config(rodd, path, run)


def run_scan(out: str, runs: Sequence[ScanRun], rodd: str, jobs: int = 2, threads: int = 1,
             autosave_every: float = kDefaultAutosave, retry_failed: bool = False,
             log: Callable[[str], None] = print) -> ScanResult:
    """Runs the grid's runs that are not finished (configs written by ``prepare``): done ones
    are skipped, ones that stopped on a simulation error too (unless ``retry_failed``: then
    they start afresh, the old directory retired), ones that failed otherwise (a rejected
    config, a kill) resume from their last checkpoint."""
    todo, skipped = [], []
    for run in runs:
        failure = read_failure(out, run)
        if failure is not None and failure.simulation_error and not retry_failed:
            skipped.append(run.name)
            continue
        if failure is not None and failure.simulation_error:
            log(f"  {run.name}: retrying from t = 0; the stopped run moved to {retire(out, run)}")
        elif failure is not None:
            os.remove(os.path.join(run_dir(out, run), kFailedMarker))
        todo.append(run)
    if skipped:
        log(f"{len(skipped)} run(s) stopped on a simulation error before and are not retried "
            "(--retry-failed starts them again): " + ", ".join(skipped))
    runner = launcher.Launcher(rodd, out, autosave_every, jobs=jobs, log=log, threads=threads)
    outcomes = runner.run([r.spec() for r in todo]) if todo else []
    for o in outcomes:
        if o.status == "failed":
            failure = record_failure(out, o)
            kind = ("stopped on a simulation error (recorded, not retried)"
                    if failure.simulation_error else f"failed (exit {failure.exit_code}; "
                    "resumes on the next invocation)")
            log(f"  {o.spec.name}: {kind}: {failure.message}")
    return ScanResult(outcomes, skipped, runner.stopped_by)


def total_cost_seconds(runs: Iterable[ScanRun]) -> float:
    return study.total_cost_seconds([r.spec() for r in runs])


__all__ = [
    "Failure", "Grid", "lock_out_dir", "Manifest", "ScanError", "ScanResult", "ScanRun", "Variant",
    "available_variants", "check_config", "check_names", "engine_defaults", "error_line", "expand", "load_variant",
    "make_grid", "number_list", "parse_change", "prepare", "read_failure", "read_grid_file",
    "record_failure",
    "run_name", "run_scan", "step_of", "write_config",
]


def record_invocation(out: str, line: str) -> None:
    """Appends one invocation's line to DIR/invocations.txt, flushed to disk: scan.md lists every
    command that put runs into DIR, not only the last (a directory is often filled by several)."""
    if "\n" in line:
        raise ValueError("an invocation line holds no newline")
    with open(os.path.join(out, kInvocations), "a", encoding="utf-8") as f:
        f.write(line + "\n")
        f.flush()
        os.fsync(f.fileno())


def read_invocations(out: str) -> List[str]:
    """The lines of DIR/invocations.txt, oldest first; none for a directory made before it."""
    try:
        with open(os.path.join(out, kInvocations), encoding="utf-8") as f:
            return [line.rstrip("\n") for line in f if line.strip()]
    except FileNotFoundError:
        return []


def invocation_header(invocations: Sequence[str]) -> List[str]:
    """The head of scan.md: every recorded invocation, oldest first; nothing for a directory
    made before invocations were recorded."""
    if not invocations:
        return []
    return ["Made by these invocations, oldest first:", ""] + [f"- {line}" for line in invocations]
