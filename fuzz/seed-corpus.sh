#!/usr/bin/env bash
# Seeds corpus/config/ with the example configuration and each of its commented alternatives
# uncommented one at a time (the lines `# key = value` under a table), each without its
# comment lines and blank lines: a fifth of the size, the same keys, faster to fuzz.
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/config
strip() { grep -v -e '^#' -e '^[[:space:]]*$' | sed 's/[[:space:]]*# .*$//'; }
strip < ../config/v2xgw.toml > corpus/config/v2xgw.toml
grep -n '^# [a-z_]* = ' ../config/v2xgw.toml | cut -d: -f1 | while read -r n; do
  sed "${n}s/^# //" ../config/v2xgw.toml | strip > "corpus/config/uncommented-$n.toml"
done
echo "config: $(ls corpus/config | wc -l) seeds"
