"""granular: deterministic DSMC of driven granular gases, from Python.

The Rust library behind the `granular` command line, called directly: the same
scene and seed give the same bits here as `granular run` gives (digest,
observables, histograms), whatever the thread count. Every measured number comes
with its standard error.

>>> import granular
>>> scene = granular.Scene.from_file("scenes/thermostat-2d.toml").with_(particles=1000)
>>> report = granular.run(scene, seed=7, progress=False)
>>> a2 = report.observables["a2"]
>>> a2.stderr > 0
True

The paths in the examples are relative to the repository's root, where the
shipped scenes (`scenes/`) and claims (`verification/claims/`) are.
`docs/python.md` describes the package; `docs/output.md` every observable.
"""

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _granular as _native

__version__: str = _native.__version__

__all__ = [
    "AuditResult",
    "ClaimVerdict",
    "Convergence",
    "Estimate",
    "Extrapolation",
    "Histogram",
    "InputError",
    "Reading",
    "Report",
    "Rung",
    "RunStopped",
    "Scene",
    "Trajectory",
    "audit",
    "converge",
    "run",
    "theory",
]

PathLike = Union[str, "os.PathLike[str]"]


class InputError(ValueError):
    """Bad input: a scene, key, value or argument the command line refuses.

    `str(error)` is the command line's one-line message (`granular` prints it
    after `error:` and exits with status 2): it names the file (or `--set`),
    the key and the allowed values.

    >>> try:
    ...     granular.Scene.from_file("scenes/thermostat-2d.toml").with_(**{"collision.alpha": 1.5})
    ... except granular.InputError as e:
    ...     print(e.key, "|", e)
    collision.alpha | scenes/thermostat-2d.toml: collision.alpha: must be a finite number in [0, 1] (got 1.5)
    """

    source: str
    """The file, or `--set`, that the bad input came from."""
    key: str
    """The dotted key, `line N` for a syntax error, or empty."""
    status: int
    """The command line's exit status for it (2)."""

    def __init__(self, message: str, source: str = "", key: str = "", status: int = 2) -> None:
        super().__init__(message)
        self.source = source
        self.key = key
        self.status = status


class RunStopped(RuntimeError):
    """A valid scene whose run could not go on faithfully (the command line's exit
    status 3): a temperature that runs away, a gas that freezes, a velocity that
    overflows. `str(error)` is the command line's one-line message;
    `error.report` holds what was measured before the stop (every replica cut to
    the snapshots all of them reached), or None if nothing could be.

    >>> scene = granular.Scene.from_file("scenes/multiplicative-2d.toml").with_(
    ...     particles=200, replicas=1, **{"forcing.delta": 1.6})
    >>> try:
    ...     granular.run(scene, progress=False)
    ... except granular.RunStopped as e:
    ...     print(str(e).split(":")[1].strip())
    no steady state
    """

    report: Optional["Report"]
    """What was measured before the stop, or None."""

    def __init__(self, message: str, report: Optional["Report"] = None) -> None:
        super().__init__(message)
        self.report = report


def _toml(value: Any) -> str:
    """A Python value as a TOML literal, as `--set key=value` reads it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a JSON string is a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml(v)}" for k, v in value.items()) + "}"
    raise InputError(f"--set: cannot write {value!r} ({type(value).__name__}) as a TOML value", "--set")


_SEED_MAX = 2**64 - 1


def _seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= _SEED_MAX:
        raise InputError(f"seed: must be an integer in [0, 2^64 − 1] (got {seed!r})", "seed")
    return int(seed)


class Scene:
    """A validated scene: the TOML file of `docs/scenes.md` with its overrides.

    Make one with from_file or from_toml; with_ gives a new scene with keys
    overridden as `--set` does. Scenes are values: a scene keeps the file's text
    as it was read, and nothing changes it after it is made.

    >>> scene = granular.Scene.from_file("scenes/thermostat-2d.toml")
    >>> scene.dimension, scene.particles, scene.replicas
    (2, 10000, 4)
    >>> scene.with_(**{"collision.alpha": 0.6}).to_dict()["collision"]
    {'rule': 'constant', 'alpha': 0.6}
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.NativeScene) -> None:
        """Private: use from_file or from_toml."""
        self._native = native

    @classmethod
    def from_file(cls, path: PathLike) -> "Scene":
        """Reads and validates a scene file (μ tables are read relative to it).

        >>> granular.Scene.from_file("scenes/rough-2d.toml").name
        'white-noise thermostat, rough discs, alpha_n 0.7, alpha_t 0'
        """
        return cls(_native.NativeScene.load(os.fspath(path), []))

    @classmethod
    def from_toml(cls, text: str, source: str = "<toml>", base_dir: PathLike = ".") -> "Scene":
        """Parses and validates scene text; `source` names it in error messages and
        μ tables are read relative to `base_dir`.

        >>> granular.Scene.from_toml('''
        ... dimension = 1
        ... particles = 500
        ... [collision]
        ... rule = "constant"
        ... alpha = 0.9
        ... [forcing]
        ... kind = "white-noise"
        ... strength = 1.0
        ... ''').to_dict()["sampling"]["samples"]
        100
        """
        return cls(_native.NativeScene.parse(text, source, os.fspath(base_dir), []))

    def with_(self, **overrides: Any) -> "Scene":
        """A new scene with keys overridden, as `--set key=value` does: a dotted
        key names a key of a table (pass it as `**{"collision.alpha": 0.7}`), a
        value is any bool, int, float, str, list or dict (written as TOML), and
        `seed` may be any integer in [0, 2^64 − 1] (as `--seed`). The result is
        validated; a bad value raises InputError.

        >>> s = granular.Scene.from_file("scenes/thermostat-2d.toml")
        >>> s.with_(particles=500, seed=2**64 - 1, **{"sampling.samples": 50}).overrides
        ('particles=500', 'sampling.samples=50')
        """
        seed = _seed(overrides.pop("seed")) if "seed" in overrides else None
        assignments = [f"{key}={_toml(value)}" for key, value in overrides.items()]
        return Scene(self._native.with_overrides(assignments, seed))

    def validate(self) -> None:
        """Checks the scene again, as `granular check` does (ranges, memory, a μ
        table file that may have changed since the scene was made); raises
        InputError if it no longer passes.

        >>> granular.Scene.from_file("scenes/thermostat-3d.toml").validate()
        """
        self._native.validate()

    def to_dict(self) -> Dict[str, Any]:
        """The scene as it runs, defaults and overrides applied: the `scene` of the
        JSON report.

        >>> granular.Scene.from_file("scenes/thermostat-1d.toml").to_dict()["forcing"]
        {'kind': 'white-noise', 'strength': 1.0}
        """
        result: Dict[str, Any] = json.loads(self._native.to_json())
        return result

    @property
    def name(self) -> str:
        """The scene's `name` (may be empty)."""
        return str(self.to_dict()["name"])

    @property
    def dimension(self) -> int:
        return int(self.to_dict()["dimension"])

    @property
    def particles(self) -> int:
        return int(self.to_dict()["particles"])

    @property
    def replicas(self) -> int:
        return int(self.to_dict()["replicas"])

    @property
    def seed(self) -> int:
        return int(self.to_dict()["seed"])

    @property
    def source(self) -> str:
        """The file, or `source` of from_toml, named in error messages."""
        return self._native.source_name

    @property
    def overrides(self) -> Tuple[str, ...]:
        """The `--set` assignments applied, in order (a seed is set apart)."""
        return tuple(self._native.overrides)

    def __repr__(self) -> str:
        parts = [repr(self.source)] + [repr(o) for o in self.overrides]
        return f"Scene({', '.join(parts)}, seed={self.seed})"


@dataclass(frozen=True)
class Estimate:
    """A time average with its error (`docs/output.md#error-bars`): `stderr`
    from the autocorrelation of the snapshot series pooled over replicas,
    `tau_int` its integrated autocorrelation time in snapshot intervals,
    `window` the summation window, `stderr_between_replicas` the scatter of
    the replica means (None for one replica), `reliable` False where the error
    may be too small or too uncertain (run longer), `dof` the error's effective
    degrees of freedom (Madras–Sokal; None for an exact value). None where the
    data cannot support a value (`Report.not_measured` says why).

    >>> e = granular.Estimate(0.25, 0.001, 1.2, 6, 0.0011, True)
    >>> str(e)
    '0.25 ± 0.001'
    """

    mean: Optional[float]
    stderr: Optional[float]
    tau_int: Optional[float]
    window: int
    stderr_between_replicas: Optional[float]
    reliable: bool
    dof: Optional[float] = None

    @classmethod
    def _from_json(cls, d: Mapping[str, Any]) -> "Estimate":
        return cls(d["mean"], d["stderr"], d["tau_int"], d["window"], d["stderr_between_replicas"], d["reliable"], d.get("dof"))

    def __str__(self) -> str:
        if self.mean is None:
            return "not measured"
        return f"{self.mean:.6g} ± {self.stderr:.2g}" if self.stderr is not None else f"{self.mean:.6g}"


@dataclass(frozen=True)
class Histogram:
    """A histogram of the run as numpy arrays: `edges` (bins + 1), the integer
    `counts` over all averaged snapshots and replicas and their errors
    `count_err`, the normalised `density` (P(c_x) per unit c_x for `c_x`,
    μ(α) per unit α for `alpha`) and its standard error `density_err`, and
    the fraction `outside` the edges. Errors are autocorrelation-corrected.

    >>> h = granular.run(granular.Scene.from_file("scenes/thermostat-2d.toml").with_(
    ...     particles=1000, **{"sampling.samples": 20}), progress=False).histograms["c_x"]
    >>> h.edges.shape, h.counts.shape, h.density.dtype
    ((101,), (100,), dtype('float64'))
    >>> bool(abs((h.density * h.widths).sum() + h.outside - 1) < 1e-9)
    True
    """

    edges: np.ndarray
    counts: np.ndarray
    count_err: np.ndarray
    density: np.ndarray
    density_err: np.ndarray
    outside: float

    @property
    def centres(self) -> np.ndarray:
        """The middle of each bin."""
        centres: np.ndarray = 0.5 * (self.edges[1:] + self.edges[:-1])
        return centres

    @property
    def widths(self) -> np.ndarray:
        """The width of each bin."""
        widths: np.ndarray = np.diff(self.edges)
        return widths


@dataclass(frozen=True)
class Trajectory:
    """T(t) at each snapshot (the replica means, with their standard errors: NaN
    for one replica), with `ln_temperature` and `ln_time`, which stay finite
    where T or t leave float64 (the plain values are then NaN).

    >>> r = granular.run(granular.Scene.from_file("scenes/free-cooling-2d.toml").with_(
    ...     particles=1000, **{"sampling.samples": 10}), progress=False)
    >>> t = r.trajectory
    >>> t.temperature.shape, bool((np.diff(t.temperature) < 0).all())  # Haff's law: it cools
    ((11,), True)
    """

    collisions_per_particle: np.ndarray
    time: np.ndarray
    time_err: np.ndarray
    temperature: np.ndarray
    temperature_err: np.ndarray
    ln_temperature: np.ndarray
    ln_time: np.ndarray


class Report:
    """The result of run: the JSON report of `granular run --json`
    (`docs/output.md`) with its main parts typed.

    `observables` maps each name to an Estimate, `histograms` each
    name (`c_x`; `alpha` for the random rules) to a Histogram;
    `theory` holds the analytic predictions for the same names. `json` is the
    whole report as a dict (every field, including any this class does not name),
    and to_json its text, identical to `granular run --json`'s.

    >>> r = granular.run(granular.Scene.from_file("scenes/thermostat-2d.toml").with_(
    ...     particles=1000, **{"sampling.samples": 20}), seed=3, progress=False)
    >>> len(r.digest), r.replicas, sorted(r.histograms)
    (16, 4, ['c_x'])
    >>> r.json["digest"] == r.digest
    True
    """

    def __init__(self, native: _native.NativeReport) -> None:
        """Private: run makes reports."""
        self._native = native
        self.json: Dict[str, Any] = json.loads(native.to_json())
        j = self.json
        self.scene: Dict[str, Any] = j["scene"]
        self.seed: int = j["seed"]
        self.replicas: int = j["replicas"]
        self.particles: int = j["particles"]
        self.dimension: int = j["dimension"]
        self.collisions: int = j["collisions"]
        self.collisions_per_particle: float = j["collisions_per_particle"]
        self.wall_seconds: float = j["wall_seconds"]
        self.digest: str = j["digest"]
        self.replica_digests: List[str] = j["replica_digests"]
        self.observables: Dict[str, Estimate] = {k: Estimate._from_json(v) for k, v in j["observables"].items()}
        self.not_measured: Dict[str, str] = j["not_measured"]
        self.theory: Dict[str, float] = j["theory"]
        self.histograms: Dict[str, Histogram] = {k: Histogram(**v) for k, v in native.histograms().items()}
        columns = native.trajectory()
        self.trajectory: Optional[Trajectory] = Trajectory(**columns) if columns is not None else None
        self.tails: Optional[Dict[str, Any]] = j.get("tails")
        self.diagnostics: Dict[str, Any] = j["diagnostics"]
        self.warnings: List[str] = j["diagnostics"]["warnings"]

    def to_json(self) -> str:
        """The report as `granular run --json` prints it (without its final newline)."""
        return self._native.to_json()

    def summary(self) -> str:
        """The readable summary `granular run` prints: each observable with its
        error, the theory and the deviation in standard errors."""
        return self._native.summary()

    def __repr__(self) -> str:
        name = self.scene.get("name") or "(unnamed scene)"
        return f"<granular.Report {name!r}: seed {self.seed}, {self.replicas} × {self.particles} particles, digest {self.digest}>"


class _ProgressBar:
    """A one-line bar on stderr, shown only where a person watches (stderr is a
    terminal, or a Jupyter kernel's output) and only once the call has lasted a
    second, as the command line's."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.start = time.monotonic()
        self.drawn = 0.0
        self.width = 0  # of the line drawn last; 0 while nothing is shown

    @staticmethod
    def attached() -> bool:
        """Whether a terminal or a notebook is there to see a bar."""
        stream = sys.stderr
        if stream is not None and hasattr(stream, "isatty") and stream.isatty():
            return True
        ipython = sys.modules.get("IPython")
        shell = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
        return getattr(shell, "kernel", None) is not None

    @classmethod
    def maybe(cls, progress: bool, what: str) -> Optional["_ProgressBar"]:
        return cls(what) if progress and cls.attached() else None

    def __call__(self, done: float, total: float) -> None:
        now = time.monotonic()
        elapsed = now - self.start
        if elapsed < 1.0 or now - self.drawn < 0.1:
            return
        fraction = min(done / total, 1.0) if total > 0 else 0.0
        eta = f", eta {elapsed * (1 - fraction) / fraction:.0f} s" if fraction > 0 else ""
        filled = int(40 * fraction)
        line = f"{self.what}: [{'#' * filled}{'-' * (40 - filled)}] {100 * fraction:3.0f}% {elapsed:.0f} s{eta}"
        sys.stderr.write("\r" + line.ljust(self.width))
        sys.stderr.flush()
        self.drawn, self.width = now, max(self.width, len(line))

    def close(self) -> None:
        if self.width:
            sys.stderr.write("\r" + " " * self.width + "\r")
            sys.stderr.flush()


def _threads(threads: Optional[int]) -> Optional[int]:
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise InputError(f"threads: must be an integer ≥ 1 (got {threads!r})", "threads")
    return threads


def _call(what: str, progress: bool, call: Callable[[Optional[Callable[[float, float], None]]], Any]) -> Any:
    bar = _ProgressBar.maybe(progress, what)
    try:
        return call(bar)
    finally:
        if bar is not None:
            bar.close()


def run(
    scene: Scene,
    seed: Optional[int] = None,
    replicas: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = True,
) -> Report:
    """Runs a scene and returns its Report, as `granular run` does.

    scene     a Scene (Scene.from_file, Scene.from_toml, scene.with_)
    seed      replaces the scene's seed (any integer in [0, 2^64 − 1]), as --seed
    replicas  replaces its number of replicas, as --replicas
    threads   worker threads (default: all cores); no result depends on it
    progress  a progress bar on stderr, shown only when stderr is a terminal or
              a notebook and the run lasts more than a second

    The Report has the observables (name → Estimate: mean, stderr, tau_int, ...),
    the histograms as numpy arrays, the trajectory T(t), digest and warnings;
    report.to_json() is what `granular run --json` prints, the wall times apart.

    The GIL is released while the run works. Ctrl-C stops it within a chunk of
    collisions and raises KeyboardInterrupt. Bad input raises InputError (a
    ValueError) with the command line's one-line message; a run that cannot go on
    faithfully raises RunStopped, whose report holds what was measured.

    The same scene and seed give the same bits on any number of threads:

    >>> scene = granular.Scene.from_file("scenes/thermostat-2d.toml").with_(particles=1000)
    >>> one = granular.run(scene, seed=5, threads=1, progress=False)
    >>> two = granular.run(scene, seed=5, threads=2, progress=False)
    >>> one.digest == two.digest and one.observables["a2"] == two.observables["a2"]
    True
    """
    if seed is not None or replicas is not None:
        changes: Dict[str, Any] = {}
        if seed is not None:
            changes["seed"] = seed
        if replicas is not None:
            changes["replicas"] = replicas
        scene = scene.with_(**changes)
    threads = _threads(threads)
    native, stopped = _call("granular.run", progress, lambda bar: _native.run_scene(scene._native, threads, bar))
    report = Report(native) if native is not None else None
    if stopped is not None:
        raise RunStopped(stopped, report)
    assert report is not None, "a run that did not stop has a report"
    return report


def theory(scene: Scene) -> Dict[str, float]:
    """The analytic predictions that apply to a scene (PHYSICS.md §6), by the names
    of the observables they predict, as `granular theory --json`.

    >>> t = granular.theory(granular.Scene.from_file("scenes/thermostat-2d.toml"))
    >>> round(t["a2"], 5)
    -0.01349
    """
    return {name: value for name, value, _ in _native.predictions(scene._native)}


@dataclass(frozen=True)
class Reading:
    """A claim judged under one reading of the paper's words: its verdict, the
    deciding value with its error and criterion, and the claim's checks it uses
    (1-based).

    >>> claim = granular.audit(only=4, progress=False)["rods-underpopulated"]
    >>> reading = claim.readings[0]
    >>> reading.name, reading.verdict == claim.verdict, reading.checks
    ('as worded', True, (1, 2, 3))
    """

    name: str
    why: str
    verdict: str
    measured: Optional[float]
    stderr: Optional[float]
    criterion: str
    deciding: str
    checks: Tuple[int, ...]


@dataclass(frozen=True)
class ClaimVerdict:
    """One claim of the audit: `verdict` is `supported`, `contradicted`,
    `inconclusive`, `not implemented` or `depends on reading` (then each of
    `readings` has its own); `measured ± stderr` is the deciding value against
    `criterion`. `json` holds every field of the claim's entry in
    `audit.json`, its checks and runs included.

    >>> claim = granular.audit(only=4, progress=False)["rods-underpopulated"]
    >>> claim.claim, claim.verdict, claim.criterion
    (4, 'supported', '< 0 at 3σ + 0.001 (6 looks: 3.51σ at ∞ dof)')
    >>> [check["verdict"] for check in claim.json["checks"]]
    ['supported', 'supported', 'supported']
    """

    id: str
    claim: int
    statement: str
    verdict: str
    measured: Optional[float]
    stderr: Optional[float]
    criterion: str
    deciding: str
    wall_seconds: float
    #: stages its last check ran, and the audit's elapsed seconds when it was decided
    stages: int
    decided_after_seconds: float
    readings: Tuple[Reading, ...]
    json: Dict[str, Any]

    @classmethod
    def _from_json(cls, c: Dict[str, Any]) -> "ClaimVerdict":
        readings = tuple(
            Reading(r["name"], r["why"], r["verdict"], r["measured"], r["stderr"], r["criterion"], r["deciding"], tuple(r["checks"]))
            for r in c["readings"]
        )
        return cls(c["id"], c["claim"], c["statement"], c["verdict"], c["measured"], c["stderr"], c["criterion"], c["deciding"], c["wall_seconds"], c["stages"], c["decided_after_seconds"], readings, c)


class AuditResult:
    """The result of audit: `claims` in file order (also by id:
    `result["kurtosis-sign"]`), the whole result as `json` (the JSON of
    `granular audit --json`, without figures), to_json and the verdict
    table the command line prints.

    >>> result = granular.audit(only=[4, 5], progress=False)
    >>> [(c.claim, c.verdict) for c in result.claims]
    [(4, 'supported'), (5, 'contradicted')]
    >>> print(result.table().splitlines()[0].split())
    ['#', 'claim', 'measured', '±', 'stderr', 'criterion', 'verdict', 'stages', 'verdict/s']
    """

    def __init__(self, text: str, table: str) -> None:
        """Private: audit makes it."""
        self._text = text
        self._table = table
        self.json: Dict[str, Any] = json.loads(text)
        self.budget: str = self.json["budget"]
        self.wall_seconds: float = self.json["wall_seconds"]
        self.claims: List[ClaimVerdict] = [ClaimVerdict._from_json(c) for c in self.json["claims"]]

    def __getitem__(self, claim_id: str) -> ClaimVerdict:
        for c in self.claims:
            if c.id == claim_id:
                return c
        raise KeyError(claim_id)

    def to_json(self) -> str:
        return self._text

    def table(self) -> str:
        return self._table

    def __repr__(self) -> str:
        verdicts = ", ".join(f"{c.id}: {c.verdict}" for c in self.claims)
        return f"<granular.AuditResult {self.budget} budget, {len(self.claims)} claims ({verdicts})>"


def audit(
    only: Union[None, str, int, Sequence[Union[str, int]]] = None,
    budget: str = "quick",
    claims: PathLike = "verification/claims",
    threads: Optional[int] = None,
    progress: bool = True,
) -> AuditResult:
    """The claims audit, as `granular audit` runs it: every claim file of
    `claims`, judged claim by claim and reading by reading.

    only      claims by id or number (one, or a list); default: all
    budget    "quick" (up to 4 stages) or "full" (up to 6; the committed report):
              each check stops at the first stage that decides it
    claims    the directory of claim files, relative to the current directory
    threads   worker threads (default: all cores); no result depends on it
    progress  a progress bar, as for run

    Returns an AuditResult (claims → ClaimVerdict → Reading). It writes no
    files: `granular audit` writes audit.md and the figures. The GIL is released;
    Ctrl-C raises KeyboardInterrupt; a bad claim file raises InputError.

    >>> result = granular.audit(only=4, progress=False)
    >>> claim = result["rods-underpopulated"]
    >>> claim.verdict, [r.name for r in claim.readings]
    ('supported', ['as worded'])
    """
    if only is None:
        selection: List[str] = []
    elif isinstance(only, (str, int)):
        selection = [str(only)]
    else:
        selection = [str(o) for o in only]
    threads = _threads(threads)
    text, table = _call("granular.audit", progress, lambda bar: _native.run_audit(os.fspath(claims), budget, selection, threads, bar))
    return AuditResult(text, table)


@dataclass(frozen=True)
class Rung:
    """One run of a convergence ladder (`samples`, `particles` or `step`):
    its budget, wall time, value ± stderr and deviation from theory in standard
    errors (None without a prediction); see Convergence for an example.

    >>> granular.Rung("samples", None, 1000, 50, 0.2, -0.015, 0.002, -0.8).value
    -0.015
    """

    ladder: str
    step: Optional[float]
    particles: int
    samples: int
    wall_seconds: float
    value: float
    stderr: float
    deviation: Optional[float]


@dataclass(frozen=True)
class Extrapolation:
    """A weighted linear fit value = v + slope·x (x = 1/N or the step), evaluated
    at x = 0, with its χ² and degrees of freedom; see Convergence for an example.

    >>> e = granular.Extrapolation(1.594, 0.0009, -0.098, 0.018, 106.1, 2)
    >>> e.chi2 / e.dof > 1  # the fit's errors are too small: this ladder cannot resolve it
    True
    """

    value: float
    stderr: float
    slope: float
    slope_stderr: float
    chi2: float
    dof: int


class Convergence:
    """The result of converge (the JSON of `granular converge --json` as
    `json`): the `rungs`, the fitted exponent of stderr ∝ time^p with its error
    (`time_exponent`, −1/2 expected), the N → ∞ `extrapolation` and, on the step
    ladder, the step → 0 `step_extrapolation`.

    >>> scene = granular.Scene.from_file("scenes/thermostat-2d.toml").with_(
    ...     particles=1000, replicas=2, **{"sampling.samples": 40})
    >>> c = granular.converge(scene, "a2", rungs=2, progress=False)
    >>> [(r.ladder, r.particles, r.samples) for r in c.rungs]
    [('samples', 1000, 20), ('samples', 1000, 40), ('particles', 500, 40), ('particles', 1000, 40)]
    >>> c.theory == granular.theory(scene)["a2"]
    True
    """

    def __init__(self, text: str, summary: str) -> None:
        """Private: converge makes it."""
        self._text = text
        self._summary = summary
        self.json: Dict[str, Any] = json.loads(text)
        j = self.json
        self.observable: str = j["observable"]
        self.theory: Optional[float] = j["theory"]
        self.rungs: List[Rung] = [Rung(r["ladder"], r.get("step"), r["particles"], r["samples"], r["wall_seconds"], r["value"], r["stderr"], r["deviation"]) for r in j["rungs"]]
        te = j.get("time_exponent")
        self.time_exponent: Optional[Tuple[float, float]] = (te[0], te[1]) if te is not None else None
        self.extrapolation: Optional[Extrapolation] = Extrapolation(**j["extrapolation"]) if j.get("extrapolation") else None
        self.step_extrapolation: Optional[Extrapolation] = Extrapolation(**j["step_extrapolation"]) if j.get("step_extrapolation") else None

    def to_json(self) -> str:
        return self._text

    def summary(self) -> str:
        """The table `granular converge` prints."""
        return self._summary


def converge(
    scene: Scene,
    observable: str,
    rungs: int = 4,
    ladder: str = "budget",
    threads: Optional[int] = None,
    progress: bool = True,
) -> Convergence:
    """Error against run time for one observable, as `granular converge`.

    scene       a Scene: its own budget is the ladder's largest rung
    observable  any observable the scene measures (a2, temperature, ...)
    rungs       rungs per ladder, 2 … 12
    ladder      "budget": fewer snapshots at fixed N, then fewer particles at
                fixed snapshots (the N → ∞ extrapolation); "step": forcing.step
                halved at each rung (multiplicative driving; step → 0)
    threads, progress  as for run

    Returns a Convergence. The GIL is released; Ctrl-C raises KeyboardInterrupt;
    bad input raises InputError.

    >>> scene = granular.Scene.from_file("scenes/thermostat-2d.toml").with_(particles=1000)
    >>> c = granular.converge(scene, "a2", rungs=3, progress=False)
    >>> c.extrapolation.value, c.extrapolation.stderr  # a2 at N → ∞  # doctest: +ELLIPSIS
    (-0.01..., 0.00...)
    """
    if ladder not in ("budget", "step"):
        raise InputError(f'ladder: must be "budget" or "step" (got {ladder!r})', "ladder")
    threads = _threads(threads)
    text, summary = _call("granular.converge", progress, lambda bar: _native.run_converge(scene._native, observable, rungs, ladder, threads, bar))
    return Convergence(text, summary)
