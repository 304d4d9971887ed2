#!/usr/bin/env python3
"""Generate the belted sled examples with belt-to-body contact: the 75 kg rigid block of
make_models.py on the 40 km/h sled, with body ellipsoids for torso, pelvis and thighs that the
belt webbing wraps and slides over, for the SOTA and AF restraint presets in the same posture
(like for like):

  examples/belted_sled_webbing_{sota,af}.toml            backrest 23 deg (upright)
  examples/belted_sled_webbing_{sota,af}_reclined.toml   backrest 48 deg (reclined)

The posture (backrest angle, where the torso is and so the belt's path over it) is the model's;
the preset brings only the restraint settings, so each pair differs only in `preset`.

Pulse: the sled motion of the Shaw et al. (2009) Gold Standard 1 sled tests (40 km/h, belted
PMHS) as followed by the SAFER HBM v11 simulation (saferhbm/validation@c6b2675, Apache-2.0; file
shaw2009_gs1_sled_motion.csv here, copied verbatim with its provenance header). The sled is an
acceleration sled moving in -x; in the sled frame the occupant gets the body load
-a_sled = +x. The raw accel column is a 1 ms central difference (noisy); it is smoothed with a
centred 5-point moving average and sampled every 2 ms. Only the standard library is used.
Run from the repository root: python3 examples/belted_sled/make_models.py
"""
import csv
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

rows = []
with open(os.path.join(HERE, "shaw2009_gs1_sled_motion.csv")) as f:
    for r in csv.reader(l for l in f if not l.startswith("#")):
        if r[0].strip() == "time_ms":
            continue
        if r[4].strip():
            rows.append((float(r[0]), float(r[4])))
t = [r[0] for r in rows]
a = [-r[1] for r in rows]  # occupant load in g, +x (sled accelerates in -x)
sm = [sum(a[max(0, i - 2):i + 3]) / len(a[max(0, i - 2):i + 3]) for i in range(len(a))]
pts = [(ti, max(0.0, si)) for ti, si in zip(t, sm) if 0 <= ti <= 160 and int(ti) % 2 == 0]
pts[0] = (0.0, 0.0)
dv = sum(0.5 * (pts[i][1] + pts[i + 1][1]) * (pts[i + 1][0] - pts[i][0]) for i in range(len(pts) - 1)) * 9.80665e-3
xs = ", ".join(f"{p[0]:g}" for p in pts)
ys = ", ".join(f"{p[1]:.4f}" for p in pts)


import math

# Body geometry of the block at the upright posture (occupant frame, m): ellipsoid centres,
# semi-axes (local x = depth, y = half width, z = along the torso) and the torso's tilt, the
# backrest angle (the long axis along the backrest's upward tangent).
TORSO_C, TORSO_AX = (0.03, 0.0, -0.37), (0.13, 0.17, 0.25)
PELVIS_C, PELVIS_AX = (0.03, 0.0, -0.06), (0.12, 0.17, 0.13)
# The thighs (one ellipsoid for both) in front of the pelvis: the lap belt lies in the crease
# between pelvis and thighs, which keeps it from sliding down off the round pelvis.
THIGH_C, THIGH_AX = (0.24, 0.0, 0.0), (0.26, 0.17, 0.06)
HIP = (0.0, 0.0, 0.0)            # the torso reclines about the H-point
UPRIGHT = 23.0
# Nominal belt points of the presets (upright occupant), and the end of the shoulder belt's
# run near the inboard hip.
CLAVICLE, STERNUM, LOWER = (0.08, -0.12, -0.46), (0.17, 0.02, -0.27), (0.11, 0.15, -0.15)
GAP = 0.001                      # webbing starts 1 mm off the body surfaces


def rot_y(p, a, about=HIP):
    x, y, z = (p[0] - about[0], p[1] - about[1], p[2] - about[2])
    c, s = math.cos(a), math.sin(a)
    return (about[0] + c * x + s * z, about[1] + y, about[2] - s * x + c * z)


def local(p, c, tilt):
    """Point p in the frame of an ellipsoid at c rotated by `tilt` about y."""
    return rot_y(p, -tilt, about=c)


def outside(p, c, ax, tilt):
    """p moved radially out of the ellipsoid (c, ax, tilt) to GAP beyond its surface."""
    lx, ly, lz = (v - w for v, w in zip(local(p, c, tilt), c))
    q = math.sqrt((lx / ax[0]) ** 2 + (ly / ax[1]) ** 2 + (lz / ax[2]) ** 2)
    r = math.sqrt(lx * lx + ly * ly + lz * lz)
    if r == 0.0:
        return p
    want = r / q + GAP  # surface along the ray, plus the gap
    if r >= want:
        return p
    k = want / r
    return rot_y((c[0] + lx * k, c[1] + ly * k, c[2] + lz * k), tilt, about=c)


def on_body(p, bodies):
    for _ in range(3):
        for c, ax, tilt in bodies:
            p = outside(p, c, ax, tilt)
    return p


def inside_value(p, c, ax):
    return sum(((p[i] - c[i]) / ax[i]) ** 2 for i in range(3)) - 1.0


def crease(phi):
    """Point of the pelvis surface at top-view angle phi where it meets the thighs (scanning
    the pelvis surface downward from its equator), or on the equator without a crease."""
    z_prev, p_prev = None, None
    for k in range(401):
        z = PELVIS_C[2] + PELVIS_AX[2] * (-0.999 + 1.998 * k / 400)
        s = math.sqrt(max(0.0, 1.0 - ((z - PELVIS_C[2]) / PELVIS_AX[2]) ** 2))
        p = (PELVIS_C[0] + PELVIS_AX[0] * s * math.cos(phi), PELVIS_AX[1] * s * math.sin(phi), z)
        v = inside_value(p, THIGH_C, THIGH_AX)
        if z_prev is not None and (z_prev > 0) != (v > 0):
            return p
        z_prev, p_prev = v, p
    s = 1.0
    return (PELVIS_C[0] + PELVIS_AX[0] * math.cos(phi), PELVIS_AX[1] * math.sin(phi), PELVIS_C[2])


def line(a, b, n):
    return [tuple(a[k] + (b[k] - a[k]) * i / n for k in range(3)) for i in range(n + 1)]


def posture(backrest_deg):
    d = math.radians(backrest_deg - UPRIGHT)
    tilt = math.radians(backrest_deg)
    torso_c = rot_y(TORSO_C, d)
    bodies = [(torso_c, TORSO_AX, tilt), (PELVIS_C, PELVIS_AX, 0.0), (THIGH_C, THIGH_AX, 0.0)]
    cl, st = rot_y(CLAVICLE, d), rot_y(STERNUM, d)
    shoulder = [on_body(p, bodies) for p in line(cl, st, 12)[:-1] + line(st, LOWER, 6)]
    lap = []
    for i in range(25):  # round the front of the pelvis from the inboard (+y) to the outboard side
        phi = math.radians(70.0 - 140.0 * i / 24)
        lap.append(on_body(crease(phi), bodies))
    # Ellipsoid orientation quaternion [w, x, y, z] of a rotation by `tilt` about y.
    q = (math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0)
    return torso_c, q, shoulder, lap


def fmt(p):
    return "[" + ", ".join(f"{v:.5f}" for v in p) + "]"


TEMPLATE = """# GENERATED by examples/belted_sled/make_webbing_models.py -- edit the script, not this file.
# Belted sled, {preset_upper} restraint preset (data/restraints/{preset}.toml), backrest {angle:g} deg: a
# rigid block of occupant mass (75 kg) on a 40 km/h sled pulse. Model frame = sled frame =
# restraint occupant frame (x forward, y right, z down, origin at the seat H-point reference);
# the vehicle deceleration is applied to the block as a body load (+x) and fed to the crash and
# retractor sensors. The block translates in x and z (rotations and y held). It carries a torso
# and a pelvis ellipsoid: the shoulder belt (clavicle .. lower chest) and the lap belt (round the
# front of the pelvis) are webbing nodes that wrap them and slide over them with Coulomb
# friction, while the belt stays one belt with the preset's retractor, slip rings,
# pretensioners and load limiter; the pelvis ellipsoid sits on the seat cushion. The posture
# (backrest angle, the torso's position, the belt's path over it) is set here, not by the preset:
# the SOTA and AF files at one angle differ only in `preset` (docs/belted_sled.md). The airbag
# of the preset deploys (its pressure is an output) but the block does not reach it.
title = "belted sled, 75 kg block, 40 km/h, {preset_upper} restraints, backrest {angle:g} deg"

[control]
t_end = 0.2             # the whole pulse (over by ~110 ms) and the rebound after it
dt = 1.0e-5              # accuracy, not stability: the pretensioner work converges only at
                         # ~1e-5 s (docs/belted_sled.md)
energy_ratio_tolerance = 0.05

[output]
rate = 2000.0

[gravity]
acceleration = [0.0, 0.0, 9.80665]

# Settle the block on the cushion and the webbing on the body under gravity before the pulse;
# the retractor holds the belt's fitting tension (pretension_n below) meanwhile.
[settle]
duration = 0.3
damping = 60.0

# Sled pulse, occupant load in g (+x): Shaw et al. 2009 GS1 sled motion, 5-point moving
# average of the 1 ms accel, every 2 ms (delta-v of this curve {dv:.2f} m/s = {dvk:.1f} km/h).
[[curves]]
id = 1
name = "Shaw 2009 GS1 sled pulse (g)"
x = [{xs}]
y = [{ys}]
x_scale = 0.001          # table in ms

[[rigid_bodies]]
id = 1
name = "occupant block"
mass = 75.0
position = [0.10, 0.0, -0.25]
inertia = [6.0, 6.0, 2.0]
fixed = "y rx ry rz"

# Torso, pelvis and thigh surfaces of the block (the belt wraps them; the pelvis sits on the
# cushion).
[[ellipsoids]]
id = 1
body = 1
center = {torso_c}
semi_axes = {torso_ax}
orientation = {torso_q}

[[ellipsoids]]
id = 2
body = 1
center = {pelvis_c}
semi_axes = {pelvis_ax}

[[ellipsoids]]
id = 3
body = 1
center = {thigh_c}
semi_axes = {thigh_ax}

[[body_loads]]
curve = 1
direction = [1.0, 0.0, 0.0]
scale = 9.80665

[[sensors]]
name = "block_x"
body = 1
quantity = "position"

[[sensors]]
name = "block_a"
body = 1
quantity = "acceleration"

# The lap belt's middle webbing node, in the block's frame (lap belt position on the pelvis).
[[sensors]]
name = "lap_belt_front"
node = {lap_mid}
quantity = "position"
frame = 1

[restraints]
preset = "{preset}"
backrest_angle_deg = {angle:g}     # posture: 23 upright, 48 reclined
origin = [0.0, 0.0, 0.0]
vehicle_deceleration = {{ curve = 1, scale = 9.80665 }}
pretension_n = {{ three_point = 50.0 }}   # belt fitting tension (example choice)

# Shoulder belt from the clavicle over the chest to the lower chest, and lap belt round the
# front of the pelvis: webbing nodes (25 mm elements, ids 9000000.. and 9010000..) on the body
# surfaces, belt-to-body friction 0.3 (belt and seat friction of 0.2-0.5 are the range a human
# body model study varied, Brynskog et al. 2024, Ann Biomed Eng 53:441).
[[restraints.webbing]]
belt = "three_point"
from = "clavicle"
to = "sternum"
element_length_m = 0.025
through = [{shoulder}]
ellipsoids = [1, 2, 3]
contact = {{ stiffness = 1.0e6, damping_ratio = 0.2, friction = 0.3 }}

[[restraints.webbing]]
belt = "three_point"
from = "lap_inboard"
to = "lap_outboard"
element_length_m = 0.025
through = [{lap}]
ellipsoids = [1, 2, 3]
contact = {{ stiffness = 1.0e6, damping_ratio = 0.2, friction = 0.3 }}

# The pelvis ellipsoid on the seat cushion (exact ellipsoid-plane depth, the preset's cushion
# law, stick/slip friction).
[[restraints.seat_contact]]
surface = "cushion"
ellipsoid = 2
"""


def resample_count(points, h):
    length = sum(math.dist(points[i], points[i + 1]) for i in range(len(points) - 1))
    return math.ceil(length / h - 1e-9) + 1


# Upright (23 deg) and reclined (48 deg) pairs.
ANGLES = [(23.0, ""), (48.0, "_reclined")]
for angle, suffix in ANGLES:
    torso_c, q, shoulder, lap = posture(angle)
    for preset in ["sota", "af"]:
        text = TEMPLATE.format(
            preset=preset,
            preset_upper=preset.upper(),
            angle=angle,
            xs=xs,
            ys=ys,
            dv=dv,
            dvk=dv * 3.6,
            torso_c=fmt(torso_c),
            torso_ax=fmt(TORSO_AX),
            torso_q=fmt(q),
            pelvis_c=fmt(PELVIS_C),
            pelvis_ax=fmt(PELVIS_AX),
            thigh_c=fmt(THIGH_C),
            thigh_ax=fmt(THIGH_AX),
            shoulder=", ".join(fmt(p) for p in shoulder),
            lap=", ".join(fmt(p) for p in lap),
            lap_mid=9_010_000 + resample_count(lap, 0.025) // 2,
        )
        with open(os.path.join(ROOT, "examples", f"belted_sled_webbing_{preset}{suffix}.toml"), "w") as f:
            f.write(text)
print(f"pulse: {len(pts)} points, delta-v {dv:.3f} m/s ({dv * 3.6:.2f} km/h), peak {max(p[1] for p in pts):.2f} g")
