#!/usr/bin/env bash
# Seeds corpus/decode/ with the raw bytes of every facilities fixture, and corpus/datagram/
# with every frame of the link fixtures (as captured) and the captures themselves.
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/decode corpus/datagram
for hex in ../../../fixtures/facilities/*.hex; do
  xxd -r -p "$hex" > "corpus/decode/$(basename "$hex" .hex)"
  cp "corpus/decode/$(basename "$hex" .hex)" "corpus/datagram/facilities-$(basename "$hex" .hex)"
done
for pcap in ../../../fixtures/link/*.pcap; do
  cp "$pcap" "corpus/datagram/$(basename "$pcap")"
done
echo "decode: $(ls corpus/decode | wc -l) seeds, datagram: $(ls corpus/datagram | wc -l) seeds"
# json_encode: the codec's JSON of each facilities fixture, as `v2xgw decode` prints it (the
# "message" member); needs the binary (`cargo build` at the root).
bin=../../../target/debug/v2xgw
mkdir -p corpus/json_encode
if [ -x "$bin" ]; then
  for hex in ../../../fixtures/facilities/*.hex; do
    "$bin" decode "$hex" | head -1 \
      | python3 -c 'import json, sys; print(json.dumps(json.loads(sys.stdin.read())["message"]))' \
      > "corpus/json_encode/$(basename "$hex" .hex).json"
  done
  echo "json_encode: $(ls corpus/json_encode | wc -l) seeds"
else
  echo "json_encode: no seeds ($bin is not built)"
fi
