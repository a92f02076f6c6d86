#!/usr/bin/env python3
"""An independent decoder of the mocapi wire protocol v1 (firmware/PROTOCOL.md).

Written from the document alone, with the standard library only (struct, its own CRC and
its own COBS), to check the C++ encoder and the C decoder from outside:

  decode_packets.py --golden PROTOCOL.md
      decodes the worked example's two hex blocks and checks every documented field.
  decode_packets.py --csv POSES.csv CAPTURE
      decodes a serial byte stream (COBS frames + 0x00) and compares it with the CSV.
  decode_packets.py --csv POSES.csv --udp-listen [--host 127.0.0.1] -- CMD ARG...
      binds a UDP port on HOST, runs CMD with every "{port}" in it replaced by that port,
      collects the datagrams, then compares them with the CSV (written by CMD).

The comparison: exactly one valid version-1 pose packet per CSV row, seq 0, 1, 2, ...
without gaps, t_us equal, positions within 0.5 mm of the CSV (+ its 0.005 rounding),
quaternions within 0.5 / 16384 (+ 0.5e-6), ok = 1 exactly for states 1 and 2.
Exit status 0 when everything agrees; every disagreement is printed.
"""
import argparse
import csv
import re
import socket
import struct
import subprocess
import sys
import threading

JOINTS = ["l_upper", "l_fore", "r_upper", "r_fore"]
MARKERS = ["l_shoulder", "l_elbow", "l_hand", "r_shoulder", "r_elbow", "r_hand"]
HEADER = struct.Struct("<2sBBIQHBB")  # 20 bytes
JOINT = struct.Struct("<BBhhhh")      # 10 bytes
MARKER = struct.Struct("<BBhhh")      # 8 bytes


def crc16_ccitt_false(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def cobs_decode(frame):
    """frame: the bytes between two 0x00 delimiters. Returns the packet or None."""
    out = bytearray()
    i = 0
    while i < len(frame):
        code = frame[i]
        if code == 0 or i + code > len(frame):  # a block runs past the frame
            return None
        out += frame[i + 1:i + code]
        i += code
        if code != 0xFF and i < len(frame):
            out.append(0)
    return bytes(out)


def split_stream(data):
    """Serial byte stream -> list of COBS-decoded packets (None for bad frames)."""
    frames = data.split(b"\x00")
    tail = frames.pop()  # bytes after the last delimiter: an unfinished frame
    return [cobs_decode(f) for f in frames if f], len(tail)


class Packet:
    pass


def parse(pkt):
    """Returns (Packet, None) or (None, reason)."""
    if pkt is None:
        return None, "cobs"
    if len(pkt) < 6:
        return None, "short"
    if crc16_ccitt_false(pkt[:-2]) != struct.unpack_from("<H", pkt, len(pkt) - 2)[0]:
        return None, "crc"
    if pkt[0:2] != b"MC":
        return None, "magic"
    if pkt[2] != 1:
        return None, "version"
    if pkt[3] != 1:
        return None, "type"
    if len(pkt) < HEADER.size + 2:
        return None, "length"
    magic, ver, typ, seq, t_us, flags, nj, nm = HEADER.unpack_from(pkt, 0)
    if nj > 4 or nm > 6 or len(pkt) != HEADER.size + nj * JOINT.size + nm * MARKER.size + 2:
        return None, "length"
    p = Packet()
    p.seq, p.t_us, p.flags = seq, t_us, flags
    p.joints, p.markers = {}, {}
    off = HEADER.size
    for _ in range(nj):
        jid, st, w, x, y, z = JOINT.unpack_from(pkt, off)
        off += JOINT.size
        if jid >= 4 or st > 3 or jid in p.joints:
            return None, "field"
        p.joints[jid] = (st, w, x, y, z)
    for _ in range(nm):
        mid, st, x, y, z = MARKER.unpack_from(pkt, off)
        off += MARKER.size
        if mid >= 6 or st > 3 or mid in p.markers:
            return None, "field"
        p.markers[mid] = (st, x, y, z)
    return p, None


def doc_block(text, name):
    m = re.search(r"<!-- golden:%s -->\s*```text\n(.*?)```" % name, text, re.S)
    if not m:
        raise SystemExit("no golden:%s block" % name)
    return bytes(int(w, 16) for w in m.group(1).split())


def check_golden(path):
    text = open(path, encoding="utf-8").read()
    raw, framed = doc_block(text, "raw"), doc_block(text, "framed")
    errors = []
    if framed[-1] != 0 or 0 in framed[:-1]:
        errors.append("framed block: the only 0x00 must be the last byte")
    if cobs_decode(framed[:-1]) != raw:
        errors.append("framed block does not COBS-decode to the raw block")
    if crc16_ccitt_false(b"123456789") != 0x29B1:
        errors.append("CRC check value")
    p, why = parse(raw)
    if p is None:
        errors.append("raw block does not parse: " + why)
    else:
        want_j = {0: (1, 15137, 0, 0, 6270), 1: (3, 16384, -46, 188, -1507),
                  2: (1, 11585, 11585, 0, 0), 3: (0, 16384, 0, 0, 0)}
        want_m = {0: (1, -150, 1301, 2000), 1: (2, -381, 1050, 2010), 2: (3, -400, 800, 1900),
                  3: (1, 150, 1300, 2000), 4: (1, 391, 1050, 2000), 5: (0, 0, 0, 0)}
        got = (p.seq, p.t_us, p.flags, p.joints, p.markers)
        if got != (7, 1234567, 7, want_j, want_m):
            errors.append("fields differ from the document's table: %r" % (got,))
    for e in errors:
        print("golden: " + e)
    if not errors:
        print("golden: %d raw bytes, %d framed bytes, fields as documented" % (len(raw), len(framed)))
    return not errors


def compare(packets, csv_path):
    """packets: list of raw packets in arrival order."""
    rows = list(csv.DictReader(open(csv_path, newline="")))
    errors = []
    good = []
    for i, pkt in enumerate(packets):
        p, why = parse(pkt)
        if p is None:
            errors.append("packet %d rejected: %s" % (i, why))
        else:
            good.append(p)
    if len(good) != len(rows):
        errors.append("%d valid packets for %d CSV rows" % (len(good), len(rows)))
    for i, p in enumerate(good):
        if p.seq != i:
            errors.append("packet %d: seq %d (gap or reorder)" % (i, p.seq))
            break
    for p, row in zip(good, rows):
        where = "seq %d" % p.seq
        if len(p.joints) != 4 or len(p.markers) != 6:
            errors.append(where + ": counts")
            continue
        if p.t_us != int(row["t_us"]):
            errors.append(where + ": t_us %d vs %s" % (p.t_us, row["t_us"]))
        for mid, name in enumerate(MARKERS):
            st, *xyz = p.markers[mid]
            for a, v in zip("xyz", xyz):
                c = max(-32768.0, min(32767.0, float(row[name + "_" + a])))
                if abs(v - c) > 0.5 + 0.005 + 1e-9:
                    errors.append("%s: %s_%s %d vs %s" % (where, name, a, v, row[name + "_" + a]))
            if (st in (1, 2)) != (row[name + "_ok"] == "1"):
                errors.append("%s: %s state %d vs ok %s" % (where, name, st, row[name + "_ok"]))
        for jid, name in enumerate(JOINTS):
            st, *wxyz = p.joints[jid]
            for a, v in zip("wxyz", wxyz):
                c = float(row[name + "_" + a])
                if abs(v / 16384.0 - c) > 0.5 / 16384 + 0.5e-6 + 1e-12:
                    errors.append("%s: %s_%s %d vs %s" % (where, name, a, v, row[name + "_" + a]))
            if (st in (1, 2)) != (row[name + "_ok"] == "1"):
                errors.append("%s: %s state %d vs ok %s" % (where, name, st, row[name + "_ok"]))
        if p.flags & ~0x7:
            errors.append(where + ": reserved flag bits set")
    for e in errors[:50]:
        print(e)
    if len(errors) > 50:
        print("... %d more" % (len(errors) - 50))
    if not errors:
        states = sum(1 for p in good for s in list(p.markers.values()) if s[0] in (1, 2))
        print("%d packets agree with %s (seq 0..%d, %d marker values seen)"
              % (len(good), csv_path, len(good) - 1, states))
    return not errors


def listen_and_run(host, cmd):
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    sock.bind((host, 0))
    port = sock.getsockname()[1]
    sock.settimeout(0.2)
    got = []
    done = threading.Event()

    def receive():
        while True:
            try:
                got.append(sock.recv(65536))
            except socket.timeout:
                if done.is_set():
                    return
    t = threading.Thread(target=receive)
    t.start()
    argv = [a.replace("{port}", str(port)) for a in cmd]
    rc = subprocess.call(argv)
    done.set()
    t.join()
    sock.close()
    if rc != 0:
        print("command failed with status %d: %s" % (rc, " ".join(argv)))
        return None
    return got


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--golden", metavar="PROTOCOL_MD")
    ap.add_argument("--csv")
    ap.add_argument("--udp-listen", action="store_true")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("rest", nargs="*")
    a = ap.parse_args()
    if a.golden:
        return 0 if check_golden(a.golden) else 1
    if not a.csv:
        ap.error("--csv POSES.csv is required")
    if a.udp_listen:
        packets = listen_and_run(a.host, a.rest)
        if packets is None:
            return 1
    else:
        if len(a.rest) != 1:
            ap.error("one capture file")
        data = open(a.rest[0], "rb").read()
        packets, tail = split_stream(data)
        if tail:
            print("capture ends with %d bytes of an unfinished frame" % tail)
            return 1
    return 0 if compare(packets, a.csv) else 1


if __name__ == "__main__":
    sys.exit(main())
