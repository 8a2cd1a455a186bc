#!/usr/bin/env python3
"""Rewrites every absolute symbolic link under ROOT/usr and ROOT/lib* as a
relative one that resolves inside ROOT (following links, /etc/alternatives's
included, within ROOT), so a cross linker given ROOT as its sysroot reads the
root's files, not the host's.   usage: relative-links.py ROOT"""
import os
import sys

root = os.path.realpath(sys.argv[1])


def resolve(path, depth=0):
    """The file `path` (absolute, as seen inside the root) names, as a host path under root."""
    parts = [p for p in path.split("/") if p]
    current = root
    for i, part in enumerate(parts):
        candidate = os.path.join(current, part)
        if os.path.islink(candidate) and depth < 40:
            target = os.readlink(candidate)
            inside = target if target.startswith("/") else os.path.join(current[len(root):] or "/", target)
            current = resolve(os.path.normpath(inside), depth + 1)
        else:
            current = candidate
    return current


count = 0
for top in ("usr", "lib", "lib64"):
    base = os.path.join(root, top)
    if os.path.islink(base) or not os.path.isdir(base):
        continue
    for dirpath, dirnames, filenames in os.walk(base):
        for name in dirnames + filenames:
            link = os.path.join(dirpath, name)
            if not os.path.islink(link) or not os.readlink(link).startswith("/"):
                continue
            target = resolve(os.readlink(link))
            os.unlink(link)
            os.symlink(os.path.relpath(target, dirpath), link)
            count += 1
print(f"relative-links: {count} absolute links made relative under {root}")
