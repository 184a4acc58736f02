"""Running the study's batch runs with ``rodd``, a few at a time, resumably.

Each run has its own data directory ``<out>/runs/<name>`` and runs as

    rodd --batch --until T --config <out>/configs/<name>.toml --data-dir <out>/runs/<name>
         --restart auto --autosave-every Δ --threads 1 [--set T:mu=V ...]

so an interrupted run continues from its newest checkpoint when the study is started again.
A run that reached ``--until`` (exit 0 and ``state_hash=`` on stdout) gets a ``done`` marker
holding its state hash and that ``until``; runs with the marker are never redone, unless they
are now asked to go further than the marker's ``until`` (then rodd continues them from their
final checkpoint). stdout and stderr of each attempt are appended to ``rodd.out`` and
``rodd.log`` in the run's directory.

Progress: a line per run started and finished, with the elapsed time and an estimate of the
time left (the cost model of ``RunSpec.cost_seconds``, scaled by the wall time the runs
finished so far took against it).

SIGINT or SIGTERM to the launcher forwards SIGTERM to the running rodd processes (each writes
a checkpoint and exits 0) and stops; the same command resumes.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence

from .study import RunSpec, short_duration, kConfigDir, kRunDir, rodd_arguments

kDoneMarker = "done"
kEnvRodd = "RODD"


class LaunchError(RuntimeError):
    """The study cannot start its runs (no rodd, unusable directory)."""


def find_rodd(explicit: Optional[str], repo_root: str) -> str:
    """The rodd executable: ``--rodd PATH``, else ``$RODD``, else ``build/bin/rodd`` in the repo."""
    candidates = []
    if explicit:
        candidates.append(("--rodd", explicit))
    elif os.environ.get(kEnvRodd):
        candidates.append(("$RODD", os.environ[kEnvRodd]))
    else:
        candidates.append(("the repository's build", os.path.join(repo_root, "build", "bin", "rodd")))
    source, path = candidates[0]
    path = os.path.abspath(path)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise LaunchError(
            f"rodd not found at {path} (from {source}): build it (deploy/build.sh, or cmake "
            "--build <dir> --target rodd) and pass --rodd PATH or set RODD=PATH"
        )
    return path


def run_dir(out: str, spec: RunSpec) -> str:
    return os.path.join(out, kRunDir, spec.name)


def done_until(out: str, spec: RunSpec) -> Optional[float]:
    """The ``until`` a finished run reached (its done marker), inf for a marker without one,
    None when the run has no done marker."""
    try:
        with open(os.path.join(run_dir(out, spec), kDoneMarker), encoding="utf-8") as f:
            lines = f.read().splitlines()
    except FileNotFoundError:
        return None
    for line in lines:
        if line.startswith("until="):
            try:
                return float(line[len("until="):])
            except ValueError:
                break
    return float("inf")


def is_done(out: str, spec: RunSpec) -> bool:
    """The run has a done marker for at least ``spec.until``."""
    reached = done_until(out, spec)
    return reached is not None and reached >= spec.until - 1e-9


# '42 s', '12 min', '3.4 h': the study's own wording for durations.
format_duration = short_duration


@dataclass
class Outcome:
    """What became of one run in this invocation."""

    spec: RunSpec
    status: str            # "done" (finished now), "skipped" (done before), "failed", "stopped"
    exit_code: Optional[int] = None
    wall_s: float = 0.0
    message: str = ""


@dataclass
class _Active:
    spec: RunSpec
    proc: subprocess.Popen
    started: float
    out_file: object
    err_file: object
    asked_to_stop: bool = False


def _tail(path: str, lines: int = 6) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return "".join(f.readlines()[-lines:]).rstrip()
    except OSError:
        return ""


class Launcher:
    """Runs the not-yet-done specs, at most ``jobs`` at once, most expensive first."""

    def __init__(
        self,
        rodd: str,
        out: str,
        autosave_every: float,
        jobs: int = 2,
        log: Callable[[str], None] = print,
        threads: int = 1,
    ):
        if jobs < 1:
            raise LaunchError(f"--jobs must be at least 1 (got {jobs})")
        if threads < 1:
            raise LaunchError(f"--threads must be at least 1 (got {threads})")
        self.rodd = rodd
        self.out = os.path.abspath(out)
        self.autosave_every = autosave_every
        self.jobs = jobs
        self.threads = threads
        self.log = log
        self._stop_signal = 0
        # Wall seconds and cost-model seconds of the runs finished in this invocation.
        self._calibration = [0.0, 0.0]

    def _command(self, spec: RunSpec) -> List[str]:
        config = os.path.join(self.out, kConfigDir, spec.name + ".toml")
        args = rodd_arguments(spec, config, run_dir(self.out, spec), self.autosave_every)
        return [self.rodd] + args + ["--threads", str(self.threads)]

    def _seconds_left(self, pending: Sequence[RunSpec], active: Sequence[_Active]) -> float:
        """Wall time until every pending and active run is finished, by the cost model scaled
        by the runs finished so far (wall / model); 1 before any has finished."""
        wall, model = self._calibration
        scale = wall / model if model > 0 else 1.0
        now = time.monotonic()
        running = [max(0.0, a.spec.cost_seconds() * scale - (now - a.started)) for a in active]
        work = sum(s.cost_seconds() * scale for s in pending) + sum(running)
        return max(work / self.jobs, max(running, default=0.0))

    def _progress(self, t0: float, pending, active) -> str:
        left = self._seconds_left(pending, active)
        return (f"{format_duration(time.monotonic() - t0)} elapsed, "
                f"ETA {format_duration(left) if pending or active else 'now'}")

    def _start(self, spec: RunSpec) -> _Active:
        d = run_dir(self.out, spec)
        os.makedirs(d, exist_ok=True)
        out_file = open(os.path.join(d, "rodd.out"), "a", encoding="utf-8")
        err_file = open(os.path.join(d, "rodd.log"), "a", encoding="utf-8")
        cmd = self._command(spec)
        err_file.write("# " + " ".join(cmd) + "\n")
        err_file.flush()
        # Its own session: a Ctrl-C in the terminal reaches only the launcher, which then asks
        # each rodd once (SIGTERM) to checkpoint; a second SIGINT would make rodd exit at once.
        proc = subprocess.Popen(
            cmd, stdout=out_file, stderr=err_file, stdin=subprocess.DEVNULL, start_new_session=True
        )
        return _Active(spec, proc, time.monotonic(), out_file, err_file)

    def _finish(self, a: _Active) -> Outcome:
        a.out_file.close()
        a.err_file.close()
        code = a.proc.returncode
        wall = time.monotonic() - a.started
        d = run_dir(self.out, a.spec)
        out_text = _tail(os.path.join(d, "rodd.out"), 3)
        hashes = [ln for ln in out_text.splitlines() if ln.startswith("state_hash=")]
        if code == 0 and hashes and not self._stop_signal:
            tmp = os.path.join(d, kDoneMarker + ".tmp")
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(f"{hashes[-1]}\nuntil={a.spec.until}\nwall_s={wall:.1f}\n")
            os.replace(tmp, os.path.join(d, kDoneMarker))
            return Outcome(a.spec, "done", code, wall)
        if self._stop_signal or (code == 0 and not hashes):
            return Outcome(a.spec, "stopped", code, wall, "checkpointed; resumes on the next start")
        return Outcome(
            a.spec, "failed", code, wall,
            f"rodd exited {code}; last lines of {os.path.join(d, 'rodd.log')}:\n"
            + _tail(os.path.join(d, "rodd.log")),
        )

    def _on_signal(self, signo, _frame) -> None:
        self._stop_signal = signo

    def run(self, specs: Sequence[RunSpec]) -> List[Outcome]:
        """Run every spec without a done marker; returns one Outcome per spec."""
        outcomes: Dict[str, Outcome] = {}
        pending = []
        for s in specs:
            if is_done(self.out, s):
                outcomes[s.name] = Outcome(s, "skipped")
            else:
                pending.append(s)
        # Longest first: with two slots the makespan is then at most 4/3 of the optimum.
        pending.sort(key=lambda s: s.cost_seconds(), reverse=True)
        total = len(pending)
        if total == 0:
            self.log(f"all {len(specs)} runs are done already")
            return [outcomes[s.name] for s in specs]
        self.log(
            f"{total} of {len(specs)} runs to do ({len(specs) - total} done before), "
            f"{self.jobs} at a time"
        )
        previous = {
            sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)
        }
        active: List[_Active] = []
        t0 = time.monotonic()
        finished = 0
        try:
            while pending or active:
                if self._stop_signal:
                    for a in active:
                        if a.proc.poll() is None and not a.asked_to_stop:
                            a.proc.send_signal(signal.SIGTERM)  # once: rodd checkpoints, exits 0
                            a.asked_to_stop = True
                    pending.clear()
                while pending and len(active) < self.jobs and not self._stop_signal:
                    spec = pending.pop(0)
                    active.append(self._start(spec))
                    self.log(f"  start {spec.name} (until t={spec.until:g}) "
                             f"[{self._progress(t0, pending, active)}]")
                still = []
                for a in active:
                    if a.proc.poll() is None:
                        still.append(a)
                        continue
                    o = self._finish(a)
                    outcomes[a.spec.name] = o
                    finished += 1
                    if o.status == "done":
                        self._calibration[0] += o.wall_s
                        self._calibration[1] += a.spec.cost_seconds()
                    others = [b for b in active if b is not a and b.proc.returncode is None]
                    self.log(
                        f"  {o.status} {a.spec.name} in {o.wall_s:.0f} s "
                        f"[{finished}/{total}, {self._progress(t0, pending, others)}]"
                        + (f"\n{o.message}" if o.status == "failed" else "")
                    )
                active = still
                if active:
                    time.sleep(0.2)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        for s in specs:
            outcomes.setdefault(s.name, Outcome(s, "stopped", message="not started"))
        return [outcomes[s.name] for s in specs]

    @property
    def stopped_by(self) -> int:
        return self._stop_signal
