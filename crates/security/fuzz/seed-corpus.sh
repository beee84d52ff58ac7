#!/usr/bin/env bash
# Seeds corpus/verify/ with the secured envelope of each signed CAM of the real recording in
# ../shared (extracted at run time, not kept in the repository: ../shared is not ours to copy).
# Each frame is Ethernet (14 bytes), the GN basic header (4), then the envelope.
set -euo pipefail
cd "$(dirname "$0")"
capture=../../../../shared/real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng
mkdir -p corpus/verify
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
        open(f"corpus/verify/frame-{n}", "wb").write(frame[18:])
    at += length
print(f"verify: {n} seeds")
PY
