#!/usr/bin/env python3
"""Writes the synthetic test layers of tests/data/layers/ (GeoJSON, mm).

These are the layers the tests own (the shared corpus, when present, only
adds cases).  Each is a shape whose medial axis a person can reason about:
smooth closed curves at several vertex counts, shapes with holes, several
parts, bars, teeth and a few awkward but valid ones.  Run it again to
regenerate; the output is deterministic (fixed seeds, rounded to 1e-6 mm).
"""
import json
import math
import os
import random
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layers")


def rnd(p):
    return [round(p[0], 6), round(p[1], 6)]


def ring(pts, ccw=True):
    """Closed ring, outer rings counter-clockwise, holes clockwise."""
    a = sum(pts[i][0] * pts[(i + 1) % len(pts)][1] - pts[(i + 1) % len(pts)][0] * pts[i][1]
            for i in range(len(pts)))
    if (a > 0) != ccw:
        pts = pts[::-1]
    pts = [rnd(p) for p in pts]
    return pts + [pts[0]]


def circle(cx, cy, r, n, phase=0.0):
    return [(cx + r * math.cos(phase + 2 * math.pi * i / n), cy + r * math.sin(phase + 2 * math.pi * i / n))
            for i in range(n)]


def ellipse(cx, cy, a, b, n):
    return [(cx + a * math.cos(2 * math.pi * i / n), cy + b * math.sin(2 * math.pi * i / n)) for i in range(n)]


def polar(cx, cy, f, n):
    return [(cx + f(2 * math.pi * i / n) * math.cos(2 * math.pi * i / n),
             cy + f(2 * math.pi * i / n) * math.sin(2 * math.pi * i / n)) for i in range(n)]


def rounded_rect(x0, y0, w, h, rc, per_arc):
    pts = []
    corners = [(x0 + w - rc, y0 + rc, -90), (x0 + w - rc, y0 + h - rc, 0), (x0 + rc, y0 + h - rc, 90),
               (x0 + rc, y0 + rc, 180)]
    for cx, cy, start in corners:
        for k in range(per_arc + 1):
            t = math.radians(start + 90.0 * k / per_arc)
            pts.append((cx + rc * math.cos(t), cy + rc * math.sin(t)))
    return pts


def gear(cx, cy, r_root, r_tip, teeth, per_tooth=8):
    pts = []
    n = teeth * per_tooth
    for i in range(n):
        t = 2 * math.pi * i / n
        phase = (i % per_tooth) / per_tooth
        r = r_tip if 0.25 <= phase < 0.75 else r_root
        pts.append((cx + r * math.cos(t), cy + r * math.sin(t)))
    return pts


def poly(rings_list):
    return {"type": "Polygon", "coordinates": rings_list}


def multi(polys):
    return {"type": "MultiPolygon", "coordinates": polys}


def layers():
    L = {}
    for n in (64, 200, 1000, 3000):
        L["circle_%d" % n] = ("circle r = 50 mm, %d vertices, centred at (1000, -500)" % n,
                              poly([ring(circle(1000, -500, 50, n))]))
    L["ellipse_2to1"] = ("ellipse 120 x 60 mm, 400 vertices", poly([ring(ellipse(0, 0, 60, 30, 400))]))
    L["ellipse_near_circle"] = ("ellipse 100 x 90 mm, 500 vertices", poly([ring(ellipse(0, 0, 50, 45, 500))]))
    L["ellipse_thin"] = ("ellipse 200 x 20 mm, 600 vertices", poly([ring(ellipse(0, 0, 100, 10, 600))]))
    L["rounded_rect"] = ("rectangle 120 x 60 mm with 10 mm corner radii (16 vertices a corner)",
                         poly([ring(rounded_rect(0, 0, 120, 60, 10, 16))]))
    L["gear20"] = ("spur gear, 20 teeth, root radius 40 mm, tip radius 48 mm", poly([ring(gear(0, 0, 40, 48, 20))]))
    L["plate_hole"] = ("plate 100 x 60 mm with a 30 mm hole (96 vertices) at its centre",
                       poly([ring([(0, 0), (100, 0), (100, 60), (0, 60)]), ring(circle(50, 30, 15, 96), False)]))
    L["plate_4holes"] = ("plate 120 x 120 mm with four 20 mm holes",
                         poly([ring([(0, 0), (120, 0), (120, 120), (0, 120)])] +
                              [ring(circle(cx, cy, 10, 64), False) for cx in (30, 90) for cy in (30, 90)]))
    L["hex_nut"] = ("hexagon 80 mm across corners with a 40 mm hole",
                    poly([ring(circle(0, 0, 40, 6)), ring(circle(0, 0, 20, 120), False)]))
    L["star7"] = ("7-arm star, outer radius 60, inner radius 30",
                  poly([ring([((60 if i % 2 == 0 else 30) * math.cos(math.pi * i / 7),
                               (60 if i % 2 == 0 else 30) * math.sin(math.pi * i / 7)) for i in range(14)])]))
    L["letter_E"] = ("letter E 60 x 100 mm, strokes 20 mm",
                     poly([ring([(0, 0), (60, 0), (60, 20), (20, 20), (20, 40), (50, 40), (50, 60), (20, 60),
                                 (20, 80), (60, 80), (60, 100), (0, 100)])]))
    L["letter_U"] = ("letter U: two 20 mm bars joined by a half ring, 80 x 100 mm",
                     poly([ring([(0, 100), (0, 40)] + [(40 - 40 * math.cos(math.pi * k / 32), 40 - 40 * math.sin(math.pi * k / 32)) for k in range(33)] +
                                [(80, 100), (60, 100), (60, 40)] +
                                [(40 + 20 * math.cos(math.pi * k / 32), 40 - 20 * math.sin(math.pi * k / 32)) for k in range(33)] +
                                [(20, 100)])]))
    L["bean"] = ("smooth bean r(t) = 50 + 15 cos 2t - 10 sin 3t, 360 vertices",
                 poly([ring(polar(0, 0, lambda t: 50 + 15 * math.cos(2 * t) - 10 * math.sin(3 * t), 360))]))
    rng = random.Random(7)
    coef = [(rng.uniform(-4, 4), rng.uniform(-4, 4)) for _ in range(6)]
    L["blob"] = ("smooth random blob, radius 60 mm +/- a 6-term Fourier series, 500 vertices",
                 poly([ring(polar(0, 0, lambda t: 60 + sum(a * math.cos((k + 2) * t) + b * math.sin((k + 2) * t)
                                                          for k, (a, b) in enumerate(coef)), 500))]))
    L["three_discs"] = ("three disjoint discs, radii 30, 20 and 10 mm (128 vertices each)",
                        multi([[ring(circle(0, 0, 30, 128))], [ring(circle(80, 0, 20, 128))],
                               [ring(circle(130, 0, 10, 128))]]))
    yc = math.sqrt(50 ** 2 - 32.5 ** 2)  # the circles meet at (32.5, +-yc)
    t_out, t_in = math.degrees(math.atan2(yc, 32.5)), math.degrees(math.atan2(yc, 12.5))
    L["crescent"] = ("crescent: disc r 50 minus the disc r 40 centred 20 mm to its right, 240 vertices",
                     poly([ring([(50 * math.cos(math.radians(t_out + (360 - 2 * t_out) * k / 160)),
                                  50 * math.sin(math.radians(t_out + (360 - 2 * t_out) * k / 160))) for k in range(161)] +
                                [(20 + 40 * math.cos(math.radians(360 - t_in - (360 - 2 * t_in) * k / 80)),
                                  40 * math.sin(math.radians(360 - t_in - (360 - 2 * t_in) * k / 80))) for k in range(1, 80)])]))
    L["naca0012"] = ("NACA 0012 aerofoil, chord 150 mm, 300 vertices",
                     poly([ring(naca(150, 150))]))
    L["zigzag"] = ("zig-zag bar, 5 mm thick, four 60 mm legs at +-45 degrees (a slender layer)",
                   poly([ring(zigzag(4, 60.0, 5.0))]))
    L["sliver"] = ("near-collinear sliver triangle 100 mm long, 0.01 mm high",
                   poly([ring([(0, 0), (100, 0), (50, 0.01)])]))
    L["long_thin_rect"] = ("rectangle 1e7 x 1e-3 mm", poly([ring([(0, 0), (1e7, 0), (1e7, 1e-3), (0, 1e-3)])]))
    L["right_triangle"] = ("right isosceles triangle, legs 75 mm: the section of CGAL's tetrahedron.off whose faces "
                           "once had negative areas (a far circumcentre put on the wrong side; issue 19)",
                           poly([ring([(0, 0), (75, 0), (0, 75)])]))
    return L


def zigzag(legs, length, width):
    """A polyline of `legs` straight legs alternating up and down at 45
    degrees, thickened to `width` (miter joints): a slender, non-convex bar."""
    d = length / math.sqrt(2)
    spine = [(k * d, (k % 2) * d) for k in range(legs + 1)]
    h = width / 2
    def offset(side):
        out = []
        for i, p in enumerate(spine):
            a = spine[i - 1] if i > 0 else None
            b = spine[i + 1] if i + 1 < len(spine) else None
            normals = []
            for q0, q1 in ((a, p), (p, b)):
                if q0 is None or q1 is None:
                    continue
                dx, dy = q1[0] - q0[0], q1[1] - q0[1]
                L = math.hypot(dx, dy)
                normals.append((-dy / L * side, dx / L * side))
            nx = sum(n[0] for n in normals) / len(normals)
            ny = sum(n[1] for n in normals) / len(normals)
            k = h / (nx * normals[0][0] + ny * normals[0][1])
            out.append((p[0] + nx * k, p[1] + ny * k))
        return out
    return offset(1) + offset(-1)[::-1]


def naca(chord, n):
    up, lo = [], []
    for i in range(n + 1):
        x = (1 - math.cos(math.pi * i / n)) / 2
        t = 0.12 * (0.2969 * math.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2 + 0.2843 * x ** 3 - 0.1036 * x ** 4)
        up.append((chord * x, chord * t))
        lo.append((chord * x, -chord * t))
    pts = up[::-1] + lo[1:-1]
    out = []
    for p in pts:
        if not out or math.hypot(p[0] - out[-1][0], p[1] - out[-1][1]) > 1e-9:
            out.append(p)
    return out


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, (source, geom) in sorted(layers().items()):
        doc = {"name": name, "source": "synthetic: " + source, "units": "mm", "geometry": geom}
        with open(os.path.join(OUT, name + ".json"), "w") as f:
            json.dump(doc, f, separators=(",", ":"))
            f.write("\n")
    print("wrote %d layers to %s" % (len(layers()), OUT), file=sys.stderr)


if __name__ == "__main__":
    main()
