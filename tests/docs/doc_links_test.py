#!/usr/bin/env python3
"""Checks every relative link and every file path that README.md and docs/*.md name.

Usage: doc_links_test.py REPO_ROOT

A relative link [text](target) must lead to a file or folder, from the page that holds it.
A path in backticks that names a tracked-looking file or folder of the repository (it starts
with one of the repository's top-level folders, or is a top-level file) must exist, read
from the repository's root. Paths under build outputs (build/, run/, ...) and paths with
placeholders (<NAME>, *, {..}, $VAR, ...) are not checked. Exits 1 listing every broken one.
"""
import os
import re
import sys

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
CODE = re.compile(r"`([^`\n]+)`")
SKIP_PREFIXES = ("build", "run/", "/", "~", "http:", "https:", "mailto:")
PLACEHOLDER = re.compile(r"[<>*{}$|\[\]]|\.\.\.")


def pages(root):
    yield os.path.join(root, "README.md")
    docs = os.path.join(root, "docs")
    for dirpath, _, files in os.walk(docs):
        for f in sorted(files):
            if f.endswith(".md"):
                yield os.path.join(dirpath, f)


def top_level(root):
    return {n for n in os.listdir(root) if not n.startswith(".")}


def candidate_paths(span, tops):
    """The tokens of a code span that look like repository paths."""
    for token in span.split():
        token = token.strip("'\",;:()")
        token = re.sub(r":\d+(-\d+)?$", "", token)  # file.cc:12 or file.cc:12-30
        if not token or token.startswith(SKIP_PREFIXES) or PLACEHOLDER.search(token):
            continue
        if "=" in token or token.startswith("-"):
            continue
        first = token.split("/")[0]
        if first not in tops:
            continue
        if "/" not in token and "." not in token:
            continue  # A bare word that happens to name a folder ("models", "server").
        yield token


def main():
    root = os.path.abspath(sys.argv[1])
    tops = top_level(root)
    broken = []
    checked = 0
    for page in pages(root):
        text = open(page, encoding="utf-8").read()
        here = os.path.dirname(page)
        rel = os.path.relpath(page, root)
        for n, line in enumerate(text.split("\n"), 1):
            for target in LINK.findall(line):
                if target.startswith(("http:", "https:", "mailto:", "#")):
                    continue
                path = target.split("#")[0]
                checked += 1
                if not os.path.exists(os.path.normpath(os.path.join(here, path))):
                    broken.append(f"{rel}:{n}: link to {target}: no such file")
            for span in CODE.findall(line):
                for token in candidate_paths(span, tops):
                    checked += 1
                    if not os.path.exists(os.path.join(root, token)):
                        broken.append(f"{rel}:{n}: path {token}: no such file")
    for b in broken:
        print(b)
    print(f"doc links: {checked} links and paths checked, {len(broken)} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
