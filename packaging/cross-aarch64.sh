#!/usr/bin/env bash
# Cross-builds v2xgw for 64-bit ARM Linux (most OBU-side computers) on a Debian x86_64 host,
# as a Debian arm64 package, and, where qemu-user is installed, replays the bundled capture
# with the ARM binary. Needs Debian's gcc-aarch64-linux-gnu (ring's C and assembly, and the
# link) and rustup's aarch64 standard library; installs both when missing.
# Usage: packaging/cross-aarch64.sh [cargo-deb arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu
if ! command -v aarch64-linux-gnu-gcc >/dev/null 2>&1; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc-aarch64-linux-gnu >/dev/null
fi
rustup target add "$target" >/dev/null
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
packaging/build-deb.sh --target "$target" "$@"
if command -v qemu-aarch64 >/dev/null 2>&1; then
  echo "== the arm64 binary under qemu-aarch64: replay of the bundled capture"
  qemu-aarch64 -L /usr/aarch64-linux-gnu "target/$target/${V2XGW_DEB_PROFILE:-dist}/v2xgw" \
    replay fixtures/scenario/occluded_crossing.pcap --config config/v2xgw.toml 2>&1 >/dev/null \
    | tail -1 | grep -o '"balanced":[a-z]*\|"objects_published":[0-9]*' | paste -sd' '
fi
