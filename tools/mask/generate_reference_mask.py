#!/usr/bin/env python3
"""Generates Mimic's reference wrinkle mask, data/masks/reference.json.

The mask is a Cardinal-spline control grid whose knot lines follow the expressive wrinkles of
Hjortsjo's atlas (Viaud & Yahia 1992, section 3). It is built in three steps, documented in
docs/reference-mask.md:

1. A regular plane (s0, y0) in millimetres holds the grid: columns at fixed s0, rows at fixed
   y0, denser where the face has detail; wrinkle lines are chosen columns and rows.
2. A smooth, monotone warp bends that plane into the face chart (s, y): s is arc length around
   a vertical head axis, y is height. The warp fans the crow's-feet rows out from the eye
   corner, curves the nasolabial and marionette columns around the mouth, dips the lower-eyelid
   row and tilts the bunny-line columns, so that grid lines run along the wrinkles.
3. The chart is wrapped around a super-elliptic head and a sculpted relief (brow ridge, eye
   sockets, eyelids, nose, nose wings, cheeks, lips, mouth line, chin, jaw) is added along the
   radial direction, giving millimetre control points: +Y up, face toward +Z, subject's left +X.

Only the Python standard library is used. Run: python3 tools/mask/generate_reference_mask.py
"""
import json
import math
import os
import sys

R0 = 95.0  # chart radius: s = R0 * theta

# Regular-plane columns (left half, s0 >= 0; mirrored) and rows (bottom to top). The first and
# last entries of each are the outer ring of the grid: they shape tangents, and the surface
# does not pass through them.
COLS_HALF = [0, 6.5, 10, 14, 19, 22.5, 27, 32, 37, 42, 47, 52, 58, 64, 71, 79, 88, 98, 110,
             123, 137, 152, 167]
ROWS = [-118, -110, -103, -96, -89, -82, -77, -72, -68.5, -65, -61.5, -58, -53, -48, -43, -38,
        -33, -28, -23, -18, -13, -9, -4.5, 0, 4.5, 8, 11, 16, 21, 25.5, 30, 34.5, 39, 43.5, 48,
        52.5, 57, 63, 70, 77, 84]
COLS = [-c for c in reversed(COLS_HALF[1:])] + COLS_HALF


def smoothstep(a, b, x):
    t = min(1.0, max(0.0, (x - a) / (b - a)))
    return t * t * (3 - 2 * t)


def gauss(x, c, sigma):
    return math.exp(-0.5 * ((x - c) / sigma) ** 2)


def g2(s, y, cs, cy, ss, sy):
    return gauss(s, cs, ss) * gauss(y, cy, sy)


# ---------------------------------------------------------------------------------------------
# Step 2: the warp from the regular plane to the face chart.

def warp(s0, y0):
    a0 = abs(s0)
    sign = 1.0 if s0 >= 0 else -1.0
    y = y0
    # Crow's feet: rows near eye level fan out lateral to the outer eye corner.
    fan = 1.2 * smoothstep(47, 72, a0) * math.exp(-(y0 / 14.0) ** 2)
    y += y0 * fan
    # Lower eyelid: the row below the eye sags under the eyeball.
    y -= 2.5 * gauss(a0, 32, 13) * gauss(y0, -9, 4)
    # Mentolabial sulcus: a gentle smile-shaped groove.
    y += 3.0 * (1 - gauss(a0, 0, 14)) * gauss(y0, -82, 6)
    # The lower boundary follows the jaw line, rising toward the ears.
    if y0 < -85:
        y = -85 + (y - (-85)) * (1 - 0.7 * smoothstep(40, 110, a0))
    # Bunny lines: columns beside the nasal bridge tilt down and outward.
    ramp = smoothstep(-4.5, -23, y0) * (1 - smoothstep(-23, -45, y0))
    a = a0 + 4.0 * gauss(a0, 10, 5) * ramp * (1 if a0 > 0 else 0)
    # Around the mouth the columns spread: the nasolabial column runs from the nose wing to
    # beside the mouth corner, the marionette column from the mouth corner to the jaw.
    spread = 0.6 * smoothstep(-36, -66, y)
    a *= 1 + spread * math.exp(-(a / 45.0) ** 2)
    return sign * a, y


# ---------------------------------------------------------------------------------------------
# Step 3: head shape and facial relief in the chart.

def catmull_rom_1d(table, x):
    """Interpolates a sorted [(x, value)] table with a Catmull-Rom curve."""
    table = sorted(table)
    xs = [p[0] for p in table]
    if x <= xs[0]:
        return table[0][1]
    if x >= xs[-1]:
        return table[-1][1]
    k = max(i for i in range(len(xs) - 1) if xs[i] <= x)
    p = [table[max(0, min(len(table) - 1, k + d))][1] for d in (-1, 0, 1, 2)]
    t = (x - xs[k]) / (xs[k + 1] - xs[k])
    return 0.5 * ((2 * p[1]) + (-p[0] + p[2]) * t + (2 * p[0] - 5 * p[1] + 4 * p[2] - p[3]) * t * t
                  + (-p[0] + 3 * p[1] - 3 * p[2] + p[3]) * t ** 3)


NOSE_PROFILE = [(14, 0), (9, 3), (0, 6), (-10, 10), (-20, 14.5), (-30, 19.5), (-36, 22),
                (-40, 20.5), (-44, 15), (-48, 5), (-53, 0)]
NOSE_WIDTH = [(9, 5.5), (0, 6), (-20, 7), (-34, 9), (-44, 10), (-53, 10)]


def relief(s, y):
    a = abs(s)
    r = 0.0
    # Forehead, brow ridge and glabella.
    r += 5.0 * g2(a, y, 30, 17, 20, 6)
    r += 3.0 * g2(s, y, 0, 14, 10, 7)
    # Eye sockets, the eyeball under the lids, the palpebral fissure and the lid creases.
    r -= 15.0 * g2(a, y, 32, 1, 13, 10)
    r += 10.0 * g2(a, y, 32, 0, 10, 7)
    eye_span = math.exp(-((a - 32) / 15.5) ** 4)
    r -= 2.5 * eye_span * gauss(y, 0, 1.5)
    r -= 1.2 * eye_span * gauss(y, 8, 1.5)
    r += 0.8 * eye_span * gauss(y, -4.5, 1.5)
    # Nose: a ridge from the nasion to the tip, wings (alae) with their creases, nostrils.
    r += catmull_rom_1d(NOSE_PROFILE, y) * gauss(s, 0, catmull_rom_1d(NOSE_WIDTH, y))
    r += 3.0 * g2(s, y, 0, -37, 6, 4)
    r += 7.0 * g2(a, y, 15, -40, 5, 5)
    r -= 1.2 * g2(a, y, 21, -38, 3, 5)
    r -= 1.2 * g2(a, y, 7, -45, 3, 2.5)
    # Cheeks and cheekbones; a slight hollow at the temples.
    r += 7.0 * g2(a, y, 44, -28, 18, 16)
    r += 4.0 * g2(a, y, 55, -10, 14, 8)
    r -= 3.0 * g2(a, y, 68, 15, 10, 12)
    # Mouth: the muzzle, both lips, the mouth line, its corners, the philtrum.
    r += 9.0 * g2(s, y, 0, -66, 28, 20)
    lip_span = 1 - smoothstep(20, 28, a)
    r += 2.5 * lip_span * gauss(y, -60, 3)
    r += 3.5 * g2(s, y, 0, -70, 17, 3.5)
    r -= 3.0 * lip_span * gauss(y, -65, 1.6)
    r -= 2.0 * g2(a, y, 26, -65, 3, 3)
    r -= 1.0 * g2(s, y, 0, -53, 2.5, 4)
    # Mentolabial sulcus and chin.
    r -= 2.5 * g2(s, y, 0, -82, 16, 3)
    r += 7.0 * g2(s, y, 0, -96, 14, 9)
    return r


def head_radius(theta, y):
    ax, az, p = 74.0, 92.0, 2.3
    c, sn = abs(math.cos(theta)), abs(math.sin(theta))
    rho = 1.0 / ((sn / ax) ** p + (c / az) ** p) ** (1.0 / p)
    if y > 25:  # the forehead slopes back toward the hairline
        rho -= 0.004 * (y - 25) ** 2
    if y < -50:  # the lower face recedes a little
        rho -= 0.0015 * (-50 - y) ** 2
    rho -= 18.0 * smoothstep(-60, -110, y) * math.sin(theta) ** 2  # the jaw narrows
    return rho


def chart_to_3d(s, y):
    theta = s / R0
    rho = head_radius(theta, y) + relief(s, y)
    return [rho * math.sin(theta), y, rho * math.cos(theta)]


def point_to_chart(p):
    return R0 * math.atan2(p[0], p[2]), p[1]


# ---------------------------------------------------------------------------------------------
# Cardinal (Catmull-Rom) evaluation, to place characteristic points at exact (u, v).

def basis(t, s=0.5):
    t2, t3 = t * t, t * t * t
    return [-s * t3 + 2 * s * t2 - s * t, (2 - s) * t3 + (s - 3) * t2 + 1,
            (s - 2) * t3 + (3 - 2 * s) * t2 + s * t, s * t3 - s * t2]


def evaluate(grid, nu, nv, u, v):
    pu = min(int(math.floor(u)), nu - 4)
    pv = min(int(math.floor(v)), nv - 4)
    bu, bv = basis(u - pu), basis(v - pv)
    out = [0.0, 0.0, 0.0]
    for b in range(4):
        for a in range(4):
            w = bu[a] * bv[b]
            p = grid[(pu + a) + nu * (pv + b)]
            for k in range(3):
                out[k] += w * p[k]
    return out


def locate(grid, nu, nv, target):
    """(u, v) whose surface point has chart coordinates `target`, by Gauss-Newton."""
    best = None
    for v in range(nv - 2):
        for u in range(nu - 2):
            c = point_to_chart(evaluate(grid, nu, nv, u, v))
            d = (c[0] - target[0]) ** 2 + (c[1] - target[1]) ** 2
            if best is None or d < best[0]:
                best = (d, float(u), float(v))
    u, v = best[1], best[2]
    umax, vmax = nu - 3, nv - 3
    for _ in range(50):
        c = point_to_chart(evaluate(grid, nu, nv, u, v))
        r = (c[0] - target[0], c[1] - target[1])
        h = 1e-5
        cu = point_to_chart(evaluate(grid, nu, nv, min(u + h, umax), v))
        cv = point_to_chart(evaluate(grid, nu, nv, u, min(v + h, vmax)))
        j = [[(cu[0] - c[0]) / h, (cv[0] - c[0]) / h], [(cu[1] - c[1]) / h, (cv[1] - c[1]) / h]]
        det = j[0][0] * j[1][1] - j[0][1] * j[1][0]
        if det == 0:  # clamped at the border: the best grid point is the answer
            break
        du = (j[1][1] * r[0] - j[0][1] * r[1]) / det
        dv = (-j[1][0] * r[0] + j[0][0] * r[1]) / det
        u = min(max(u - du, 0.0), umax)
        v = min(max(v - dv, 0.0), vmax)
        if abs(du) + abs(dv) < 1e-9:
            break
    return [round(u, 6), round(v, 6)]


# ---------------------------------------------------------------------------------------------
# The wrinkles, as (axis, line, run) in regular-plane millimetres, converted to knot indices.

def col_knot(s0):
    return COLS.index(s0) - 1


def row_knot(y0):
    return ROWS.index(y0) - 1


def horizontal(wid, y0, s_from, s_to, kind, actions, width, emphasis=1.0):
    return {"id": wid, "axis": "v", "line": row_knot(y0), "from": col_knot(s_from),
            "to": col_knot(s_to), "kind": kind, "actions": actions, "emphasis": emphasis,
            "width": width}


def vertical(wid, s0, y_from, y_to, kind, actions, width, emphasis=1.0):
    return {"id": wid, "axis": "u", "line": col_knot(s0), "from": row_knot(y_from),
            "to": row_knot(y_to), "kind": kind, "actions": actions, "emphasis": emphasis,
            "width": width}


def wrinkles():
    sym, asym = "symmetric", "asymmetric"
    w = []
    for k, y0 in enumerate([30, 39, 48, 57]):
        w.append(horizontal(f"forehead_{k + 1}", y0, -52, 52, sym,
                            ["frontalis_inner_l", "frontalis_inner_r", "frontalis_outer_l",
                             "frontalis_outer_r"], 5.0, 1.0 if k < 3 else 0.8))
    for side, sg in (("l", 1), ("r", -1)):
        w.append(vertical(f"glabella_vertical_{side}", sg * 6.5, 11, 30, sym,
                          [f"corrugator_{side}"], 3.5))
    w.append(horizontal("glabella_transverse", 11, -6.5, 6.5, sym,
                        ["procerus"], 3.5))
    for side, sg in (("l", 1), ("r", -1)):
        lo, hi = (52, 71) if sg > 0 else (-71, -52)
        for k, y0 in enumerate([4.5, 0, -4.5]):
            w.append(horizontal(f"crows_feet_{side}_{k + 1}", y0, lo, hi, sym,
                                [f"orbicularis_oculi_orbital_{side}", f"zygomatic_major_{side}"],
                                3.0))
    for side, sg in (("l", 1), ("r", -1)):
        lo, hi = (19, 47) if sg > 0 else (-47, -19)
        w.append(horizontal(f"lower_eyelid_{side}", -9, lo, hi, sym,
                            [f"orbicularis_oculi_orbital_{side}", f"zygomatic_major_{side}"], 3.0,
                            0.8))
    for side, sg in (("l", 1), ("r", -1)):
        w.append(vertical(f"bunny_{side}", sg * 10, -23, -4.5, sym,
                          [f"nasalis_{side}", f"levator_labii_alaeque_{side}"], 3.0, 0.7))
    for side, sg in (("l", 1), ("r", -1)):
        w.append(vertical(f"nasolabial_{side}", sg * 22.5, -72, -38, asym,
                          [f"zygomatic_major_{side}", f"zygomatic_minor_{side}",
                           f"levator_labii_{side}", f"levator_labii_alaeque_{side}",
                           f"levator_anguli_oris_{side}"], 6.0, 1.2))
    for side, sg in (("l", 1), ("r", -1)):
        w.append(vertical(f"marionette_{side}", sg * 19, -96, -68.5, asym,
                          ["mentalis", f"zygomatic_major_{side}"], 5.0, 0.8))
    w.append(horizontal("mentolabial", -82, -14, 14, sym, ["mentalis", "orbicularis_oris_tighten"], 4.0))
    for side, sg in (("l", 1), ("r", -1)):
        w.append(vertical(f"perioral_upper_{side}", sg * 6.5, -61.5, -53, sym,
                          ["orbicularis_oris_tighten", "orbicularis_oris_pucker"], 2.5, 0.6))
    return w


# Characteristic points (paper section 3.2), in chart millimetres.
POINTS = {
    "eye_outer_l": (47, 0), "eye_inner_l": (17, 0), "eye_inner_r": (-17, 0),
    "eye_outer_r": (-47, 0), "nasion": (0, 9), "nose_tip": (0, -37), "nose_wing_l": (19, -41),
    "nose_wing_r": (-19, -41), "mouth_corner_l": (26, -65), "mouth_corner_r": (-26, -65),
    "upper_lip_mid": (0, -60), "lower_lip_mid": (0, -71), "chin": (0, -98),
    "forehead_top": (0, 72), "temple_l": (68, 15), "temple_r": (-68, 15),
    "jaw_angle_l": (108, -82), "jaw_angle_r": (-108, -82),
}


# ---------------------------------------------------------------------------------------------
# Facial actions (paper section 4): each is one muscle's force field, placed in chart
# millimetres on the subject's left (mirrored for the right) and stored in (u, v), so that it
# follows the mask onto any face. docs/muscles.md gives each force type's formula.
#   origin, insertion: chart points (s, y); zone: centre (s, y), radii (mm across, mm up),
#   inner fraction of full weight; strength: peak force per node (g mm / s^2), or for the jaw
#   the stiffness (g / s^2) that drives the skin toward the rotated jaw (equal to the skin's
#   rest feedback, the rest position then moves with the bone); param: type-specific (for a
#   linear muscle, how far its zone is swept from the insertion toward the origin, 0 to 1).

ACTIONS = [
    # id, muscle, side, FACS, type, origin, insertion, zone centre, zone radii, inner,
    # strength, param
    ("frontalis_inner", "frontalis", "AU1", "sheet", (12, 70), (12, 17), (12, 42), (16, 30),
     0.75, 150.0, 0.0),
    ("frontalis_outer", "frontalis", "AU2", "sheet", (40, 68), (40, 15), (40, 40), (16, 28),
     0.75, 150.0, 0.0),
    ("corrugator", "corrugator", "AU4", "linear", (4, 11), (22, 19), (15, 17), (14, 9), 0.3,
     170.0, 0.0),
    ("orbicularis_oculi_orbital", "orbicularis_oculi", "AU6", "sphincter", (32, 0), (32, 0),
     (32, 0), (34, 28), 0.0, 260.0, 0.0),
    ("orbicularis_oculi_palpebral", "orbicularis_oculi", "AU7", "lid", (32, 0), (32, 0),
     (32, 0), (17, 12), 0.25, 160.0, 0.3),
    # The skin of the side of the nose bunches toward the nasal bridge, where the transverse
    # nasalis's aponeurosis joins its fellow of the other side: the line is the midline. The
    # zone is centred on the side of the nose, lateral of the stiff dorsum (the nose's skin zone
    # reaches 9 mm from the midline): centred at 12 mm it pressed the soft skin against the
    # stiff and folded it at their boundary (16 triangles at amplitude 2). With the line 6 mm
    # out, inside the stiff zone, the dorsum between them was barely pulled and held while the
    # side of the nose moved as a block, and the soft skin between them folded (14 triangles on
    # the transferred face at amplitude 2). Strength 137 moves the zone centre as far at 1.
    ("nasalis", "nasalis", "AU39", "line", (0, -8), (0, -40), (15, -27), (9, 14), 0.3, 137.0,
     0.0),
    # Levator labii superioris alaeque nasi is swept along the whole muscle to its origin beside
    # the nasion (param 1) and its zone centred at the insertion's height: around the insertion
    # alone, its fall-off lay on the concave junction above the nose wing, and the wing's skin
    # was pushed up its slope into it (4 and 8 triangles at amplitudes 1.5 and 2). Strength 155
    # lifts the nose wing as far at amplitude 1.
    ("levator_labii_alaeque", "levator_labii_alaeque", "AU9", "linear", (9, 4), (18, -46),
     (16, -46), (9, 11), 0.3, 155.0, 1.0),
    ("levator_labii", "levator_labii", "AU10", "linear", (28, -20), (14, -57), (14, -56),
     (11, 8), 0.3, 200.0, 0.0),
    # Zygomatic minor, swept to its origin as zygomatic major, with its zone centred 5 mm
    # lateral of the insertion, on the groove where the upper lip meets the cheek: centred on
    # the insertion, the zone's fall-off lay on that groove and compressed it until it folded
    # (16 triangles at amplitude 2); centred 4 mm lateral, the transferred face's right side
    # still turned one over at 2. Strength 200 moves the insertion as far at amplitude 1.
    ("zygomatic_minor", "zygomatic_minor", "AU11", "linear", (50, -20), (20, -58), (25, -57),
     (10, 8), 0.3, 200.0, 1.0),
    # Zygomatic major's zone is swept along the whole muscle to its origin (param 1, the pull
    # falling linearly from the insertion to the zygoma): around the insertion alone, its
    # fall-off compressed the few millimetres of skin just lateral of the mouth corner and folded
    # them from amplitude 1.2. Over the whole muscle more skin is pulled, so the strength that
    # moves the corner as far at amplitude 1 is 227 instead of 260.
    ("zygomatic_major", "zygomatic_major", "AU12", "linear", (72, -26), (27, -65), (27, -65),
     (14, 11), 0.3, 227.0, 1.0),
    ("levator_anguli_oris", "levator_anguli_oris", "AU13", "linear", (30, -36), (27, -63),
     (27, -64), (10, 9), 0.3, 220.0, 0.0),
]
MIDLINE_ACTIONS = [
    ("procerus", "procerus", "AU4", "linear", (0, -10), (0, 15), (0, 14), (9, 9), 0.3, 160.0,
     0.0),
    # Mentalis: parallel fibres pulling the chin's skin straight up, the pull growing from the
    # mouth line to the chin boss, so the lower lip rises with the chin (AU17) and the
    # mentolabial groove between them is not compressed alone. As a linear muscle toward one
    # point just below the lip, the skin converged on the groove and folded it.
    ("mentalis", "mentalis", "AU17", "sheet", (0, -66), (0, -97), (0, -86), (18, 18), 0.4,
     220.0, 0.0),
    ("orbicularis_oris_pucker", "orbicularis_oris", "AU18", "pucker", (0, -66), (0, -66),
     (0, -66), (42, 18), 0.3, 260.0, 3.0),
    # The tightener's ring reaches 54 mm to the sides (twice the mouth's half-width) and 15 mm
    # up and down: the pull is the distance over the long radius, so a wider ring draws the
    # corners in further for the same strength while pressing the lower lip up less. At 42 x 17
    # the lower lip, pushed up toward its free edge while drawn in, bunched at its midline (4
    # triangles at amplitude 2, 9 on the transferred face).
    ("orbicularis_oris_tighten", "orbicularis_oris", "AU23", "sphincter", (0, -66), (0, -66),
     (0, -66), (54, 15), 0.3, 260.0, 0.0),
    # The jaw turns about the axis through both temporomandibular joints; its zone is the band
    # below the mouth line (radii: lateral extent, half-height of the band across the lips).
    # The band runs from the upper lip (-60, not moved) to below the mentolabial groove (-84,
    # moved with the bone), so that the closed lips and the chin share the stretch; a band of
    # +-5 mm at the mouth line stretched a few rows of the lips and folded the groove below.
    # The two points are the ends of the opening axis, 47 mm below the joints (-28) on the rami:
    # the turn about the condyles with their forward glide onto the articular eminence (g mm per
    # radian) is, to first order in the angle, a turn about an axis g mm lower. About the joints
    # alone the skin over the side of the jaw slid back with the bone into skin that did not, and
    # folded from amplitude 1.5. The lateral extent (238, by the metric of the chart's middle)
    # fades the weight over the whole side of the jaw (at 140 it reached 0 79 mm from the
    # midline). 17.1 degrees at amplitude 1 part the lips as far as 16 about the joints did.
    ("jaw_open", "masseter", "AU26", "jaw", (112, -75), (-112, -75), (0, -72), (238, 12), 0.0,
     20.0, 17.1),
    ("jaw_clench", "masseter", "AU31", "pressure", (96, -70), (96, -70), (96, -70), (16, 20),
     0.3, 500.0, 0.0),
]

# Skin stiffness over the face (paper section 4: "sprung objects" need not be uniform): thin
# eyelids and lips give, the nose is stiff. stiffness multiplies the springs' k.
SKIN_ZONES = [
    ("eyelid", (32, 0), (16, 9), 0.4, 0.35),
    ("nose", (0, -25), (9, 22), 0.5, 2.5),
    ("lips", (0, -66), (28, 10), 0.3, 0.7),
]

# The paper's expressions (figures 10-16) as action amplitudes in [0, 1].
def both(amps):
    out = {}
    for k, v in amps.items():
        out[k + "_l"] = v
        out[k + "_r"] = v
    return out


EXPRESSIONS = {
    "neutral": {},
    "disgust": {**both({"levator_labii_alaeque": 1.0, "levator_labii": 0.6, "nasalis": 0.6,
                        "corrugator": 0.5, "orbicularis_oculi_orbital": 0.3}),
                "procerus": 0.6, "mentalis": 0.3},
    "surprise": {**both({"frontalis_inner": 1.0, "frontalis_outer": 0.9}), "jaw_open": 0.45},
    "happiness_1": both({"zygomatic_major": 0.8, "orbicularis_oculi_orbital": 0.4}),
    "happiness_2": {**both({"zygomatic_major": 1.0, "zygomatic_minor": 0.5,
                            "levator_anguli_oris": 0.5, "orbicularis_oculi_orbital": 0.8,
                            "levator_labii": 0.3}), "jaw_open": 0.35},
    "scepticism": {"frontalis_outer_l": 1.0, "frontalis_inner_l": 0.5, "corrugator_r": 0.7,
                   "orbicularis_oculi_orbital_r": 0.3, "zygomatic_major_l": 0.3,
                   "mentalis": 0.3},
    "really": {**both({"frontalis_inner": 0.8, "corrugator": 0.3}), "mentalis": 0.7,
               "orbicularis_oris_tighten": 0.5},
}


def chart_metric(grid, nu, nv, uv):
    """Millimetres of chart per unit of u and of v at uv (for zone radii)."""
    h = 1e-3
    u, v = uv
    c = point_to_chart(evaluate(grid, nu, nv, u, v))
    cu = point_to_chart(evaluate(grid, nu, nv, u + h, v))
    cv = point_to_chart(evaluate(grid, nu, nv, u, v + h))
    return abs(cu[0] - c[0]) / h, abs(cv[1] - c[1]) / h


def mirror_uv(nu, uv):
    return [round(nu - 3 - uv[0], 6), uv[1]]


def zone_json(grid, nu, nv, centre, radii, inner):
    c = locate(grid, nu, nv, centre)
    if centre[0] == 0:
        c[0] = round((nu - 3) / 2.0, 6)
    mu, mv = chart_metric(grid, nu, nv, c)
    return {"centre": c, "radii": [round(radii[0] / mu, 4), round(radii[1] / mv, 4)],
            "inner": inner}


def mirror_zone(nu, z):
    return {"centre": mirror_uv(nu, z["centre"]), "radii": z["radii"], "inner": z["inner"]}


def located(grid, nu, nv, target):
    uv = locate(grid, nu, nv, target)
    if target[0] == 0:
        uv[0] = round((nu - 3) / 2.0, 6)
    return uv


def field(grid, nu, nv, kind, o, i, zc, zr, inner, strength, param):
    return {"type": kind, "origin": located(grid, nu, nv, o),
            "insertion": located(grid, nu, nv, i),
            "zone": zone_json(grid, nu, nv, zc, zr, inner), "strength": strength,
            "param": param}


def mirror_field(nu, f):
    return dict(f, origin=mirror_uv(nu, f["origin"]), insertion=mirror_uv(nu, f["insertion"]),
                zone=mirror_zone(nu, f["zone"]))


def actions(grid, nu, nv):
    """Each action is a group of force fields (usually one)."""
    out = []
    for aid, muscle, facs, kind, o, i, zc, zr, inner, strength, param in ACTIONS:
        f = field(grid, nu, nv, kind, o, i, zc, zr, inner, strength, param)
        for side, fs in (("l", f), ("r", mirror_field(nu, f))):
            out.append({"id": f"{aid}_{side}", "muscle": muscle, "side": side, "facs": facs,
                        "fields": [fs]})
    for aid, muscle, facs, kind, o, i, zc, zr, inner, strength, param in MIDLINE_ACTIONS:
        f = field(grid, nu, nv, kind, o, i, zc, zr, inner, strength, param)
        if kind == "jaw":  # the two joints are mirror images of each other
            f["insertion"] = mirror_uv(nu, f["origin"])
        fields = [f]
        if o[0] != 0 and kind != "jaw":  # a paired muscle acting as one (both masseters)
            fields.append(mirror_field(nu, f))
        out.append({"id": aid, "muscle": muscle, "side": "", "facs": facs, "fields": fields})
    return out


def skin_zones(grid, nu, nv):
    out = []
    for zid, c, r, inner, k in SKIN_ZONES:
        z = zone_json(grid, nu, nv, c, r, inner)
        if c[0] == 0:
            out.append({"id": zid, "zone": z, "stiffness": k})
        else:
            out.append({"id": zid + "_l", "zone": z, "stiffness": k})
            out.append({"id": zid + "_r", "zone": mirror_zone(nu, z), "stiffness": k})
    return out


def build():
    nu, nv = len(COLS), len(ROWS)
    grid = []
    for y0 in ROWS:
        for s0 in COLS:
            s, y = warp(s0, y0)
            grid.append(chart_to_3d(s, y))
    # Exact mirror symmetry: the right half is the reflection of the left half.
    for j in range(nv):
        for i in range(nu // 2):
            p = grid[(nu - 1 - i) + nu * j]
            grid[i + nu * j] = [-p[0], p[1], p[2]]
        grid[nu // 2 + nu * j][0] = 0.0
    points = {}
    for pid, target in POINTS.items():
        if target[0] < 0:
            continue
        uv = locate(grid, nu, nv, target)
        points[pid] = uv
        mirror = pid.replace("_l", "_r") if pid.endswith("_l") else None
        if mirror and mirror in POINTS:
            points[mirror] = [round(nu - 3 - uv[0], 6), uv[1]]
        elif target[0] == 0:
            points[pid] = [round((nu - 3) / 2.0, 6), uv[1]]
    points = {k: points[k] for k in POINTS}
    return {
        "format": "mimic-wrinkle-mask",
        "version": 1,
        "name": "reference",
        "units": "mm",
        "tension": 0.5,
        "provenance": "Generated by tools/mask/generate_reference_mask.py; wrinkle layout after "
                      "Hjortsjo, Human Mimicry (1969); see docs/reference-mask.md.",
        "grid": {"nu": nu, "nv": nv,
                 "points": [[round(c, 4) for c in p] for p in grid]},
        "wrinkles": wrinkles(),
        "points": points,
        "actions": actions(grid, nu, nv),
        "skin": skin_zones(grid, nu, nv),
        "expressions": EXPRESSIONS,
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(here, "..", "..", "data", "masks", "reference.json")
    if len(sys.argv) > 1:
        out = sys.argv[1]
    mask = build()
    text = json.dumps(mask, indent=1)
    # Keep each control point on one line so diffs of the data stay readable.
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(compact(text) + "\n")
    os.replace(tmp, out)
    print(f"wrote {out}: {mask['grid']['nu']}x{mask['grid']['nv']} control points, "
          f"{len(mask['wrinkles'])} wrinkles, {len(mask['points'])} points")


def compact(text):
    import re
    return re.sub(r"\[\s+([-0-9.e,\s]+?)\s+\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)


if __name__ == "__main__":
    main()
