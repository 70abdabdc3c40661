"""The Python API: lbcl-mj from a notebook or a script — the computations the CLI runs (the
CLI is a thin layer over these), in memory, with files only when asked (docs/api.md).

    import lbcl_mj
    sc = lbcl_mj.load_scenario("arm/circular", changes={"sim.duration": 20.0})
    r = lbcl_mj.run(sc, law="alg1", seed=0)           # a Run: metrics, series, θ̂(0), θ̂(T)
    r.metrics["rms_f"], r.units["f"]                  # 0.33…, "rad/s²"
    df = r.to_dataframe()                             # one row per control step
    r.save("out/my_run")                              # the files `lbcl-mj run` writes
    c = lbcl_mj.compare(sc, seeds=range(3))           # every law from the same θ̂(0)
    print(c.report()); c.save("out/my_compare")       # report.md, results, figures, .rrd
    lbcl_mj.load("out/my_run")                        # a Run again; any CLI folder loads

Scenarios are paths or shipped names (``arm/circular``, ``scenarios/arm/circular.toml``)
and ``changes`` are dotted keys validated as if the file said them (``--set`` on the CLI).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.runs import UNITS, RunResult, load_theta0, run_record, write_run
from lbcl_mj.runs import run as _run
from lbcl_mj.scenario import Scenario, scenario_from_dict
from lbcl_mj.scenario import load_scenario as _load
from lbcl_mj.studies import compare as _compare_study

Array = np.ndarray


def load_scenario(
    scenario: str | Path | Scenario, changes: Mapping[str, Any] | None = None
) -> Scenario:
    """A validated scenario from a path or a shipped name; ``changes`` ({"section.key": value})
    as if the file said them. A :class:`Scenario` given with changes is loaded again from its
    file with its own changes and these."""
    changes = _changes(changes)
    if isinstance(scenario, Scenario):
        if not changes:
            return scenario
        return _load(scenario_file(scenario), {**dict(scenario.changes), **changes})
    if not isinstance(scenario, str | Path):
        raise ConfigError(
            f"scenario: expected a path, a shipped name or a Scenario, got {scenario!r}"
        )
    return _load(scenario, changes)


def _changes(changes: Any) -> dict[str, Any]:
    """``changes`` as {"section.key": value}; one error naming the argument otherwise."""
    if changes is None:
        return {}
    if not isinstance(changes, Mapping):
        raise ConfigError(
            f'changes: expected a mapping {{"section.key": value}}, got {type(changes).__name__}'
        )
    bad = [k for k in changes if not isinstance(k, str) or not k]
    if bad:
        raise ConfigError(
            f'changes: keys are dotted scenario keys ("sim.duration"), got {bad[0]!r}'
        )
    return dict(changes)


def _seed(seed: Any) -> int | None:
    """A seed: None or an int ≥ 0; one error naming the argument otherwise."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ConfigError(f"seed: expected an integer ≥ 0, got {seed!r}")
    return int(seed)


def scenario_file(sc: Scenario) -> Path:
    """The file a scenario was loaded from."""
    return Path(sc.base_dir) / Path(sc.source).name


def _same_arrays(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """The same keys, and every array equal to the bit (NaN equal to NaN)."""
    if a.keys() != b.keys():
        return False
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.shape != y.shape or x.dtype.kind != y.dtype.kind:
            return False
        if not np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"):
            return False
    return True


def _same_metrics(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """The same keys and values, a NaN equal to None (strict JSON's NaN) or to NaN."""

    def missing(v: Any) -> bool:
        return v is None or (isinstance(v, float) and v != v)

    if a.keys() != b.keys():
        return False
    return all((missing(a[k]) and missing(b[k])) or a[k] == b[k] for k in a)


@dataclass(frozen=True, kw_only=True)
class Run:
    """One run: its scenario, law and seed, metrics (D6), the series (``units`` names each
    one's unit), θ̂(0) and θ̂(T), and how it ended."""

    scenario: Scenario = field(repr=False)
    law: str
    seed: int | None  # θ̂(0)'s seed, None when θ̂(0) came from a file
    metrics: dict[str, Any] = field(repr=False)
    series: dict[str, Array] = field(repr=False)  # (K,), (K, n) or (K, ρ) per control step
    theta0: Array = field(repr=False)
    theta_final: Array = field(repr=False)
    diverged: bool = False
    reason: str | None = None
    interrupted: bool = False
    theta0_source: str = ""

    def __repr__(self) -> str:
        m = self.metrics
        end = f"diverged: {self.reason}" if self.diverged else f"{m.get('steps')} steps"
        return (
            f"Run({self.scenario.name}, {self.law}, seed {self.seed}: rms_e = {m['rms_e']:.4g} "
            f"rad, rms_f = {m['rms_f']:.4g} rad/s², {end})"
        )

    def __eq__(self, other: object) -> bool:
        """The same run: scenario, law, seed and ending; every series, θ̂(0) and θ̂(T) to the
        bit (NaN equal to NaN); every metric equal, a NaN equal to the None that strict JSON
        writes for it — so a Run saved and loaded equals the one that wrote it."""
        if not isinstance(other, Run):
            return NotImplemented
        same = (self.scenario, self.law, self.seed, self.diverged, self.reason) == (
            other.scenario, other.law, other.seed, other.diverged, other.reason
        )  # fmt: skip
        return (
            same
            and self.interrupted == other.interrupted
            and _same_arrays(self.series, other.series)
            and _same_arrays(
                {"0": self.theta0, "T": self.theta_final},
                {"0": other.theta0, "T": other.theta_final},
            )
            and _same_metrics(self.metrics, other.metrics)
        )

    __hash__ = None  # mutable arrays inside: not hashable

    @property
    def units(self) -> dict[str, str]:
        """The unit of every series (rad, rad/s and N m for a hinge; m, m/s and N for a slide)."""
        return {k: UNITS.get(k, "-") for k in self.series}

    def to_dataframe(self, theta: bool = False):
        """The series as a pandas DataFrame, one row per control step indexed by t [s]; a
        per-joint series is one column per joint (``q[1]``, ``q[2]``, …); θ̂'s ρ columns only
        with ``theta=True``. ``df.attrs["units"]`` maps every column to its unit."""
        import pandas as pd

        columns, units = {}, {}
        for name, values in self.series.items():
            if name == "t" or (name == "theta" and not theta):
                continue
            v = np.asarray(values)
            if v.ndim == 1:
                columns[name], units[name] = v, UNITS.get(name, "-")
            else:
                for j in range(v.shape[1]):
                    col = f"{name}[{j + 1}]"
                    columns[col], units[col] = v[:, j], UNITS.get(name, "-")
        df = pd.DataFrame(columns, index=pd.Index(self.series["t"], name="t"))
        df.attrs["units"] = {"t": "s", **units}
        return df

    def result(self) -> RunResult:
        return RunResult(
            self.metrics,
            self.series,
            self.theta_final,
            self.diverged,
            self.reason,
            self.interrupted,
        )

    def save(self, out: str | Path) -> Path:
        """Write ``results.json``, ``series.npz``, ``theta0.npy``, ``theta_final.npy`` into
        ``out`` (atomically; what ``lbcl-mj run`` writes)."""
        out = Path(out)
        record = run_record(self.scenario, self.law, self.seed, self.result(), self.theta0_source)
        write_run(out, record, self.result(), self.theta0)
        return out


def run(
    scenario: str | Path | Scenario,
    *,
    law: str | None = None,
    seed: int | None = None,
    theta0: Array | str | Path | None = None,
    changes: Mapping[str, Any] | None = None,
) -> Run:
    """One run (the scenario's law and seed unless given); θ̂(0) from ``seed``, or given (an
    array of length ρ or a ``.npy`` file). Bit for bit the CLI's ``run``."""
    sc = load_scenario(scenario, changes)
    law = law or sc.law
    seed = sc.seed if _seed(seed) is None else int(seed)
    given = theta0 is not None
    source = f"uniform, seed {seed}"
    if isinstance(theta0, str | Path):
        from lbcl_mj.sim import build_network

        source = str(theta0)
        theta0 = load_theta0(theta0, build_network(sc, len(sc.initial.q)).rho)
    elif theta0 is not None:
        source = "given"
        theta0 = np.asarray(theta0)
        if theta0.dtype.kind not in "fiu" or not np.all(np.isfinite(theta0)):
            raise ConfigError("theta0: expected finite real numbers (no NaN or inf)")
    result, theta0 = _run(sc, law, seed, theta0)
    return Run(
        scenario=sc,
        law=law,
        seed=None if given else seed,
        metrics=result.metrics,
        series=result.series,
        theta0=theta0,
        theta_final=result.theta_final,
        diverged=result.diverged,
        reason=result.reason,
        interrupted=result.interrupted,
        theta0_source=source,
    )


@dataclass(frozen=True)
class Comparison:
    """A comparison in memory (``studies.compare.Comparison`` as ``.study``): its report, its
    figures and its files on demand."""

    study: _compare_study.Comparison

    def __repr__(self) -> str:
        """One line: the scenario, laws × seeds, and each law's median near-data error."""
        st = self.study
        near = ", ".join(
            f"{law} {np.median([m['f_band0'] for m in ms]):.3g}" for law, ms in st.runs.items()
        )
        k = len(st.seeds)
        return (
            f"Comparison({st.scenario.name}: {len(st.laws)} laws × {k} seed{'s' * (k > 1)}; "
            f"median error near the data [rad/s²]: {near})"
        )

    def _repr_html_(self) -> str:
        """The headline metrics per law (medians over seeds) as an HTML table (notebooks)."""
        keys = ("f_band0", "f_band_omega", "rms_f", "rms_e")
        df = self.to_dataframe()[list(keys)].groupby(level="law", sort=False).median()
        return f"<p>{self!r}</p>" + df.to_html(float_format=lambda v: f"{v:.4g}")

    @property
    def runs(self) -> dict[str, list[dict[str, Any]]]:
        """law → the metrics of every seed, in seed order."""
        return self.study.runs

    def report(self) -> str:
        """``report.md``'s text (without the figures' and the recording's lines)."""
        from lbcl_mj.report.compare import report_text

        return report_text(self.study)

    def figures(self, out: str | Path) -> list[Path]:
        """Draw the figures into ``out``; their paths."""
        from lbcl_mj.report.compare import write_figures

        return write_figures(self.study, Path(out))

    def save(self, out: str | Path, record: bool = True) -> Path:
        """Everything ``lbcl-mj compare`` writes (report, results, figures, recording)."""
        from lbcl_mj.report.compare import write_comparison

        write_comparison(self.study, out, record)
        return Path(out)

    def to_dataframe(self):
        """One row per (law, seed): every scalar metric."""
        import pandas as pd

        rows = [
            {"law": law, "seed": seed, **{k: v for k, v in m.items() if np.isscalar(v)}}
            for law, ms in self.runs.items()
            for seed, m in zip(self.study.seeds, ms, strict=True)
        ]
        return pd.DataFrame(rows).set_index(["law", "seed"])


def compare(
    scenario: str | Path | Scenario,
    *,
    seeds: int | Iterable[int] = (0,),
    workers: int | None = None,
    changes: Mapping[str, Any] | None = None,
    laws: Iterable[str] | None = None,
    progress=None,
    dither_off: bool = False,
) -> Comparison:
    """Every law (and the baseline) × ``seeds`` on one scenario, the oracles, the comparator
    and the fair variants — what ``lbcl-mj compare`` computes, in memory (``seeds``: an int K
    means 0 … K − 1, as ``--seeds K``; ``dither_off``: ``--dither-off``)."""
    sc = load_scenario(scenario, changes)
    study = _compare_study.compare(
        scenario_file(sc),
        _seeds(seeds),
        workers,
        progress,
        laws=tuple(laws) if laws else None,
        changes=dict(sc.changes),
        dither_off=dither_off,
    )
    return Comparison(study)


def _seeds(seeds: int | Iterable[int]) -> list[int]:
    """An int K means seeds 0 … K − 1, as the CLI's ``--seeds K``; else the seeds given."""
    if isinstance(seeds, bool) or not isinstance(seeds, int | Iterable):
        raise ConfigError(f"seeds: expected an int K (seeds 0 … K − 1) or seeds, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ConfigError(f"seeds: expected K ≥ 1, got {seeds}")
        return list(range(seeds))
    out = list(seeds)
    if not out or not all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in out):
        raise ConfigError(f"seeds: expected integers ≥ 0, got {out!r}")
    return out


def adapt(
    model: str | Path,
    out: str | Path | None = None,
    *,
    joints: list[str] | None = None,
    keep_mass: bool = False,
    torque_limit: float | None = None,
    copy_assets: bool = False,
):
    """A scoreable arm from a published MJCF (``plant/adapt.py``): the adapted XML, every
    change made, the warnings and what the arm intake would refuse in it (``refused``);
    written (atomically) to ``out`` if given, its asset folders relative to ``out``'s — or,
    with ``copy_assets``, its asset files copied into ``assets/`` beside it."""
    from lbcl_mj.io import write_text
    from lbcl_mj.plant.adapt import adapt as _adapt

    where = None if out is None else Path(out).resolve().parent
    result = _adapt(model, joints, keep_mass, torque_limit, out_dir=where, copy_assets=copy_assets)
    if out is not None:
        write_text(out, result.xml)
    return result


@dataclass(frozen=True, kw_only=True)
class Folder:
    """A folder the CLI wrote, read back: its JSON, CSV (as DataFrames) and markdown files."""

    path: Path
    kind: str  # "compare", "sweep", or a study's file stem ("robustness", "excitation", …)
    json: dict[str, Any]
    tables: dict[str, Any]  # file stem → pandas DataFrame
    markdown: dict[str, str]


def load(out: str | Path) -> Run | Comparison | Folder:
    """Read a folder the CLI (or ``save``) wrote: a run's folder as a :class:`Run` (equal to
    the one that wrote it; NaN metrics come back as None, as strict JSON writes them), a
    comparison's as a :class:`Comparison` (its report and figures drawn again from the saved
    series), any other as a :class:`Folder`."""
    out = Path(out)
    if not out.is_dir():
        raise ConfigError(f"{out}: not a folder")
    results = out / "results.json"
    compared = (out / "report.md").is_file() and not (out / "theta0.npy").exists()
    if compared and results.is_file() and (out / "series.npz").is_file():
        return _load_comparison(out, results)
    if results.is_file() and (out / "series.npz").is_file():
        try:
            record = json.loads(results.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{results}: not a readable results.json ({exc})") from None
        return _load_run(out, record)
    files = sorted(out.glob("*.json"))
    if not files:
        raise ConfigError(f"{out}: no results here (expected the files an lbcl-mj command writes)")
    import pandas as pd

    data = {p.stem: json.loads(p.read_text(encoding="utf-8")) for p in files}
    kind = "compare" if "results" in data and "aggregate" in data["results"] else files[0].stem
    return Folder(
        path=out,
        kind=kind,
        json=data,
        tables={p.stem: pd.read_csv(p) for p in sorted(out.glob("*.csv"))},
        markdown={p.stem: p.read_text(encoding="utf-8") for p in sorted(out.glob("*.md"))},
    )


def _load_comparison(out: Path, results: Path) -> Comparison:
    """A comparison folder (``lbcl-mj compare``, ``Comparison.save``) as a :class:`Comparison`
    whose ``report()``, ``figures()`` and ``save()`` work as on the one that wrote it; NaN
    metrics come back as None, as strict JSON writes them."""
    try:
        info = json.loads(results.read_text(encoding="utf-8"))
        with np.load(out / "series.npz") as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ConfigError(
            f"{out}: a comparison's files do not read ({type(exc).__name__}: {exc})"
        ) from None
    series: dict[str, dict[str, np.ndarray]] = {}
    for key, value in arrays.items():
        group, _, name = key.partition("/")
        series.setdefault(group, {})[name] = value
    data = {**series.pop("data", {}), **info.get("data_map", {})}
    if "edges" in data:
        data["edges"] = tuple(data["edges"])
    try:
        study = _compare_study.Comparison(
            scenario=scenario_from_dict(info["scenario"], info.get("scenario_dir", str(out))),
            seeds=list(info["seeds"]),
            laws=tuple(info.get("laws") or info["runs"]),
            runs=info["runs"],
            series=series,
            oracle=info["oracle"],
            truth_residual_max=info["truth_residual_max"],
            fair=info.get("fair", {}),
            dither_alignment=info.get("dither_alignment", []),
            tuned=info.get("tuned", {}),
            tuning=info.get("tuning"),
            record=info.get("record") or {},
            code=info.get("code", ""),
            tuned_only=tuple(info.get("tuned_only", ())),
            data=data,
        )
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"{results}: not a comparison's results.json (missing {exc})") from None
    return Comparison(study)


RECORD_KEYS = ("verdict", "law", "seed", "theta0", "scenario", "scenario_dir", "environment")


def _load_run(out: Path, record: dict[str, Any]) -> Run:
    try:
        with np.load(out / "series.npz") as z:
            series = {k: z[k] for k in z.files}
        theta0, theta_final = np.load(out / "theta0.npy"), np.load(out / "theta_final.npy")
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ConfigError(
            f"{out}: a run's files do not read ({type(exc).__name__}: {exc})"
        ) from None
    metrics = {k: v for k, v in record.items() if k not in RECORD_KEYS}
    return Run(
        scenario=scenario_from_dict(record["scenario"], record.get("scenario_dir", str(out))),
        law=record["law"],
        seed=record["seed"],
        metrics=metrics,
        series=series,
        theta0=theta0,
        theta_final=theta_final,
        diverged=bool(metrics.get("diverged")),
        reason=metrics.get("divergence_reason"),
        interrupted=bool(metrics.get("interrupted")),
        theta0_source=record.get("theta0", ""),
    )
