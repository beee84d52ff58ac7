#!/usr/bin/env bash
# Measures the speed-up of this checkout over another commit with criterion's saved baselines.
#
# Usage: bench/compare-baseline.sh REF [cargo bench args...]
#   e.g. bench/compare-baseline.sh 222ad46 -p v2xgw-estimator --bench estimator -- intersects \
#          --warm-up-time 1 --measurement-time 2
#
# REF is checked out in a temporary git worktree and benched there with `--save-baseline base`;
# then the same benches run here with `--baseline-lenient base`, so criterion prints the change
# against REF for every benchmark REF has too. REF builds into a target directory of its own
# (the two trees' crates have the same names and versions: sharing one directory lets cargo
# take one tree's build of a crate as fresh for the other); both write their results to this
# checkout's criterion/ (CRITERION_HOME), so CARGO_TARGET_DIR is honoured. Each tree
# runs its own bench files: only benchmarks of the same name in both are compared. Name the
# bench targets (`--bench NAME`): libtest harnesses reject criterion's options. The run ends
# with a table of mean time now / base for each benchmark measured in both runs.
set -euo pipefail

if [[ $# -lt 1 ]]; then
    echo "usage: $0 REF [cargo bench args...] (see the header of this script)" >&2
    exit 2
fi
ref=$1
shift

# Criterion's options go after the `--` that ends cargo's own; add one if the caller did not.
separator=(--)
for arg in "$@"; do
    [[ $arg == -- ]] && separator=()
done

CARGO_TARGET_DIR=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
export CARGO_TARGET_DIR

tmp=$(mktemp -d)
cleanup() {
    git worktree remove --force "$tmp/tree" 2>/dev/null || true
    rm -rf "$tmp"
}
trap cleanup EXIT

git worktree add --detach "$tmp/tree" "$ref"
# Results written after these marks belong to this run: criterion/ may hold older ones.
touch "$tmp/base-start"
criterion_home="$CARGO_TARGET_DIR/criterion"
(cd "$tmp/tree" &&
    CARGO_TARGET_DIR="$tmp/target" CRITERION_HOME="$criterion_home" \
        cargo bench "$@" "${separator[@]}" --save-baseline base)
touch "$tmp/now-start"
CRITERION_HOME="$criterion_home" cargo bench "$@" "${separator[@]}" --baseline-lenient base

python3 - "$CARGO_TARGET_DIR/criterion" "$tmp/base-start" "$tmp/now-start" <<'EOF'
import json, os, sys
from pathlib import Path

root, base_start, now_start = Path(sys.argv[1]), *map(os.path.getmtime, sys.argv[2:])

def mean(path):
    return json.loads(path.read_text())["mean"]["point_estimate"]

rows = []
for new in root.glob("**/new/estimates.json"):
    base = new.parent.parent / "base" / "estimates.json"
    if new.stat().st_mtime >= now_start and base.exists() and base.stat().st_mtime >= base_start:
        name = json.loads((new.parent / "benchmark.json").read_text())["full_id"]
        rows.append((name, mean(base), mean(new)))

print(f"\n{'now/base':>8}  {'base':>10}  {'now':>10}  benchmark (mean times)")
for name, b, n in sorted(rows):
    print(f"{n / b:8.3f}  {b / 1e3:8.2f}us  {n / 1e3:8.2f}us  {name}")
EOF
