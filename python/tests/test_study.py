"""erts.load(DIR) against the CSV export `erts run` writes into DIR/tables/trials.csv: the same
rows in the same order, every value equal (floats compared exactly, empty = NaN)."""

import json
import math
import subprocess

import numpy as np
import pandas as pd
import pytest

import erts

# manifests/smoke.yaml's study, shrunk to a few hundred env steps: CartPole-v1 DQN, a 2 x 2
# factorial (a factor with labelled levels and one over a config path) x 2 seeds. The table
# adds a metric the `metrics:` list does not name, which trials.csv carries too.
MANIFEST = """\
study: python-load
title: "Python load test ({seeds} seeds)"
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, lr: 1e-3, gamma: 0.99, batch: 32, target_update: 100, tau_polyak: 0,
          learning_starts: 100, train_freq: 1, huber_delta: 1.0, max_grad_norm: 10}
  torso: {type: mlp, width: 16, depth: 1, activation: relu}
  replay: {type: uniform, capacity: 1000}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0, window: 50}
  budget: {env_steps: 300, wall_s: 120}
design:
  type: full_factorial
  factors:
    strategy:
      levels:
        fixed: {temperature: {type: fixed, tau: 1.0}}
        erts: {}
    agent.gamma: [0.99, 0.9]
seeds: 2
eval: {every: 100, episodes: 2, policy: behaviour}
metrics: [peak(eval_return), "steps_to(eval_return > 15)", final(tau)]
report:
  tables:
    - name: t
      columns:
        - {metric: peak(eval_return), label: Peak}
        - {metric: mean(eval_return), label: Mean}
"""


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory, erts_binary):
    root = tmp_path_factory.mktemp("study")
    manifest = root / "m.yaml"
    manifest.write_text(MANIFEST)
    out = root / "out"
    r = subprocess.run([erts_binary, "run", str(manifest), "--out", str(out), "--jobs", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return out


def test_metrics_equal_trials_csv(study_dir):
    s = erts.load(study_dir)
    csv = pd.read_csv(study_dir / "tables" / "trials.csv", float_precision="round_trip",
                      keep_default_na=False, dtype={"seed": np.uint64})
    m = s.metrics
    assert list(m.columns) == list(csv.columns)
    assert len(m) == len(csv) == 8 * 4
    for col in ("study", "trial_id", "cell_id", "cell", "status", "metric", "error"):
        assert list(m[col].astype(str)) == list(csv[col].astype(str)), col
    assert list(m["seed"]) == list(csv["seed"])
    assert list(m["env_steps"]) == list(csv["env_steps"])
    for col in ("value", "wall_s"):
        for a, b in zip(m[col], csv[col]):
            b = math.nan if b == "" else float(b)
            assert (math.isnan(a) and math.isnan(b)) or a == b, (col, a, b)
    assert set(m["metric"]) == {"peak(eval_return)", "steps_to(eval_return > 15)", "final(tau)",
                                "mean(eval_return)"}


def test_trials_and_curves(study_dir):
    s = erts.load(study_dir)
    t = s.trials
    assert len(t) == 8 and set(t["status"]) == {"done"}
    # Design order (cells as the manifest's design lists them, then seed), as trials.csv.
    assert list(dict.fromkeys(t["cell"])) == s.cells
    assert s.factors == ["agent.gamma", "strategy"]
    assert set(t["strategy"]) == {"fixed", "erts"} and set(t["agent.gamma"]) == {"0.99", "0.9"}
    assert list(t.columns[:3]) == ["trial_id", "cell_id", "cell"]
    for col in ("seed", "status", "digest", "wall_s", "env_steps"):
        assert col in t.columns
    assert t["seed"].dtype == np.uint64 and list(t["seed"]) == [0, 1] * 4
    assert (t["env_steps"] == 300).all()
    assert json.loads(t["config"][0])["env"]["id"] == "CartPole-v1"
    assert s.study == "python-load" and len(s.cells) == 4

    c = s.curves
    assert list(c.columns) == ["trial_id", "curve", "x", "y"]
    assert set(c["trial_id"]) == set(t["trial_id"])
    ev = c[(c["trial_id"] == t["trial_id"][0]) & (c["curve"] == "eval_return")]
    assert list(ev["x"]) == [100.0, 200.0, 300.0]
    # peak(eval_return) from the curves equals the metric the C++ reports code computed.
    peak = s.metrics[(s.metrics["trial_id"] == t["trial_id"][0]) & (s.metrics["metric"] == "peak(eval_return)")]
    assert float(peak["value"].iloc[0]) == float(ev["y"].max())
    wide = s.metrics_wide()
    assert wide.shape == (8, 4)
