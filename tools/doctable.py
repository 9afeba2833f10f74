#!/usr/bin/python3
"""The documentation's measured tables, kept as the targets print them.

A measured table in docs/ is marked on the line before it:
    <!-- table: make TARGET (measured DATE) -->
followed by the table (consecutive lines starting with '|').

  doctable.py DOC... -- CMD ARGS...
      runs CMD (its output streamed as it comes), and when it succeeds
      replaces every marked table of the DOCs whose header row CMD printed
      with CMD's table of that header, and the marker's date; exits with
      CMD's status.  The measuring targets (make bench, attack, loadtest,
      scaletest, sweep) run their programs through it.
  doctable.py --check MAKEFILE DOC...
      every marked table: its target's recipe runs doctable.py on its
      DOC, and its header row is printed, verbatim, by a program under
      tests/ (so no table is written by hand, and none outlives the code
      that measures it).  Prints "doctable: N tables checked" or the
      faults, exit 1.
"""
import datetime, glob, os, re, subprocess, sys

MARK = re.compile(r"^<!-- table: make ([\w-]+)(?: \(measured [^)]*\))? -->$")


def tables(lines):
    """{header row: [rows]} of the Markdown tables in lines."""
    out, k = {}, 0
    while k < len(lines):
        if lines[k].startswith("|") and k + 1 < len(lines) and lines[k + 1].startswith("|---"):
            j = k
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            out[lines[k].rstrip()] = [l.rstrip() for l in lines[k:j]]
            k = j
        else:
            k += 1
    return out


def marked(doc):
    """[(marker line index, target, table start, table end)] of doc."""
    lines = open(doc).read().split("\n")
    found = []
    for k, line in enumerate(lines):
        m = MARK.match(line)
        if m:
            j = k + 1
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            found.append((k, m.group(1), k + 1, j))
    return lines, found


def update(docs, output):
    new = tables(output.split("\n"))
    today = datetime.date.today().isoformat()
    for doc in docs:
        lines, found = marked(doc)
        changed = 0
        for k, target, a, b in reversed(found):
            head = lines[a].rstrip() if a < b else None
            if head in new:
                lines[a:b] = new[head]
                lines[k] = "<!-- table: make %s (measured %s) -->" % (target, today)
                changed += 1
        if changed:
            open(doc, "w").write("\n".join(lines))
            print("doctable: %s: %d table(s) updated" % (doc, changed), file=sys.stderr)


def run(docs, cmd):
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    got = []
    for line in p.stdout:
        sys.stdout.write(line)
        sys.stdout.flush()
        got.append(line)
    rc = p.wait()
    if rc == 0:
        update(docs, "".join(got))
    return rc


def recipes(makefile):
    """{target: recipe text} of a Makefile (the rules' tab-indented lines)."""
    out, cur = {}, None
    for line in open(makefile):
        m = re.match(r"^([\w-]+):", line)
        if m:
            cur = m.group(1)
            out[cur] = ""
        elif line.startswith("\t") and cur:
            out[cur] += line
        elif line.strip() == "":
            cur = None
    return out


def check(makefile, docs):
    rules, faults, n = recipes(makefile), [], 0
    root = os.path.dirname(os.path.abspath(makefile))
    sources = "".join(open(f, errors="replace").read()
                      for f in glob.glob(os.path.join(root, "tests", "**", "*.[cp]*"), recursive=True)
                      if f.endswith((".c", ".py")))
    for doc in docs:
        lines, found = marked(doc)
        rel = os.path.relpath(doc, root)
        for k, target, a, b in found:
            n += 1
            where = "%s:%d" % (rel, k + 1)
            if b - a < 3 or not lines[a + 1].startswith("|---"):
                faults.append("%s: no table under the marker" % where)
                continue
            cols = lines[a].count("|")
            if any(l.count("|") != cols for l in lines[a:b]):
                faults.append("%s: rows with other column counts than the header" % where)
            recipe = rules.get(target)
            if recipe is None:
                faults.append("%s: no target '%s' in the Makefile" % (where, target))
            elif not ("doctable.py" in recipe or "$(DOCTABLE)" in recipe) or rel not in recipe:
                faults.append("%s: make %s does not update %s through tools/doctable.py" % (where, target, rel))
            if lines[a].rstrip() not in sources:
                faults.append("%s: no program under tests/ prints the header %s" % (where, lines[a][:60]))
    for f in faults:
        print("FAIL: doctable: " + f)
    print("doctable: %d tables checked, %d faults" % (n, len(faults)))
    return 1 if faults or n == 0 else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--check"]:
        sys.exit(check(args[1], args[2:]))
    if "--" not in args:
        sys.exit(__doc__)
    cut = args.index("--")
    sys.exit(run(args[:cut], args[cut + 1:]))
