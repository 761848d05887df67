#!/usr/bin/env python3
"""The deployed path, short: `deploy/demo/run-demo.sh --live` (standard library only).

cooptraj-sim --live streams 15 s of the default drive over UDP on loopback at real time; three edge agents
read their LiDAR, GNSS/INS (CAV1's INS CSV as streamed rows) and CAN (cannelloni datagrams) live with the
ports of the simulator's manifest; a fusion_server runs on its own clock (run.clock: live). The run is launched at a random
sub-second instant. Its fused and post-processed tables must match the replay of the same drive (the
simulator's recordings of what it streamed, through the batch mode) within the tolerance below, no frame
may be rejected for a future stamp, every agent must be in use, and the CAVs must report their clock
offset measured on their GNSS streams.

Usage: test_live_demo.py BUILD_DIR SOURCE_DIR
"""

import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

BUILD = SOURCE = None
# The demo's bar is 0.01 MOTA and 0.02 m on an idle machine (README, Measured); CI runs this beside
# nothing else (RUN_SERIAL) but on a loaded runner, so a little more room.
MOTA_TOLERANCE = 0.02
RMSE_TOLERANCE_M = 0.03


class LiveDemo(unittest.TestCase):
    def test_live_run_matches_the_replay_of_its_drive(self):
        out = tempfile.mkdtemp(prefix="cooptraj_live_demo_")
        try:
            time.sleep(random.random())  # any sub-second launch instant
            cmd = [os.path.join(SOURCE, "deploy/demo/run-demo.sh"), BUILD, "--live", "--duration", "15",
                   "--out", out, "--viz-port", "0", "--domain", str(70 + os.getpid() % 100)]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=280)
            self.assertEqual(r.returncode, 0, r.stdout[-3000:] + r.stderr[-3000:])
            print(r.stdout[-1800:])
            with open(os.path.join(out, "eval", "live_vs_replay.json")) as f:
                c = json.load(f)
            for stage in ("fused", "refined"):
                s = c[stage]
                self.assertGreater(s["replay_mota"], 0.8, stage)
                self.assertGreaterEqual(s["live_mota"], s["replay_mota"] - MOTA_TOLERANCE, (stage, s))
                self.assertLessEqual(abs(s["live_rmse_m"] - s["replay_rmse_m"]), RMSE_TOLERANCE_M, (stage, s))
            self.assertNotIn("future_stamp", c["frames_rejected"], c["frames_rejected"])
            self.assertEqual(sorted(c["agents"]), ["cav1", "cav2", "rsu"])
            for agent, a in c["agents"].items():
                self.assertEqual(a["state"], "ok", agent)
                self.assertGreater(a["frames_used"], 100, agent)
                self.assertIsNotNone(a["latency_ms"], agent)
            for cav in ("cav1", "cav2"):  # live GNSS streams: this machine's clock measured against GNSS time
                a = c["agents"][cav]
                self.assertEqual(a["clock_offset_source"], "gnss", cav)
                self.assertLess(abs(a["clock_offset_ms"]), 20.0, cav)
                self.assertGreater(a["can"]["frames"], 1000, cav)  # CAN over UDP (cannelloni), ~70 frames/s
                self.assertGreater(a["can"]["vehicle_states"], 100, cav)
                self.assertEqual(a["can"]["bad"], 0, cav)
            self.assertEqual(c["agents"]["rsu"]["clock_offset_source"], "configured")  # a surveyed pose, no GNSS
        finally:
            if not os.environ.get("COOPTRAJ_KEEP_TEST_DIR"):
                shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
