#!/usr/bin/env python3
# Independent decoder of rangesift result datagrams, written from docs/protocol.md only (socket + struct).
import json, socket, struct, sys
# Usage: decode_results.py PORT COUNT [GROUP [INTERFACE_ADDRESS]]  (GROUP: join that multicast group first)
port, count = int(sys.argv[1]), int(sys.argv[2])
FMT = "<4sHHQQQiiIIIiiiiffqqI"  # 96 bytes, little-endian, no padding
NAMES = ("magic version length seq sid frame object_id runner_up_id votes runner_up_votes descriptors "
         "x y w h range_mm scale t_capture_ns t_publish_ns flags").split()
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
s.bind(("", port))
if len(sys.argv) > 3:
    iface = sys.argv[4] if len(sys.argv) > 4 else "0.0.0.0"
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(sys.argv[3]) + socket.inet_aton(iface))
s.settimeout(30)  # generous: the daemon may start slowly on a loaded machine
for _ in range(count):
    data = s.recv(2048)
    d = dict(zip(NAMES, struct.unpack_from(FMT, data)))
    assert d["magic"] == b"RSFT" and d["version"] == 1 and d["length"] == 96 <= len(data), d
    del d["magic"]
    print(json.dumps(d), flush=True)
