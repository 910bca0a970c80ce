#!/usr/bin/env python3
"""Build the arm's planar two-link skeleton in OpenSim 4.6 and compare its mass matrix with
the one pulsr-arm computes, over a grid of joint angles.

Usage: opensim_mass_matrix.py GRID.json
GRID.json (written by crates/arm/tests/skeleton.rs) holds the segments (length, mass, com,
inertia_com) and a list of {"q": [q1, q2], "M": [[..],[..]]} from Rust. The skeleton: ground ->
pin (shoulder, vertical axis) -> upper arm -> pin (elbow) -> forearm, no gravity, each body's
centre of mass on its long axis. Prints the largest relative difference and exits 1 if it
exceeds 1e-9 (2 if opensim is not importable).
"""
import json
import sys

try:
    import opensim as osim
except ImportError:  # the test skips on this code
    print("opensim is not importable")
    sys.exit(2)


def build(upper, fore):
    model = osim.Model()
    model.setName("pulsr_arm_skeleton")
    model.setGravity(osim.Vec3(0, 0, 0))
    ground = model.getGround()

    def body(name, seg):
        # Segment along x; rotation about z (vertical in the table frame's x-y plane).
        i = seg["inertia_com"]
        b = osim.Body(name, seg["mass"], osim.Vec3(seg["com"], 0, 0), osim.Inertia(i, i, i))
        model.addBody(b)
        return b

    ua = body("upper_arm", upper)
    fa = body("forearm", fore)
    sh = osim.PinJoint("shoulder", ground, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0),
                       ua, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0))
    el = osim.PinJoint("elbow", ua, osim.Vec3(upper["length"], 0, 0), osim.Vec3(0, 0, 0),
                       fa, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0))
    model.addJoint(sh)
    model.addJoint(el)
    model.finalizeConnections()
    return model


def main():
    data = json.load(open(sys.argv[1]))
    model = build(data["upper_arm"], data["forearm"])
    state = model.initSystem()
    matter = model.getMatterSubsystem()
    coords = model.getCoordinateSet()
    worst = 0.0
    for point in data["grid"]:
        coords.get(0).setValue(state, point["q"][0], False)
        coords.get(1).setValue(state, point["q"][1], False)
        model.realizePosition(state)
        m = osim.Matrix()
        matter.calcM(state, m)
        for i in range(2):
            for j in range(2):
                ref = point["M"][i][j]
                worst = max(worst, abs(m.get(i, j) - ref) / max(abs(ref), 1e-12))
    print(f"max relative difference over {len(data['grid'])} postures: {worst:.3e}")
    sys.exit(0 if worst < 1e-9 else 1)


if __name__ == "__main__":
    main()
