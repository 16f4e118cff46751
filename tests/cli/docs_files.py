"""The reference documentation names only what the repository holds.

1. docs/DESIGN.md's table "Files of lib/" names every file of lib/ (each
   header and source, lib/CMakeLists.txt), and nothing that is not there.
2. No reference document (README.md, docs/*.md) names a file or directory of
   the repository that does not exist: every path under app/, lib/, tests/,
   jobs/, scripts/, petsc-options/, docs/, cmake/ or .ci/ (brace lists
   expanded, globs matched, placeholders such as <case> skipped, a module
   named without its extension accepted), and every
   bare NAME.md (found at the top or in docs/). The notebook (docs/notebook/)
   is history: files it names may since have gone.
"""
import glob
import itertools
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tests"))
import rftest  # noqa: E402

F = rftest.Failures()


def expand(p):
    """a/b.{hpp,cpp} -> [a/b.hpp, a/b.cpp]."""
    m = re.search(r"\{([^}]*)\}", p)
    if not m:
        return [p]
    return list(itertools.chain.from_iterable(expand(p[:m.start()] + alt + p[m.end():])
                                              for alt in m.group(1).split(",")))


def exists(p):
    if any(c in p for c in "*?["):
        return bool(glob.glob(os.path.join(ROOT, p)))
    full = os.path.join(ROOT, p)
    # a module named without its extension: lib/coupling/constraint
    return os.path.exists(full) or os.path.exists(full + ".hpp") or os.path.exists(full + ".cpp")


# 1. DESIGN.md's files of lib/
design = open(os.path.join(ROOT, "docs", "DESIGN.md")).read()
sec = design.split("## Files of lib/", 1)
F.check(len(sec) == 2, "docs/DESIGN.md has a section 'Files of lib/'")
listed = set()
if len(sec) == 2:
    body = sec[1].split("\n## ", 1)[0]
    for p in re.findall(r"^\| `(lib/[^`]+)`", body, re.M):
        listed.update(expand(p))
actual = {os.path.relpath(f, ROOT) for f in glob.glob(os.path.join(ROOT, "lib", "**", "*"), recursive=True)
          if os.path.isfile(f)}
F.check(len(actual) > 40, "%d files in lib/" % len(actual))
missing = sorted(actual - listed)
extra = sorted(listed - actual)
F.check(not missing, "every file of lib/ is in DESIGN.md's table (missing: %s)" % (missing or "none"))
F.check(not extra, "DESIGN.md's table names only files of lib/ (not there: %s)" % (extra or "none"))

# 2. the reference documents' paths
docs = [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
PATH = re.compile(r"(?<![\w./-])((?:app|lib|tests|jobs|scripts|petsc-options|docs|cmake|\.ci)/[A-Za-z0-9_./{},*+-]*)")
MD = re.compile(r"(?<![\w/.-])([A-Z][A-Z_]+\.md)\b")
bad = []
n = 0
for d in docs:
    text = open(d).read()
    for m in PATH.finditer(text):
        p = m.group(1).rstrip(".,;:)")
        after = text[m.end():m.end() + 1]
        if after == "<" or p.endswith("/") and after == "<":
            continue  # a placeholder: petsc-options/<case>.opts
        if "<" in p or p.endswith("_"):
            continue
        for q in expand(p):
            n += 1
            if not exists(q.rstrip("/")):
                bad.append("%s: %s" % (os.path.relpath(d, ROOT), q))
    for m in MD.finditer(text):
        n += 1
        name = m.group(1)
        if not (exists(name) or exists("docs/" + name)):
            bad.append("%s: %s" % (os.path.relpath(d, ROOT), name))
F.check(n > 100, "%d references checked in %d documents" % (n, len(docs)))
F.check(not bad, "every file the reference documents name exists (%d do not: %s)" % (len(bad), bad[:12]))
F.exit()
