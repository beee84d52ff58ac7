#!/usr/bin/env bash
# Builds the Debian package with cargo-deb (installed from crates.io if missing) and lists
# what it holds. Usage: packaging/build-deb.sh [cargo-deb arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo-deb >/dev/null 2>&1; then
  cargo install cargo-deb --locked --quiet
fi
deb=$(cargo deb --quiet "$@" | tail -1)
echo "$deb"
dpkg-deb --info "$deb" | sed -n '/Package:/,$p'
dpkg-deb --contents "$deb"
