"""A study folder's result store (``<dir>/results.sqlite``) as pandas DataFrames.

Read by the C++ store (study/store.hpp ``load_results``); the per-trial metric values are
computed by the C++ reports code (reports/table.hpp ``trial_metrics``), the same call that
writes ``tables/trials.csv`` in ``erts report``, so the two agree value for value. A merged
Slurm store is a plain store.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import pandas as pd

from . import _erts

__all__ = ["Study", "load"]

_TRIAL_COLUMNS = ("trial_id", "cell_id", "cell", "seed", "status", "error", "digest", "wall_s",
                  "env_steps", "config")


@dataclass
class Study:
    """What ``erts.load(dir)`` returns.

    - ``trials``: one row per finished trial in design order: trial_id, cell_id, cell, one
      column per factor (factorial designs), seed (uint64), status ("done" | "failed"),
      error, digest, wall_s, env_steps, config (the resolved configuration, JSON text).
    - ``metrics``: the rows of ``tables/trials.csv`` in its order and with its columns: study,
      trial_id, cell_id, cell, seed, status, metric, value (NaN for a failed trial), wall_s,
      env_steps, error.
    - ``curves``: long form, one row per logged point: trial_id, curve, x, y (trial_id and
      curve are categoricals).
    """

    dir: str
    study: str
    title: str
    cells: list
    manifest_path: str
    manifest_text: str
    provenance: dict
    metric_spec: list
    report_spec: dict
    trials: pd.DataFrame
    metrics: pd.DataFrame
    curves: pd.DataFrame
    factors: list = field(default_factory=list)

    def metrics_wide(self) -> pd.DataFrame:
        """One row per trial, one column per metric (the values of ``metrics``)."""
        return self.metrics.pivot(index="trial_id", columns="metric", values="value")

    def __repr__(self) -> str:
        return (f"<erts.Study {self.study!r}: {len(self.trials)} trials, "
                f"{self.metrics['metric'].nunique()} metrics, {len(self.curves)} curve points>")


def load(dir: str) -> Study:
    """The study stored in ``dir`` (a folder ``erts run --out DIR`` wrote). A folder without a
    readable store raises ValueError with the C++ message."""
    raw = _erts.load_study(str(dir))
    meta, tr, fac, me, cu = raw["meta"], raw["trials"], raw["factors"], raw["metrics"], raw["curves"]

    columns = {k: tr[k] for k in ("trial_id", "cell_id", "cell")}
    for name, values in fac.items():  # factor columns after the cell, as the report's tables
        columns[name if name not in _TRIAL_COLUMNS else f"factor:{name}"] = values
    for k in _TRIAL_COLUMNS[3:]:
        columns[k] = tr[k]
    trials = pd.DataFrame(columns)

    by_id = trials.set_index("trial_id")
    ids = pd.Index(me["trial_id"])
    rows = by_id.loc[ids] if len(ids) else by_id.iloc[0:0]
    metrics = pd.DataFrame({
        "study": meta["study"],
        "trial_id": list(me["trial_id"]),
        "cell_id": rows["cell_id"].to_numpy(),
        "cell": rows["cell"].to_numpy(),
        "seed": rows["seed"].to_numpy(),
        "status": rows["status"].to_numpy(),
        "metric": list(me["metric"]),
        "value": me["value"],
        "wall_s": rows["wall_s"].to_numpy(),
        "env_steps": rows["env_steps"].to_numpy(),
        "error": rows["error"].to_numpy(),
    })

    curves = pd.DataFrame({
        "trial_id": pd.Categorical.from_codes(cu["trial_code"], categories=list(tr["trial_id"])),
        "curve": pd.Categorical.from_codes(cu["curve_code"], categories=list(cu["curve_names"])),
        "x": cu["x"],
        "y": cu["y"],
    })

    return Study(
        dir=str(dir), study=meta["study"], title=meta["title"], cells=list(meta["cells"]),
        manifest_path=meta["manifest_path"], manifest_text=meta["manifest_text"],
        provenance=dict(meta["provenance"]), metric_spec=json.loads(meta["metrics"]),
        report_spec=json.loads(meta["report"]), trials=trials, metrics=metrics, curves=curves,
        factors=list(fac.keys()))
