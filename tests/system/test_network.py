#!/usr/bin/env python3
"""An agent and the server on two hosts: two network namespaces joined by a veth pair (standard library only).

The agent namespace holds one edge_agent replaying the vertical slice's scripted drive
(deploy/demo/slice/cav1.csv), the server namespace one fusion_server; their only link is the veth pair
(10.231.0.1 <-> 10.231.0.2), so every sample crosses a real network interface. Per DDS vendor, both
discovery modes a deployment uses:
  - multicast discovery with the shipped network profiles (Fast DDS cooptraj_participant_udp, which has no
    shared-memory transport that could bypass the link; Cyclone DDS deploy/dds/cyclonedds.xml);
  - unicast initial peers with the shipped templates deploy/dds/{fastdds,cyclonedds}_unicast_peers.xml,
    addresses filled in; the link's receive counters show that not one multicast packet crossed it
    (and that the multicast runs did use multicast).
Each run must deliver every frame of the drive: the server's summary counts all 100 detection and ego
frames of cav1. Needs root (ip netns); skips with a message otherwise.

Usage: test_network.py BUILD_DIR SOURCE_DIR
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

BUILD = SOURCE = None
# Counts the IPv4 packets arriving on an interface, and the UDP ones to a multicast group, until SIGTERM.
SNIFFER = """
import signal, socket, struct, sys
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0800))
s.bind((sys.argv[1], 0))
counts = [0, 0]
groups = set()
def done(*_):
    print(counts[0], counts[1], " ".join(sorted(groups)), flush=True)
    sys.exit(0)
signal.signal(signal.SIGTERM, done)
print("listening", flush=True)
while True:
    frame, addr = s.recvfrom(65535)
    if addr[2] == socket.PACKET_OUTGOING:
        continue
    counts[0] += 1
    # UDP to a multicast group (the IPv4 destination's first octet, after the Ethernet header); the
    # kernels' own IGMP membership reports are not DDS traffic.
    if 224 <= frame[14 + 16] <= 239 and frame[14 + 9] == 17:
        counts[1] += 1
        groups.add(".".join(str(b) for b in frame[30:34]) + "/" + str(frame[14 + 9]))  # group / IP protocol
"""
FRAMES = 100  # deploy/demo/slice/cav1.csv
AGENT_IP, SERVER_IP = "10.231.0.1", "10.231.0.2"


def sh(*cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip()}")
    return r


class TwoHosts(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.agent_ns, cls.server_ns = f"ctA{os.getpid()}", f"ctS{os.getpid()}"
        if os.geteuid() != 0:
            raise unittest.SkipTest("network namespaces need root: the two-host test did not run")
        try:
            sh("ip", "netns", "add", cls.agent_ns)
        except (RuntimeError, FileNotFoundError) as e:
            raise unittest.SkipTest(f"cannot create a network namespace ({e}): the two-host test did not run")
        sh("ip", "netns", "add", cls.server_ns)
        veth_a, veth_s = f"va{os.getpid() % 100000}", f"vs{os.getpid() % 100000}"
        sh("ip", "link", "add", veth_a, "type", "veth", "peer", "name", veth_s)
        sh("ip", "link", "set", veth_a, "netns", cls.agent_ns)
        sh("ip", "link", "set", veth_s, "netns", cls.server_ns)
        cls.links = {cls.agent_ns: veth_a, cls.server_ns: veth_s}
        for ns, dev, ip in ((cls.agent_ns, veth_a, AGENT_IP), (cls.server_ns, veth_s, SERVER_IP)):
            # No IPv6 on the link: its neighbour discovery would be multicast traffic of its own.
            sh("ip", "netns", "exec", ns, "sysctl", "-q", "-w", f"net.ipv6.conf.{dev}.disable_ipv6=1")
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "addr", "add", f"{ip}/24", "dev", dev)
            sh("ip", "-n", ns, "link", "set", dev, "up")
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)

    @classmethod
    def tearDownClass(cls):
        for ns in (cls.agent_ns, cls.server_ns):
            sh("ip", "netns", "del", ns, check=False)

    def sniff(self, ns):
        """A packet counter on the namespace's end of the link (raw socket): stop() gives (IPv4, multicast)."""
        proc = subprocess.Popen(["ip", "netns", "exec", ns, sys.executable, "-c", SNIFFER, self.links[ns]],
                                stdout=subprocess.PIPE, text=True)
        # A failed check must not leave it running: ctest would wait for it.
        self.addCleanup(lambda: proc.poll() is not None or (proc.kill(), proc.communicate()))
        assert proc.stdout.readline().strip() == "listening"

        def stop():
            proc.send_signal(signal.SIGTERM)
            out, _ = proc.communicate(timeout=10)
            ipv4, multicast, *groups = out.split()
            return int(ipv4), int(multicast), groups

        return stop

    def profile(self, tmp, template, local, peer):
        with open(os.path.join(SOURCE, "deploy", "dds", template)) as f:
            text = f.read().replace("LOCAL_ADDRESS", local).replace("PEER_ADDRESS", peer)
        path = os.path.join(tmp, f"{local}-{template}")
        with open(path, "w") as f:
            f.write(text)
        return path

    def dds(self, tmp, vendor, mode, local, peer, domain):
        if mode == "multicast":
            if vendor == "fastdds":
                return {"vendor": vendor, "domain_id": domain,
                        "config_file": os.path.join(SOURCE, "deploy", "dds", "fastdds_profiles.xml"),
                        "fastdds_participant_profile": "cooptraj_participant_udp"}
            return {"vendor": vendor, "domain_id": domain,
                    "config_file": os.path.join(SOURCE, "deploy", "dds", "cyclonedds.xml")}
        if vendor == "fastdds":
            return {"vendor": vendor, "domain_id": domain,
                    "config_file": self.profile(tmp, "fastdds_unicast_peers.xml", local, peer),
                    "fastdds_participant_profile": "cooptraj_participant_unicast"}
        return {"vendor": vendor, "domain_id": domain,
                "config_file": self.profile(tmp, "cyclonedds_unicast_peers.xml", local, peer)}

    def drive(self, vendor, mode):
        stops = {ns: self.sniff(ns) for ns in self.links}
        domain = 150 + (os.getpid() + hash((vendor, mode))) % 60
        with tempfile.TemporaryDirectory() as tmp:
            server_cfg = os.path.join(tmp, "server.json")
            agent_cfg = os.path.join(tmp, "cav1.json")
            # JSON is YAML: the configs are written as JSON.
            with open(server_cfg, "w") as f:
                json.dump({"dds": self.dds(tmp, vendor, mode, SERVER_IP, AGENT_IP, domain),
                           "output": {"directory": os.path.join(tmp, "out")},
                           "agents": {"stale_after": "1s"},
                           "run": {"exit_when_idle": "1500ms", "duration": "60s"}}, f)
            with open(agent_cfg, "w") as f:
                json.dump({"agent": {"id": "cav1", "lidar_mount": {"x": 1.0, "z": 1.8}},
                           "dds": self.dds(tmp, vendor, mode, AGENT_IP, SERVER_IP, domain),
                           # Real time, from 6 s on: every reader matched before the first frame, and
                           # stamps the server's live clock accepts. (3 s was once too little for Fast DDS's
                           # unicast discovery on a loaded machine: the first 11 frames came late in a burst.)
                           "source": {"path": os.path.join(SOURCE, "deploy", "demo", "slice", "cav1.csv"),
                                      "speed": 1.0, "start_at_ns": time.time_ns() + 6 * 10**9},
                           "wait_for_subscribers": "15s", "linger": "1s"}, f)
            server = subprocess.Popen(["ip", "netns", "exec", self.server_ns, os.path.join(BUILD, "bin", "fusion_server"),
                                       "run", "-c", server_cfg], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                      text=True)
            agent = subprocess.Popen(["ip", "netns", "exec", self.agent_ns, os.path.join(BUILD, "bin", "edge_agent"),
                                      "run", "-c", agent_cfg], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            try:
                agent_log, _ = agent.communicate(timeout=60)
                server_log, _ = server.communicate(timeout=60)
            finally:
                for p in (agent, server):
                    if p.poll() is None:
                        p.kill()
                        p.wait()
            context = f"{vendor}/{mode}\nagent:\n{agent_log[-2000:]}\nserver:\n{server_log[-2000:]}"
            self.assertEqual(agent.returncode, 0, context)
            self.assertEqual(server.returncode, 0, context)
            self.assertNotIn("no subscriber", agent_log, context)  # discovery happened before it published
            with open(os.path.join(tmp, "out", "summary.json")) as f:
                summary = json.load(f)
            streams = summary["agents"]["cav1"]["streams"]
            self.assertEqual(streams["detections"]["accepted"], FRAMES, context)
            self.assertEqual(streams["ego_state"]["accepted"], FRAMES, context)
            # ... and reached the fusion: not rejected by the server's clock checks.
            self.assertEqual(summary["agents"]["cav1"]["frames_used"], FRAMES, context)
        counts = {ns: stop() for ns, stop in stops.items()}
        for ns, (ipv4, multicast, groups) in counts.items():
            self.assertGreater(ipv4, 2 * FRAMES if ns == self.server_ns else 0, f"{vendor}/{mode}: {ns}: {counts}")
            if mode == "multicast":
                self.assertGreater(multicast, 0, f"{vendor}: {ns} received no multicast: {counts}")
            else:  # not one multicast packet: discovery and data went to the peers' addresses
                self.assertEqual(multicast, 0, f"{vendor}/unicast: {ns}: {counts}")

    def test_fastdds_multicast_discovery(self):
        self.drive("fastdds", "multicast")

    def test_fastdds_unicast_initial_peers(self):
        self.drive("fastdds", "unicast")

    def test_cyclonedds_multicast_discovery(self):
        self.drive("cyclonedds", "multicast")

    def test_cyclonedds_unicast_peers(self):
        self.drive("cyclonedds", "unicast")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
