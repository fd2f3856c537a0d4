#!/usr/bin/env bash
# Fuzzes every parser (tests/fuzz.rs) for a given time per target, default 600 s:
#   scripts/fuzz.sh [SECONDS] [TARGET-FILTER]
# Prints, per target, the cases run and the crashes found; a crash fails with the
# minimal input proptest shrank it to. Seeds come from PROPTEST_RNG_SEED (default: random).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
filter="${2:-fuzz_}"
export VTS_FUZZ_SECONDS="$seconds"
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}"
echo "fuzzing each target for ${seconds} s, PROPTEST_RNG_SEED=${PROPTEST_RNG_SEED}"
cargo test --release -p vts --test fuzz -- "$filter" --nocapture --test-threads 1 2>&1 \
  | grep -oE 'fuzz [a-z-]+: .*|panicked.*|minimal failing.*|test result.*'
