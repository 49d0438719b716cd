"""Runs, comparisons and studies from Python, made as the ``subsume`` command line makes them.
Each result keeps the command line's JSON document (``.data``) and loads into pandas with
``to_pandas()`` (plain lists of dicts with ``records()`` where pandas is absent)."""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _subsume
from .compiler import compile as _compile

PathLike = Union[str, "os.PathLike[str]"]


def _frame(rows: List[Dict[str, Any]]):
    try:
        import pandas
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas (pip install pandas); records() gives the same rows") from error
    return pandas.DataFrame.from_records(rows)


@dataclass(frozen=True)
class RunResult:
    """One run (``subsume run --json``): its measures, its behaviors' measures and learning curves."""

    data: Dict[str, Any]
    trace: Optional[Dict[str, Any]] = None
    """What the run did move by move (``subsume run --trace``), when asked for."""

    @property
    def measures(self) -> Dict[str, Any]:
        return self.data["measures"]

    @property
    def behaviors(self) -> Dict[str, Dict[str, Any]]:
        return self.data["behaviors"]

    def records(self) -> List[Dict[str, Any]]:
        """One row: the run's measures, and each behavior's as ``behaviors.NAME.MEASURE``."""
        row: Dict[str, Any] = {"architecture": self.data["architecture"], "world": self.data["world"]}
        row.update(self.data["protocol"])
        row.update(self.measures)
        for name, measures in self.behaviors.items():
            for measure, value in measures.items():
                row[f"behaviors.{name}.{measure}"] = value
        return [row]

    def to_pandas(self):
        return _frame(self.records())


@dataclass(frozen=True)
class Comparison:
    """Paired-seed comparisons of architectures (``subsume ab --json``): estimates, intervals,
    verdicts, and every seed's values."""

    data: Dict[str, Any]

    def records(self) -> List[Dict[str, Any]]:
        """One row per comparison: world, arms, measure, unit, direction, means with their 95%
        intervals, the difference, p-value and verdict."""
        rows = []
        for item in self.data["comparisons"]:
            rows.append(
                {
                    "world": item["world"],
                    "a": item["a"],
                    "b": item["b"],
                    "measure": item["measure"],
                    "label": item["label"],
                    "unit": item["unit"],
                    "direction": item["direction"],
                    "a_mean": item["a_estimate"]["mean"],
                    "b_mean": item["b_estimate"]["mean"],
                    "difference": item["difference"]["mean"],
                    "difference_ci95_low": item["difference"]["ci95"][0],
                    "difference_ci95_high": item["difference"]["ci95"][1],
                    "p_value": item["p_value"],
                    "verdict": item["verdict"],
                    "seeds": len(item["a_values"]),
                }
            )
        return rows

    def seed_records(self) -> List[Dict[str, Any]]:
        """One row per seed and comparison: the paired values behind every verdict."""
        rows = []
        for item in self.data["comparisons"]:
            seeds = item.get("seeds") or self.data["seeds"]
            for seed, a_value, b_value in zip(seeds, item["a_values"], item["b_values"]):
                rows.append(
                    {"world": item["world"], "a": item["a"], "b": item["b"], "measure": item["measure"],
                     "seed": seed, "a_value": a_value, "b_value": b_value}
                )
        return rows

    def to_pandas(self, per_seed: bool = False):
        return _frame(self.seed_records() if per_seed else self.records())


@dataclass(frozen=True)
class StudyResult:
    """A study's results (its ``results.json``): every experiment's measures with 95% intervals,
    the published figures beside them, and its comparisons."""

    data: Dict[str, Any]
    out: str
    """The folder the study wrote its report, data and pictures to."""

    def records(self) -> List[Dict[str, Any]]:
        rows = []
        for study_name, study in self.data["studies"].items():
            for experiment_name, experiment in study["experiments"].items():
                for measure, estimate in experiment["measures"].items():
                    low, high = estimate["ci95"] if estimate.get("ci95") else (None, None)
                    rows.append(
                        {"study": study_name, "experiment": experiment_name, "architecture": experiment["architecture"],
                         "world": experiment["world"], "measure": measure, "mean": estimate["mean"],
                         "ci95_low": low, "ci95_high": high, "n": estimate["n"]}
                    )
        return rows

    def to_pandas(self):
        return _frame(self.records())


def run(
    architecture: PathLike,
    world: PathLike = "sparse",
    *,
    trials: int = 20,
    steps: int = 100,
    seed: int = 1,
    sets: Sequence[str] = (),
    trace: bool = False,
) -> RunResult:
    """One run, as ``subsume run ARCHITECTURE --world WORLD`` makes it: same seed, same numbers."""
    report, traced = _subsume.run(os.fspath(architecture), os.fspath(world), trials, steps, seed, list(sets), trace)
    return RunResult(json.loads(report), json.loads(traced) if traced else None)


def ab(
    *architectures: PathLike,
    world: Union[PathLike, Sequence[PathLike]] = "sparse",
    seeds: int = 30,
    protocol: Optional[str] = None,
    trials: Optional[int] = None,
    steps: Optional[int] = None,
    sets: Sequence[str] = (),
    arguments: Sequence[str] = (),
) -> Comparison:
    """Compares architectures with paired seeds, as ``subsume ab`` does (it prints the same
    table); ``arguments`` passes any other flag of the command (``["--no-correction", "--iqm"]``)."""
    if len(architectures) < 2:
        raise ValueError("ab compares two or more architectures")
    for architecture in architectures:
        # Checked here so that the error carries the diagnostics, as `subsume ab` shows them.
        compiled = _compile(architecture)
        if not compiled.ok:
            raise _subsume.SubsumeError(f"{compiled.rendered}error: {os.fspath(architecture)} has errors; nothing was run")
    line = [os.fspath(architecture) for architecture in architectures]
    worlds = [world] if isinstance(world, (str, os.PathLike)) else list(world)
    for each in worlds:
        line += ["--world", os.fspath(each)]
    line += ["--seeds", str(seeds)]
    if protocol is not None:
        line += ["--protocol", protocol]
    if trials is not None:
        line += ["--trials", str(trials)]
    if steps is not None:
        line += ["--steps", str(steps)]
    for item in sets:
        line += ["--set", item]
    line += list(arguments)
    return Comparison(json.loads(_subsume.ab(line)))


def study(
    file: PathLike,
    *,
    out: Optional[PathLike] = None,
    seeds: int = 30,
    arguments: Sequence[str] = (),
) -> StudyResult:
    """Runs a study file (or a built-in study by name, ``"m97"``) as ``subsume study`` does,
    writing its report to ``out`` (a new temporary folder when not given)."""
    folder = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="subsume-study-")
    line = ["--seeds", str(seeds)] + list(arguments)
    if out is None:
        line.append("--force")  # the folder was just made for it
    return StudyResult(json.loads(_subsume.study(os.fspath(file), folder, line)), folder)
