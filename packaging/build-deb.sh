#!/usr/bin/env bash
# Builds the Debian package with cargo-deb (installed from crates.io if missing) and lists
# what it holds. The binary is built with the `dist` profile (fat LTO, one codegen unit: what
# ships) unless V2XGW_DEB_PROFILE names another.
#   packaging/build-deb.sh [cargo-deb arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo-deb >/dev/null 2>&1; then
  cargo install cargo-deb --locked --quiet
fi
deb=$(cargo deb --quiet --profile "${V2XGW_DEB_PROFILE:-dist}" "$@" | tail -1)
echo "$deb"
dpkg-deb --info "$deb" | sed -n '/Package:/,$p'
dpkg-deb --contents "$deb"
