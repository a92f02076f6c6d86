#!/usr/bin/env python3
"""VMC output received by a real OSC implementation (liblo's oscdump).

Runs `mocapi replay TAKE --vmc 127.0.0.1:PORT --csv CSV` with oscdump listening, then
checks every bundle: the addresses and type tags, the four arm bones present, and the
T-pose directions those rotations turn onto matching the poses CSV's bone directions
(q_upper r and q_upper q_fore r, r the take's rest direction, in Unity axes) within 2 deg.
Usage: check_vmc.py MOCAPI OSCDUMP TAKE OUTDIR   (stdlib only)
"""
import math
import os
import socket
import subprocess
import sys
import time

mocapi, oscdump, take, out = sys.argv[1:5]
os.makedirs(out, exist_ok=True)


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def rotate(q, v):
    w, x, y, z = q
    p = qmul(qmul(q, (0.0,) + tuple(v)), (w, -x, -y, -z))
    return p[1:]


def angle(a, b):
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    c = sum(x * y for x, y in zip(a, b)) / (na * nb)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


# [body] of the take.
left, rest = "+x", (0.0, -1.0, 0.0)
section = None
for line in open(os.path.join(take, "mocapi.conf")):
    line = line.split("#")[0].split(";")[0].strip()
    if line.startswith("["):
        section = line
    elif section == "[body]" and "=" in line:
        k, v = (s.strip() for s in line.split("=", 1))
        if k == "left":
            left = v
        elif k == "rest":
            rest = tuple(float(c) for c in v.split(","))
sign = 1 if left == "+x" else -1


def to_unity(v):
    return (-v[0], v[1], v[2]) if sign > 0 else (v[0], v[1], -v[2])


port = free_port()
dump_path = os.path.join(out, "oscdump.txt")
with open(dump_path, "w") as dump_file:
    dump = subprocess.Popen([oscdump, "-L", str(port)], stdout=dump_file, stderr=subprocess.STDOUT)
    time.sleep(0.5)
    csv_path = os.path.join(out, "vmc_poses.csv")
    r = subprocess.run([mocapi, "replay", take, "--vmc", "127.0.0.1:%d" % port, "--csv", csv_path,
                        "--no-progress"], capture_output=True, text=True)
    time.sleep(0.5)
    dump.terminate()
    dump.wait()
if r.returncode != 0:
    sys.exit("check_vmc: FAIL: replay: " + r.stderr)
vmc_line = [l for l in r.stdout.splitlines() if l.startswith("vmc ")]
print(vmc_line[0] if vmc_line else "check_vmc: no vmc summary line")

rows = [l.rstrip("\n").split(",") for l in open(csv_path)]
head, rows = rows[0], rows[1:]
col = {n: i for i, n in enumerate(head)}

# oscdump: one line per message, "TIMETAG ADDRESS TYPES ARGS..."; a bundle's messages share
# the time tag and come in order.
bundles = []
for line in open(dump_path):
    parts = line.split()
    if len(parts) < 3 or not parts[1].startswith("/"):
        continue
    tag, addr, types, args = parts[0], parts[1], parts[2], parts[3:]
    if addr == "/VMC/Ext/OK":
        bundles.append({"tag": tag, "msgs": []})
    if not bundles:
        sys.exit("check_vmc: FAIL: a message before /VMC/Ext/OK: " + line)
    bundles[-1]["msgs"].append((addr, types, args))

fails = []
if len(bundles) != len(rows):
    fails.append("%d bundles received for %d frames" % (len(bundles), len(rows)))
arm = ["LeftUpperArm", "LeftLowerArm", "RightUpperArm", "RightLowerArm"]
worst = 0.0
for k, (b, row) in enumerate(zip(bundles, rows)):
    addrs = [m[0] for m in b["msgs"]]
    if addrs[:3] != ["/VMC/Ext/OK", "/VMC/Ext/T", "/VMC/Ext/Root/Pos"]:
        fails.append("bundle %d starts %s" % (k, addrs[:3]))
    types = {m[0]: m[1] for m in b["msgs"]}
    if types.get("/VMC/Ext/OK") != "i" or types.get("/VMC/Ext/T") != "f" or types.get("/VMC/Ext/Root/Pos") != "sfffffff":
        fails.append("bundle %d: type tags %s" % (k, types))
    t = float(b["msgs"][1][2][0])
    if abs(t - int(row[col["t_us"]]) * 1e-6) > 1e-4:
        fails.append("bundle %d: /VMC/Ext/T %f for t_us %s" % (k, t, row[col["t_us"]]))
    bones = {}
    for addr, ty, args in b["msgs"]:
        if addr == "/VMC/Ext/Bone/Pos":
            if ty != "sfffffff":
                fails.append("bundle %d: Bone/Pos types %s" % (k, ty))
            bones[args[0].strip('"')] = [float(a) for a in args[1:]]
    missing = [n for n in arm if n not in bones]
    if missing:
        fails.append("bundle %d lacks %s" % (k, missing))
        continue
    for side in range(2):
        name = ["l", "r"][side]
        qu = tuple(float(row[col["%s_upper_%s" % (name, c)]]) for c in "wxyz")
        qf = tuple(float(row[col["%s_fore_%s" % (name, c)]]) for c in "wxyz")
        want_upper = to_unity(rotate(qu, rest))
        want_fore = to_unity(rotate(qmul(qu, qf), rest))
        t_dir = (-1.0, 0.0, 0.0) if side == 0 else (1.0, 0.0, 0.0)
        bu = bones[arm[side * 2]]
        bl = bones[arm[side * 2 + 1]]
        Qu = (bu[6], bu[3], bu[4], bu[5])  # VMC sends x y z w
        Ql = (bl[6], bl[3], bl[4], bl[5])
        got_upper = rotate(Qu, t_dir)
        got_fore = rotate(qmul(Qu, Ql), t_dir)
        for what, g, w in (("upper", got_upper, want_upper), ("fore", got_fore, want_fore)):
            a = angle(g, w)
            worst = max(worst, a)
            if a > 2.0:
                fails.append("frame %d %s_%s: %.2f deg" % (k, name, what, a))
print("check_vmc: %d bundles, %d frames; worst bone direction error %.4f deg" % (len(bundles), len(rows), worst))
if fails:
    print("\n".join(fails[:20]))
    sys.exit("check_vmc: FAIL")
print("check_vmc: OK")
