#!/usr/bin/env python3
"""The dependency rules of the source tree (docs/ARCHITECTURE.md), checked.

Every source file and every CMake target belongs to a room, named by where it
lives; a room may use only the rooms its rule allows:

  common          common (and the generated IDL types, idl/, which every room that
                  may use common reaches through common/dds)
  map             common/worldmodel: the map library (Lanelet2 I/O, world model)
  edge lib        edge_agent/lib: common
  edge app        edge_agent/app: edge lib, common
  fusion lib      fusion_server/lib: map, common
  fusion app      fusion_server/app: fusion lib, map, common
  sim             sim/: map, edge lib (the sensor formats it encodes), common
  tools, tests, bench: anything

Two checks, each a list of violations:
  * includes: `#include "cooptraj/<module>/..."` resolves to the room that
    holds `include/cooptraj/<module>/`; any other quoted include to the rooms
    that hold a file of that path (an include directory of another room);
  * targets: every dependency of a CMake target, from the build tree's CMake
    file API reply (codemodel-v2: direct and, through static libraries,
    transitive ones), by the folder of each target's sources.

Usage: check_layout.py --source ROOT [--build BUILD_DIR]   (exit 1 on a violation)
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

# Most specific prefix first.
ROOMS = [
    ("common/worldmodel", "map"),
    ("common", "common"),
    ("idl", "idl"),
    ("edge_agent/lib", "edge lib"),
    ("edge_agent", "edge app"),
    ("fusion_server/lib", "fusion lib"),
    ("fusion_server", "fusion app"),
    ("sim", "sim"),
    ("tools", "tools"),
    ("tests", "tests"),
    ("bench", "bench"),
]

ANY = None  # the room may use every room
# A room that may use common may use idl too: the generated types are linked
# privately by common/dds, and CMake reports a static library's dependencies
# as dependencies of everything that links it.
ALLOWED: dict[str, set[str] | None] = {
    "common": {"common", "idl"},
    "idl": {"idl"},
    "map": {"map", "common", "idl"},
    "edge lib": {"edge lib", "common", "idl"},
    "edge app": {"edge app", "edge lib", "common", "idl"},
    "fusion lib": {"fusion lib", "map", "common", "idl"},
    "fusion app": {"fusion app", "fusion lib", "map", "common", "idl"},
    "sim": {"sim", "map", "edge lib", "common", "idl"},
    "tools": ANY,
    "tests": ANY,
    "bench": ANY,
}

SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".cc", ".c"}
SKIP_DIRS = {".git", "build", "out", ".cache"}
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.MULTILINE)


def room_of(relative: str) -> str | None:
    """The room of a path relative to the source root; None outside every room."""
    for prefix, room in ROOMS:
        if relative == prefix or relative.startswith(prefix + "/"):
            return room
    return None


def allows(user: str, used: str) -> bool:
    allowed = ALLOWED[user]
    return allowed is ANY or used in allowed


def source_files(root: Path) -> list[Path]:
    files = []
    for path in root.rglob("*"):
        parts = path.relative_to(root).parts
        if any(p in SKIP_DIRS or p.startswith("build-") for p in parts):
            continue
        if path.suffix in SOURCE_SUFFIXES and path.is_file():
            files.append(path)
    return sorted(files)


def module_rooms(root: Path, files: list[Path]) -> dict[str, set[str]]:
    """`cooptraj/<module>` -> the rooms holding `include/cooptraj/<module>/`."""
    modules: dict[str, set[str]] = {}
    for f in files:
        parts = f.relative_to(root).parts
        for i in range(len(parts) - 2):
            if parts[i] == "include" and parts[i + 1] == "cooptraj":
                room = room_of("/".join(parts[:i]))
                if room:
                    modules.setdefault(parts[i + 2], set()).add(room)
                break
    return modules


def check_includes(root: Path) -> list[str]:
    files = source_files(root)
    modules = module_rooms(root, files)
    by_suffix: dict[str, set[str]] = {}
    for f in files:
        rel = f.relative_to(root).as_posix()
        room = room_of(rel)
        if room:
            by_suffix.setdefault(f.name, set()).add(rel)
    violations = []
    for f in files:
        rel = f.relative_to(root).as_posix()
        user = room_of(rel)
        if user is None or ALLOWED[user] is ANY:
            continue
        text = f.read_text(encoding="utf-8", errors="replace")
        for match in INCLUDE_RE.finditer(text):
            included = match.group(1)
            line = text.count("\n", 0, match.start()) + 1
            used = resolve_include(root, f, included, modules, by_suffix)
            bad = sorted(r for r in used if not allows(user, r))
            if used and len(bad) == len(used):
                violations.append(f"{rel}:{line}: {user} includes \"{included}\" of {' / '.join(bad)}")
    return violations


def resolve_include(root: Path, including: Path, included: str, modules: dict[str, set[str]],
                    by_suffix: dict[str, set[str]]) -> set[str]:
    """The rooms an include can resolve to; empty for system and generated headers."""
    parts = included.split("/")
    if len(parts) >= 2 and parts[0] == "cooptraj":
        return set(modules.get(parts[1], set()))
    beside = (including.parent / included).resolve()
    if beside.is_file():
        try:
            room = room_of(beside.relative_to(root.resolve()).as_posix())
        except ValueError:
            return set()
        return {room} if room else set()
    candidates = {c for c in by_suffix.get(parts[-1], set()) if c.endswith("/" + included)}
    return {r for r in (room_of(c) for c in candidates) if r}


def check_targets(root: Path, build: Path) -> list[str]:
    reply = build / ".cmake" / "api" / "v1" / "reply"
    indexes = sorted(reply.glob("index-*.json")) if reply.is_dir() else []
    if not indexes:
        return [f"{reply}: no CMake file API reply: run `cmake {build}` once more (CMake answers the codemodel "
                "query that exists when it starts; ./run writes it before the first configure)"]
    index = json.loads(indexes[-1].read_text())
    codemodel = next((o for o in index.get("objects", []) if o.get("kind") == "codemodel"), None)
    if codemodel is None:
        return [f"{indexes[-1]}: no codemodel in the CMake file API reply"]
    model = json.loads((reply / codemodel["jsonFile"]).read_text())
    configuration = model["configurations"][0]
    targets = {}
    for entry in configuration["targets"]:
        data = json.loads((reply / entry["jsonFile"]).read_text())
        source = Path(data["paths"]["source"]).as_posix()
        # A target's room is that of its sources when they share one (edge_agent/CMakeLists.txt
        # defines library targets over lib/src beside the program over app/), else its folder's.
        source_rooms = {room_of(Path(s["path"]).as_posix()) for s in data.get("sources", [])
                        if not Path(s["path"]).is_absolute()}
        if len(source_rooms) == 1 and None not in source_rooms:
            source = next(Path(s["path"]).parent.as_posix() for s in data["sources"]
                          if not Path(s["path"]).is_absolute())
        targets[data["id"]] = (data["name"], source, [d["id"] for d in data.get("dependencies", [])])
    violations = []
    for name, source, dependencies in sorted(targets.values()):
        user = room_of(source)
        if user is None or ALLOWED[user] is ANY:
            continue
        for dep in dependencies:
            if dep not in targets:
                continue
            dep_name, dep_source, _ = targets[dep]
            used = room_of(dep_source)
            if used and not allows(user, used):
                violations.append(f"target {name} ({source}, {user}) depends on {dep_name} ({dep_source}, {used})")
    return violations


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", type=Path, required=True, help="the repository root")
    parser.add_argument("--build", type=Path, help="a configured build tree (checks its CMake targets too)")
    args = parser.parse_args()
    violations = check_includes(args.source)
    if args.build:
        violations += check_targets(args.source, args.build)
    for v in violations:
        print(f"layout violation: {v}")
    checked = "includes and targets" if args.build else "includes"
    print(f"check_layout: {len(violations)} violation(s) of the dependency rules ({checked}) in {args.source.resolve()}")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
