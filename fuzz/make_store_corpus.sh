#!/usr/bin/env bash
# Writes the store target's seed corpus, fuzz/corpus/store/: small results.sqlite files made by
# `erts run` from a one-trial and a two-cell study (tiny networks, 60 env steps), each vacuumed
# into 512-byte pages and a rollback journal (so the file is the whole store), and one of them
# with its params table dropped (a store from before the table existed).
#
#   ERTS=build/erts fuzz/make_store_corpus.sh
set -euo pipefail
cd "$(dirname "$0")/.."
ERTS="${ERTS:-build/erts}"
out=fuzz/corpus/store
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

manifest() {  # name design
  cat <<YAML
study: $1
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, lr: 1e-3, batch: 4, target_update: 20, learning_starts: 10}
  torso: {type: mlp, width: 2, depth: 1}
  replay: {type: uniform, capacity: 50}
  temperature: {type: fixed, tau: 1.0}
  budget: {env_steps: 60}
design: $2
seeds: 1
eval: {every: 30, episodes: 1}
metrics: [peak(eval_return)]
YAML
}
manifest one '{type: variants, variants: {"only": {}}}' >"$tmp/one.yaml"
manifest two '{type: grid, factors: {temperature.tau: [0.5, 2]}}' >"$tmp/two.yaml"
for m in one two; do
  "$ERTS" run "$tmp/$m.yaml" --out "$tmp/$m" --jobs 1 >/dev/null 2>&1
  sqlite3 "$tmp/$m/results.sqlite" "PRAGMA journal_mode=DELETE; PRAGMA page_size=512; VACUUM;" >/dev/null
  cp "$tmp/$m/results.sqlite" "$out/$m.sqlite"
done
cp "$out/one.sqlite" "$tmp/old.sqlite"
sqlite3 "$tmp/old.sqlite" "DROP TABLE params; VACUUM;" >/dev/null
cp "$tmp/old.sqlite" "$out/one_without_params.sqlite"
ls -l "$out"
