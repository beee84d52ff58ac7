#!/usr/bin/env bash
# Seeds corpus/verify/ (kept in the repository) with the envelopes of fixtures/secured, and
# shared-seeds/verify/ (not kept: ../shared is not ours to copy) with the envelope of each signed
# CAM of the real recording in ../shared, when it is there. Run a fuzzer on corpus/verify alone
# for the corpus that is committed; add shared-seeds/verify for the deeper local runs.
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/verify shared-seeds/verify
for hex in ../../../fixtures/secured/*.hex; do
  xxd -r -p "$hex" > "corpus/verify/$(basename "$hex" .hex)"
done
echo "verify: $(ls ../../../fixtures/secured/*.hex | wc -l) seeds from fixtures/secured"
capture=../../../../shared/real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng
if [ ! -f "$capture" ]; then
  echo "shared-seeds: none ($capture is absent)"
  exit 0
fi
python3 - "$capture" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
at, n = 0, 0
while at + 12 <= len(data):
    kind, length = struct.unpack_from("<II", data, at)
    if kind == 6:  # Enhanced Packet Block: captured length at 20, the frame from 28
        captured = struct.unpack_from("<I", data, at + 20)[0]
        frame = data[at + 28 : at + 28 + captured]
        n += 1
        # Ethernet (14 bytes), the GN basic header (4), then the envelope.
        open(f"shared-seeds/verify/frame-{n}", "wb").write(frame[18:])
    at += length
print(f"shared-seeds/verify: {n} seeds from the real recording")
PY
