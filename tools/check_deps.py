#!/usr/bin/python3
"""No file circles: from the objects' symbols (nm), which source file
takes a function or variable from which, and every cycle in that graph.

  check_deps.py OBJ...
      prints the cycles (each as its files, and for each edge one symbol
      that makes it) and exits 1, or prints "check-deps: N objects, no
      circle" and exits 0.  The objects of one program or library are
      given together; a symbol defined in no object given (libc, CGAL,
      jansson) is no edge."""
import os, subprocess, sys


def symbols(obj):
    """(defined, undefined) global symbols of an object."""
    out = subprocess.run(["nm", "-P", "--no-sort", obj], capture_output=True, text=True, check=True).stdout
    defined, used = set(), set()
    for line in out.splitlines():
        w = line.split()
        if len(w) < 2:
            continue
        name, kind = w[0], w[1]
        if kind == "U":
            used.add(name)
        elif kind in "TDBRVWCG":
            defined.add(name)
    return defined, used


def cycles(edges, nodes):
    """Strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def main(objs):
    name = {o: os.path.splitext(os.path.relpath(o))[0].split("build/rel/")[-1].split("build/san/")[-1] for o in objs}
    where, uses = {}, {}
    for o in objs:
        d, u = symbols(o)
        uses[o] = u
        for s in d:
            where.setdefault(s, o)
    edges, why = {}, {}
    for o in objs:
        for s in sorted(uses[o]):
            t = where.get(s)
            if t and t != o:
                edges.setdefault(name[o], set()).add(name[t])
                why.setdefault((name[o], name[t]), s)
    found = cycles(edges, set(name.values()))
    for comp in found:
        print("check-deps: a circle of files: " + " <-> ".join(comp))
        for a in comp:
            for b in comp:
                if (a, b) in why:
                    print("  %s takes %s from %s" % (a, why[(a, b)], b))
    if not found:
        print("check-deps: %d objects, no circle" % len(objs))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
