#!/usr/bin/env python3
"""The folders are the layers (docs/design.md, "Layers"): every #include "..." points down or
sideways, never up. Fails naming each include that points up.

  helpers      include/breakout/, src/        include only helpers
  physics      physics/<name>/                include helpers and physics, never app/
  application  app/                           includes anything below it
(tests/, bench/ sit beside them and may include any layer.)

Sideways inside physics/ is allowed where docs/design.md says why (coupling/ sits above fdem/ and
darcy/; fdem/loads.hpp reads elasticity/'s boundary-value problem).
"""
import os
import re
import sys

LAYER_OF_FOLDER = {"include/breakout": "helpers", "src": "helpers", "physics": "physics", "app": "application"}
RANK = {"helpers": 0, "physics": 1, "application": 2}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of_path(path):
    for folder, layer in LAYER_OF_FOLDER.items():
        if path == folder or path.startswith(folder + "/"):
            return layer
    return None


def layer_of_include(name):
    if name.startswith("breakout/"):
        return "helpers"
    top = name.split("/", 1)[0]
    return {"physics": "physics", "app": "application", "src": "helpers"}.get(top)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    bad, checked = [], 0
    for folder in LAYER_OF_FOLDER:
        for dirpath, _, names in os.walk(os.path.join(root, folder)):
            for n in names:
                if not n.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.relpath(os.path.join(dirpath, n), root)
                here = layer_of_path(path)
                with open(os.path.join(root, path), errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        checked += 1
                        there = layer_of_include(m.group(1))
                        if there is None:
                            bad.append(f"{path}:{lineno}: #include \"{m.group(1)}\" names no layer "
                                       "(use breakout/, physics/ or app/ paths)")
                        elif RANK[there] > RANK[here]:
                            bad.append(f"{path}:{lineno}: the {here} layer includes \"{m.group(1)}\" "
                                       f"of the {there} layer above it")
    for b in bad:
        print(b)
    if checked == 0:
        sys.exit(f"check_layers.py: no #include found under {root}: wrong folder?")
    if bad:
        sys.exit(f"{len(bad)} include(s) break the layering")
    print(f"{checked} includes checked: every one points down or sideways")


if __name__ == "__main__":
    main()
