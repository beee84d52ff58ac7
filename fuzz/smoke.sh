#!/usr/bin/env bash
# CI's short fuzz run: builds every fuzz target (cargo fuzz, no sanitizer, 16 codegen units for
# a faster build, one target directory for the three fuzz crates so that what they share builds
# once) and runs each for SECONDS (default 20) from the corpus kept in the repository. New
# inputs go to a scratch directory, not into the corpus; a crash, a panic or a failed check
# fails the script and leaves the input in the fuzz crate's artifacts/.
#   fuzz/smoke.sh [SECONDS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-20}"
if ! command -v cargo-fuzz >/dev/null 2>&1; then
  echo "installing cargo-fuzz"
  cargo install --locked cargo-fuzz >/dev/null 2>&1
fi
# cargo fuzz needs a nightly compiler's flags; RUSTC_BOOTSTRAP lets the stable one take them.
export RUSTC_BOOTSTRAP=1
target_dir="$root/target/fuzz"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
targets=(
  "crates/codec/fuzz decode"
  "crates/codec/fuzz datagram"
  "crates/codec/fuzz json_encode"
  "crates/security/fuzz verify"
  "fuzz config"
)
for dir in crates/codec/fuzz crates/security/fuzz fuzz; do
  start=$(date +%s)
  (cd "$root/$dir" && cargo fuzz build -s none --codegen-units 16 --target-dir "$target_dir" >/dev/null 2>&1) \
    || { echo "$dir: the build failed"; exit 1; }
  echo "$dir: built in $(($(date +%s) - start)) s"
done
for entry in "${targets[@]}"; do
  read -r dir target <<<"$entry"
  mkdir -p "$scratch/$target"
  log="$scratch/$target.log"
  if ! (cd "$root/$dir" && cargo fuzz run -s none --codegen-units 16 --target-dir "$target_dir" "$target" \
    "$scratch/$target" "corpus/$target" -- -max_total_time="$seconds" -print_final_stats=1 \
    >"$log" 2>&1); then
    tail -n 40 "$log"
    echo "$target: FAILED"
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
  echo "$target: ${seconds} s, ${runs} executions, ${edges}, no crash"
done
