"""Closed test meshes made in set-up (no large file in the tree): a torus
as a binary STL of 2*n*m triangles (50 bytes each, plus 84)."""
import math, struct


def torus_stl(n, m, big=40.0, small=10.0):
    """n segments around the ring, m around the tube; z spans [-small, small]."""
    def p(i, j):
        u, v = 2 * math.pi * (i % n) / n, 2 * math.pi * (j % m) / m
        r = big + small * math.cos(v)
        return (r * math.cos(u), r * math.sin(u), small * math.sin(v))
    tri = struct.Struct("<12fH")
    out = [b"medialpart test torus".ljust(80, b" "), struct.pack("<I", 2 * n * m)]
    for i in range(n):
        for j in range(m):
            a, b, c, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            out.append(tri.pack(0, 0, 0, *a, *b, *c, 0))
            out.append(tri.pack(0, 0, 0, *a, *c, *d, 0))
    return b"".join(out)


if __name__ == "__main__":
    import sys
    n, m = int(sys.argv[1]), int(sys.argv[2])
    sys.stdout.buffer.write(torus_stl(n, m))
