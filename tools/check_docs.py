#!/usr/bin/python3
"""Checks that the repository's documentation stands on its own.

  (a) every relative Markdown link [..](path) and image ![..](path) in the repository's
      Markdown files (README.md, docs/**/*.md, ...) resolves to an existing file or folder,
      relative to the file that holds it (#anchor and ?query stripped; http(s), mailto and
      pure #anchor links are not checked);
  (b) every repository path cited in a comment, a doc, a case or a tool, of the forms
      docs/….md, include/bridgelb/….hpp, src/….cpp, cases/….toml and tools/…, exists
      (taken from the repository root; tokens holding '*', '<', '{' or '$' are patterns or
      placeholders and are skipped);
  (c) no file cites the design notes or the reference-data sheet that lived outside the
      repository (DESIGN.md, REFERENCE.md, shared/reference/…): what they held is in
      docs/design.md and docs/references.md.

Prints each failure as `file:line: what is wrong` and exits 1 on any failure (0 if none).
Standard library only; run as `/usr/bin/python3 tools/check_docs.py [REPO_ROOT]`
(ctest: docs.standalone, label docs).
"""
import os
import re
import sys
from urllib.parse import unquote

# Text files searched by (b) and (c); Markdown files are also searched by (a).
TEXT_SUFFIXES = (".md", ".hpp", ".h", ".cpp", ".toml", ".py", ".cmake", ".txt", ".sh", ".in")
# Top-level folders that hold build or run output, never sources.
SKIP_TOP = ("build", "out", "runs")

LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REF_LINK = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")
# A token: a run of characters that may belong to a path, split at spaces, quotes, brackets.
TOKEN = re.compile(r"[^\s`'\"()\[\],;|]+")
CITED = re.compile(
    r"(?<![\w./-])("
    r"docs/[\w./+-]+\.md"
    r"|include/bridgelb/[\w./+-]+\.hpp"
    r"|src/[\w./+-]+\.cpp"
    r"|cases/[\w./+-]+\.toml"
    r"|tools/[\w./+-]*[\w+-]"
    r")(?![\w-])")
# Names of the out-of-repository files (case-sensitive whole words, with or without .md).
OUTSIDE = re.compile(r"\b(?:DESIGN|REFERENCE)\b|shared/reference/|/work/shared\b")
SELF = os.path.join("tools", "check_docs.py")


def text_files(root):
    for d, dirs, files in os.walk(root):
        rel = os.path.relpath(d, root)
        if rel == ".":
            # build/run output and hidden folders (editor, venv) other than .ci are not sources
            dirs[:] = [x for x in dirs if not x.startswith(SKIP_TOP) and x != "__pycache__"
                       and (not x.startswith(".") or x == ".ci")]
        else:
            dirs[:] = [x for x in dirs if x not in (".git", "__pycache__")]
        for f in sorted(files):
            path = os.path.join(d, f)
            if f.endswith(TEXT_SUFFIXES) or is_script(path):
                yield os.path.normpath(os.path.relpath(path, root))
        dirs.sort()


def is_script(path):
    """An extensionless executable text file with a #! line (tools/sweep, .ci/run)."""
    if "." in os.path.basename(path) or not os.access(path, os.X_OK):
        return False
    try:
        with open(path, "rb") as f:
            return f.read(2) == b"#!"
    except OSError:
        return False


def read_lines(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        return f.read().splitlines()


def check_links(root, rel, lines, fail):
    """(a) relative Markdown links, outside fenced code blocks."""
    base = os.path.dirname(os.path.join(root, rel))
    fenced = False
    for no, line in enumerate(lines, 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        # inline code spans hold examples, not links
        body = re.sub(r"`[^`]*`", "", line)
        targets = [m.group(1) for m in LINK.finditer(body)]
        m = REF_LINK.match(body)
        if m:
            targets.append(m.group(1))
        for t in targets:
            if not t:
                fail(rel, no, "empty link target")
                continue
            if re.match(r"(?i)^(https?:|mailto:|ftp:)", t) or t.startswith("#"):
                continue
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", t):
                fail(rel, no, f"link '{t}' has a scheme the checker does not accept")
                continue
            path = unquote(t.split("#", 1)[0].split("?", 1)[0])
            if os.path.isabs(path):
                fail(rel, no, f"link '{t}' is an absolute path (use a path relative to {rel})")
                continue
            target = os.path.normpath(os.path.join(base, path))
            if os.path.relpath(target, root).split(os.sep)[0] == "..":
                fail(rel, no, f"link '{t}' points outside the repository")
            elif not os.path.exists(target):
                fail(rel, no, f"broken link '{t}': {os.path.relpath(target, root)} does not exist")


def check_cited_paths(root, rel, lines, fail):
    """(b) repository paths cited in text."""
    for no, line in enumerate(lines, 1):
        for tok in TOKEN.findall(line):
            if any(c in tok for c in "*<>{}$") or "://" in tok:
                continue
            for m in CITED.finditer(tok):
                p = m.group(1).rstrip(".:")
                if p.endswith("/"):
                    p = p.rstrip("/")
                if not os.path.exists(os.path.join(root, p)):
                    fail(rel, no, f"cites {p}, which does not exist")


def check_outside(rel, lines, fail):
    """(c) citations of the design notes / reference sheet that lived outside the repository."""
    if rel == SELF:
        return
    for no, line in enumerate(lines, 1):
        for m in OUTSIDE.finditer(line):
            fail(rel, no, f"cites '{m.group(0)}', a file outside the repository "
                          "(cite docs/design.md or docs/references.md instead)")


def main(argv):
    root = os.path.abspath(argv[1] if len(argv) > 1 else
                           os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    failures = []

    def fail(rel, no, what):
        failures.append((rel, no, what))

    files = list(text_files(root))
    for rel in files:
        lines = read_lines(root, rel)
        if rel.endswith(".md"):
            check_links(root, rel, lines, fail)
        check_cited_paths(root, rel, lines, fail)
        check_outside(rel, lines, fail)
    # files in walk order, each file's failures by line
    order = {rel: k for k, rel in enumerate(files)}
    for rel, no, what in sorted(failures, key=lambda f: (order.get(f[0], -1), f[1])):
        print(f"{rel}:{no}: {what}")
    md = sum(1 for f in files if f.endswith(".md"))
    print(f"check_docs: {len(files)} files ({md} Markdown), {len(failures)} failure(s)",
          file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
