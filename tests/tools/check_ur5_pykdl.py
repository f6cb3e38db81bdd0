#!/usr/bin/env python3
"""Checks a plan's UR5 configurations with an independent forward kinematics (Orocos KDL).

    check_ur5_pykdl.py DIR

DIR is an `accrete plan` output folder. Every row of joints.csv is put through KDL's chain
solver built from the UR5's DH table; the part frame hangs off the flange by the report's
flange_to_part, and the tool-path sample the row names must land on the nozzle tip (within
0.01 mm) with its printing direction along the nozzle (within 0.01 degrees).
Exit status: 0 pass, 1 a configuration misses, 2 bad usage, 77 PyKDL is not installed.
"""
import csv
import json
import math
import sys

try:
    import PyKDL as kdl
except ImportError:
    print("check_ur5_pykdl: PyKDL is not installed (Debian: python3-pykdl)", file=sys.stderr)
    sys.exit(77)

if len(sys.argv) != 2:
    print(__doc__, file=sys.stderr)
    sys.exit(2)
folder = sys.argv[1]

# The UR5's standard DH table (mm); KDL's Frame.DH(a, alpha, d, theta) is the standard
# Rz(theta) Tz(d) Tx(a) Rx(alpha).
A = [0.0, -425.0, -392.25, 0.0, 0.0, 0.0]
D = [89.159, 0.0, 0.0, 109.15, 94.65, 82.3]
ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
chain = kdl.Chain()
for a, alpha, d in zip(A, ALPHA, D):
    chain.addSegment(kdl.Segment(kdl.Joint(kdl.Joint.RotZ), kdl.Frame.DH(a, alpha, d, 0.0)))
solver = kdl.ChainFkSolverPos_recursive(chain)


def frame_of(rows):
    f = kdl.Frame()
    for i in range(3):
        for j in range(3):
            f.M[i, j] = rows[i][j]
        f.p[i] = rows[i][3]
    return f


report = json.load(open(f"{folder}/report.json"))
cell = report["robot"]["cell"]
base = frame_of(cell["base"])
flange_to_part = frame_of(cell["flange_to_part"])
tip = kdl.Vector(*cell["nozzle_tip_mm"])
axis = kdl.Vector(*cell["nozzle_axis"])
up = -axis / axis.Norm()

samples = []
with open(f"{folder}/toolpaths.csv") as f:
    for row in csv.DictReader(f):
        samples.append((kdl.Vector(float(row["x"]), float(row["y"]), float(row["z"])),
                        kdl.Vector(float(row["tx"]), float(row["ty"]), float(row["tz"]))))

worst_tip = worst_axis = 0.0
count = 0
with open(f"{folder}/joints.csv") as f:
    for row in csv.DictReader(f):
        q = kdl.JntArray(6)
        for j in range(6):
            q[j] = float(row[f"q{j + 1}"])
        flange = kdl.Frame()
        if solver.JntToCart(q, flange) < 0:
            print(f"check_ur5_pykdl: KDL failed on sample {row['sample']}", file=sys.stderr)
            sys.exit(1)
        part = base * flange * flange_to_part
        point, direction = samples[int(row["sample"])]
        worst_tip = max(worst_tip, (part * point - tip).Norm())
        t = part.M * direction
        t = t / t.Norm()
        worst_axis = max(worst_axis, math.degrees(math.acos(max(-1.0, min(1.0, kdl.dot(t, up))))))
        count += 1

print(f"check_ur5_pykdl: {count} configurations of {len(samples)} samples; largest tip error "
      f"{worst_tip:.2e} mm, largest axis error {worst_axis:.2e} deg")
sys.exit(0 if count > 0 and worst_tip <= 0.01 and worst_axis <= 0.01 else 1)
