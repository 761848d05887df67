#!/usr/bin/env python3
"""tools/layout/check_layout.py finds planted violations of the dependency rules.

Includes: a copy of the repository's sources with one forbidden include planted
per case must fail, the unchanged copy must pass. Targets: a minimal CMake file
API reply whose one dependency breaks a rule must fail, the allowed one pass.
Usage: test_check_layout.py SOURCE_ROOT
"""

import json
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(sys.argv.pop(1)).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parents[2]
CHECKER = ROOT / "tools" / "layout" / "check_layout.py"


def run_checker(*args):
    return subprocess.run([sys.executable, str(CHECKER), *map(str, args)], capture_output=True, text=True)


def copy_sources(into: Path) -> Path:
    tree = into / "tree"
    ignore = shutil.ignore_patterns(".git", "build", "build-*", "out", "*.pcap", "*.bin")
    for room in ("common", "edge_agent", "fusion_server", "sim", "tools", "idl"):
        shutil.copytree(ROOT / room, tree / room, ignore=ignore)
    return tree


class Includes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.tree = copy_sources(Path(cls.tmp.name))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def plant(self, relative: str, include: str):
        path = self.tree / relative
        original = path.read_text()
        self.addCleanup(path.write_text, original)
        path.write_text(f"#include {include}\n" + original)

    def assert_violation(self, relative: str, include: str, rooms: str):
        self.plant(relative, include)
        result = run_checker("--source", self.tree)
        self.assertEqual(result.returncode, 1, result.stdout)
        self.assertIn(f"{relative}:1:", result.stdout)
        self.assertIn(rooms, result.stdout)

    def test_the_tree_as_it_is_passes(self):
        result = run_checker("--source", self.tree)
        self.assertEqual(result.returncode, 0, result.stdout)

    def test_the_server_including_the_simulator_fails(self):
        self.assert_violation("fusion_server/app/cmd_run.cpp", '"cooptraj/sim/scenario.hpp"', "of sim")

    def test_a_fusion_library_including_an_edge_library_fails(self):
        self.assert_violation("fusion_server/lib/tracking/src/tracker.cpp", "<cooptraj/detection/detector.hpp>",
                              "of edge lib")

    def test_common_including_the_map_library_fails(self):
        self.assert_violation("common/core/src/geometry.cpp", '"cooptraj/worldmodel/world_model.hpp"', "of map")

    def test_an_agent_including_a_tool_by_its_folder_fails(self):
        self.assert_violation("edge_agent/app/cmd_run.cpp", '"cmd_batch.hpp"', "of tools")

    def test_tools_may_include_anything(self):
        self.plant("tools/app/main.cpp", '"sensor_agent.hpp"')
        result = run_checker("--source", self.tree)
        self.assertEqual(result.returncode, 0, result.stdout)


def write_reply(build: Path, targets):
    """A CMake file API reply (codemodel-v2) with `targets`: (name, folder, dependency names)."""
    reply = build / ".cmake" / "api" / "v1" / "reply"
    reply.mkdir(parents=True)
    entries = []
    for name, folder, _ in targets:
        data = {"id": name + "::@1", "name": name, "paths": {"source": folder, "build": folder},
                "sources": [{"path": folder + "/a.cpp"}]}
        deps = [d for n, _, ds in targets if n == name for d in ds]
        if deps:
            data["dependencies"] = [{"id": d + "::@1"} for d in deps]
        (reply / f"target-{name}.json").write_text(json.dumps(data))
        entries.append({"id": data["id"], "name": name, "jsonFile": f"target-{name}.json"})
    (reply / "codemodel-v2.json").write_text(json.dumps({"configurations": [{"name": "", "targets": entries}]}))
    (reply / "index-1.json").write_text(json.dumps({"objects": [{"kind": "codemodel", "jsonFile": "codemodel-v2.json"}]}))


class Targets(unittest.TestCase):
    def check(self, targets):
        with tempfile.TemporaryDirectory() as tmp:
            source = Path(tmp) / "src"
            source.mkdir()
            write_reply(Path(tmp) / "build", targets)
            return run_checker("--source", source, "--build", Path(tmp) / "build")

    def test_allowed_dependencies_pass(self):
        result = self.check([("fusion_server", "fusion_server/app", ["cooptraj_engine"]),
                             ("cooptraj_engine", "fusion_server/lib/engine", ["cooptraj_worldmodel"]),
                             ("cooptraj_worldmodel", "common/worldmodel", [])])
        self.assertEqual(result.returncode, 0, result.stdout)

    def test_the_daemon_linking_the_edge_runtime_fails(self):
        result = self.check([("fusion_server", "fusion_server/app", ["cooptraj_edge_agent_runtime"]),
                             ("cooptraj_edge_agent_runtime", "edge_agent/app", [])])
        self.assertEqual(result.returncode, 1, result.stdout)
        self.assertIn("target fusion_server (fusion_server/app, fusion app) depends on cooptraj_edge_agent_runtime",
                      result.stdout)

    def test_the_simulator_linking_metrics_fails(self):
        result = self.check([("cooptraj_sim", "sim", ["cooptraj_metrics"]), ("cooptraj_metrics", "tools/metrics", [])])
        self.assertEqual(result.returncode, 1, result.stdout)

    def test_a_build_tree_without_a_reply_fails(self):
        with tempfile.TemporaryDirectory() as tmp:
            result = run_checker("--source", tmp, "--build", tmp)
        self.assertEqual(result.returncode, 1)
        self.assertIn("no CMake file API reply", result.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
