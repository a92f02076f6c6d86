#!/usr/bin/env python3
"""Reduce a CC_Base BVH clip to the joints mocapi-synth needs and cut a frame range.

Keeps the chain hip -> waist -> spine -> chest -> (neck, clavicles -> upper arms -> forearms -> hands),
with each kept joint's OFFSET and channel values copied verbatim, so forward kinematics of the kept
joints gives exactly the positions of the full skeleton.

usage: trim_bvh.py IN.bvh OUT.bvh FIRST COUNT
"""
import sys

KEEP = {"CC_Base_Hip", "CC_Base_Waist", "CC_Base_Spine01", "CC_Base_Spine02", "CC_Base_NeckTwist01",
        "CC_Base_L_Clavicle", "CC_Base_L_Upperarm", "CC_Base_L_Forearm", "CC_Base_L_Hand",
        "CC_Base_R_Clavicle", "CC_Base_R_Upperarm", "CC_Base_R_Forearm", "CC_Base_R_Hand"}
LEAVES = {"CC_Base_NeckTwist01", "CC_Base_L_Hand", "CC_Base_R_Hand"}


def parse(lines):
    joints = []  # dicts: name, parent, offset(str), channels(list), first
    stack, pending, nch, i = [], None, 0, 0
    while True:
        t = lines[i].split()
        i += 1
        if not t:
            continue
        if t[0] in ("ROOT", "JOINT", "End"):
            name = t[1] if t[0] != "End" else None
            joints.append({"name": name, "parent": stack[-1] if stack else -1, "offset": None,
                           "channels": [], "first": nch, "end": t[0] == "End"})
            pending = len(joints) - 1
        elif t[0] == "{":
            stack.append(pending)
        elif t[0] == "}":
            stack.pop()
        elif t[0] == "OFFSET":
            joints[stack[-1]]["offset"] = " ".join(t[1:4])
        elif t[0] == "CHANNELS":
            joints[stack[-1]]["channels"] = t[2:]
            joints[stack[-1]]["first"] = nch
            nch += int(t[1])
        elif t[0] == "MOTION":
            break
    frames = int(lines[i].split()[1])
    ftime = lines[i + 1].split()[2]
    return joints, frames, ftime, lines[i + 2:i + 2 + frames]


def main():
    src, dst, first, count = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    lines = open(src).read().splitlines()
    joints, frames, ftime, rows = parse(lines)
    kept = [k for k, j in enumerate(joints) if j["name"] in KEEP]
    children = {k: [c for c in kept if joints[c]["parent"] == k] for k in kept}
    out = ["HIERARCHY"]

    def emit(k, depth):
        j, ind = joints[k], "  " * depth
        out.append(ind + ("ROOT " if j["parent"] < 0 else "JOINT ") + j["name"])
        out.append(ind + "{")
        out.append(ind + "  OFFSET " + j["offset"])
        out.append(ind + "  CHANNELS %d %s" % (len(j["channels"]), " ".join(j["channels"])))
        for c in children[k]:
            emit(c, depth + 1)
        if j["name"] in LEAVES:
            out.extend([ind + "  End Site", ind + "  {", ind + "    OFFSET 0.000000 0.000000 0.000000", ind + "  }"])
        out.append(ind + "}")

    emit(kept[0], 0)
    sel = rows[first:first + count]
    out += ["MOTION", "Frames: %d" % len(sel), "Frame Time: " + ftime]
    for r in sel:
        v = r.split()
        out.append(" ".join(" ".join(v[joints[k]["first"]:joints[k]["first"] + len(joints[k]["channels"])])
                            for k in kept))
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
