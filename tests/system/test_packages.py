#!/usr/bin/env python3
"""The Debian packages and the services they install (standard library only).

Builds the packages with CPack from the build folder into a temporary folder and checks what a user
gets from `apt install ./cooptraj-*.deb`: the files of each package, its dependencies (dpkg-shlibdeps
plus cooptraj-common), the conffiles, the maintainer scripts (service user, state folder, units stopped
on removal), that the configs in /etc/cooptraj name the installed DDS profiles, that dpkg accepts the set
(`dpkg --dry-run -i`, as root), that systemd accepts the units (`systemd-analyze verify`) and rates their
hardening (`systemd-analyze security --offline`), and that both daemons speak the Type=notify protocol the
units ask for (READY=1, WATCHDOG=1 within the watchdog interval, STOPPING=1 and exit 0 on SIGTERM; the
agent with its shipped config, a scripted drive), the server serving /healthz and /metrics while it runs
(metrics.port). lintian runs when it is installed. test_services.py installs them and runs the services
under a systemd of its own.

Usage: test_packages.py BUILD_DIR SOURCE_DIR
"""

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

BUILD = SOURCE = None
PACKAGES = {
    "cooptraj-common": ["./usr/share/cooptraj/dds/fastdds_profiles.xml", "./usr/share/cooptraj/dds/cyclonedds.xml",
                        "./usr/share/cooptraj/config/fusion_server.yaml", "./usr/share/cooptraj/config/edge_agent.yaml",
                        "./usr/lib/sysctl.d/99-cooptraj-sysctl.conf", "./usr/share/cooptraj/security/make-pki.sh"],
    "cooptraj-edge-agent": ["./usr/bin/edge_agent", "./etc/cooptraj/edge_agent.yaml",
                            "./usr/lib/systemd/system/cooptraj-edge-agent@.service"],
    "cooptraj-fusion-server": ["./usr/bin/fusion_server", "./etc/cooptraj/server.yaml",
                               "./usr/lib/systemd/system/cooptraj-fusion-server.service"],
    "cooptraj-tools": ["./usr/bin/cooptraj-tools", "./usr/bin/cooptraj-sim", "./usr/bin/cooptraj-bag",
                       "./usr/share/cooptraj/sim/scenarios/default.yaml"],
}
UNITS = {"cooptraj-fusion-server.service": "fusion_server", "cooptraj-edge-agent@.service": "edge_agent"}


def run(*cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


class Packages(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="cooptraj-packages-")
        r = run("cpack", "-G", "DEB", "-B", cls.tmp, "--config", os.path.join(BUILD, "CPackConfig.cmake"), cwd=BUILD)
        if r.returncode != 0:
            raise AssertionError(f"cpack failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        cls.debs = {}
        for name in os.listdir(cls.tmp):
            if name.endswith(".deb"):
                cls.debs[name.split("_")[0]] = os.path.join(cls.tmp, name)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def field(self, package, name):
        return run("dpkg-deb", "-f", self.debs[package], name).stdout.strip()

    def test_every_package_holds_its_files(self):
        self.assertEqual(sorted(self.debs), sorted(PACKAGES))
        for package, files in PACKAGES.items():
            listing = run("dpkg-deb", "-c", self.debs[package]).stdout
            for f in files:
                self.assertIn(f, listing, f"{package} lacks {f}")
            arch = self.field(package, "Architecture")
            self.assertEqual(arch, "all" if package == "cooptraj-common" else "amd64", package)

    def test_dependencies_come_from_the_binaries(self):
        for package in ("cooptraj-edge-agent", "cooptraj-fusion-server", "cooptraj-tools"):
            depends = self.field(package, "Depends")
            self.assertIn("cooptraj-common (= ", depends, package)
            self.assertIn("libfastrtps", depends, package)  # from dpkg-shlibdeps, not written by hand
            self.assertIn("libddsc", depends, package)
        self.assertIn("libsystemd0", self.field("cooptraj-fusion-server", "Depends"))
        self.assertIn("adduser", self.field("cooptraj-fusion-server", "Depends"))

    def test_daemons_keep_their_configs_and_add_their_user(self):
        for package, conffile in (("cooptraj-edge-agent", "/etc/cooptraj/edge_agent.yaml"),
                                  ("cooptraj-fusion-server", "/etc/cooptraj/server.yaml")):
            control = os.path.join(self.tmp, package + "-control")
            self.assertEqual(run("dpkg-deb", "-e", self.debs[package], control).returncode, 0)
            with open(os.path.join(control, "conffiles")) as f:
                self.assertEqual(f.read().split(), [conffile])
            for script in ("postinst", "prerm", "postrm"):
                path = os.path.join(control, script)
                self.assertTrue(os.access(path, os.X_OK), f"{package} {script} not executable")
                self.assertEqual(run("sh", "-n", path).returncode, 0, f"{package} {script}: shell syntax")
            with open(os.path.join(control, "postinst")) as f:
                postinst = f.read()
            self.assertIn("adduser --system --group --home /var/lib/cooptraj", postinst)
            self.assertIn("install -d -o cooptraj -g cooptraj", postinst)
            with open(os.path.join(control, "prerm")) as f:
                self.assertIn("systemctl stop", f.read())
        # The service writes its tables to its state folder, not next to the config in /etc.
        root = os.path.join(self.tmp, "server-root")
        run("dpkg-deb", "-x", self.debs["cooptraj-fusion-server"], root)
        with open(os.path.join(root, "etc/cooptraj/server.yaml")) as f:
            self.assertIn("directory: /var/lib/cooptraj/output", f.read())

    def test_configs_in_etc_name_the_installed_dds_profiles(self):
        # A config's paths are relative to its file: from /etc/cooptraj, ../dds is no folder of the packages.
        root = os.path.join(self.tmp, "config-root")
        for package in ("cooptraj-common", "cooptraj-edge-agent", "cooptraj-fusion-server"):
            run("dpkg-deb", "-x", self.debs[package], root)
        for conf in ("edge_agent.yaml", "server.yaml"):
            with open(os.path.join(root, "etc/cooptraj", conf)) as f:
                text = f.read()
            self.assertEqual([l for l in text.splitlines() if "../dds/" in l], [], conf)
            self.assertIn("\n  config_file: /usr/share/cooptraj/dds/fastdds_profiles.xml ", text, conf)
        self.assertTrue(os.path.isfile(os.path.join(root, "usr/share/cooptraj/dds/fastdds_profiles.xml")))

    def test_dpkg_accepts_the_set(self):
        if os.geteuid() != 0:
            self.skipTest("dpkg --dry-run needs root: not checked")
        r = run("dpkg", "--dry-run", "-i", *self.debs.values())
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_lintian_finds_no_error(self):
        if shutil.which("lintian") is None:
            print("lintian is not installed: the packages were not linted", file=sys.stderr)
            self.skipTest("lintian not installed")
        for package, deb in self.debs.items():
            r = run("lintian", "--no-tag-display-limit", deb)
            errors = [l for l in r.stdout.splitlines() if l.startswith("E:")]
            self.assertEqual(errors, [], package)


class Units(unittest.TestCase):
    def unit_copy(self, tmp, unit, instance=None):
        """The unit with ExecStart on the built program, as systemd would find it installed."""
        with open(os.path.join(SOURCE, "deploy", "systemd", unit)) as f:
            text = f.read().replace("/usr/bin/", os.path.join(BUILD, "bin") + "/")
        name = unit.replace("@.", f"@{instance}.") if instance else unit
        path = os.path.join(tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_systemd_accepts_the_units_and_rates_them_hardened(self):
        if shutil.which("systemd-analyze") is None:
            self.skipTest("systemd-analyze not installed")
        with tempfile.TemporaryDirectory() as tmp:
            for unit, program in UNITS.items():
                path = self.unit_copy(tmp, unit, instance="cav1")
                with open(path) as f:
                    text = f.read()
                for key in ("Type=notify", "WatchdogSec=", "NoNewPrivileges=yes", "ProtectSystem=strict",
                            "PrivateTmp=yes", "User=cooptraj", "StandardOutput=journal"):
                    self.assertIn(key, text, unit)
                r = run("systemd-analyze", "verify", path)
                self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
                self.assertNotIn("is not executable", r.stderr)
                r = run("systemd-analyze", "security", "--offline=true", path)
                line = [l for l in r.stdout.splitlines() if "Overall exposure level" in l]
                self.assertTrue(line, r.stdout + r.stderr)
                exposure = float(line[0].split(":")[1].split()[0])
                self.assertLessEqual(exposure, 5.0, f"{unit}: {line[0]}")  # 'OK' or better in systemd's words


class Notify(unittest.TestCase):
    def start(self, tmp, cmd):
        """`cmd` started with a notification socket and a 400 ms watchdog; collect(seconds) gathers its messages."""
        path = os.path.join(tmp, "notify.sock")
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.addCleanup(sock.close)
        sock.bind(path)
        sock.settimeout(0.1)
        env = dict(os.environ, NOTIFY_SOCKET=path, WATCHDOG_USEC="400000")
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.addCleanup(lambda: proc.poll() is not None or (proc.kill(), proc.communicate()))
        messages = []

        def collect(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                try:
                    messages.append((time.monotonic(), sock.recv(4096).decode()))
                except socket.timeout:
                    if proc.poll() is not None:
                        return

        return proc, messages, collect

    def stop(self, proc, collect):
        """SIGTERM, then the exit status and the output."""
        proc.send_signal(signal.SIGTERM)
        collect(5.0)
        code = proc.wait(timeout=20)
        log = proc.stdout.read()
        proc.stdout.close()
        return code, log

    def check_protocol(self, messages, code, log):
        """READY=1 first, WATCHDOG=1 within the watchdog interval, STOPPING=1 last, exit 0."""
        self.assertEqual(code, 0, log)
        texts = [m for _, m in messages]
        self.assertTrue(texts and texts[0].startswith("READY=1"), texts[:3])
        pings = [t for t, m in messages if m == "WATCHDOG=1"]
        self.assertGreaterEqual(len(pings), 4, texts)
        gaps = [b - a for a, b in zip(pings, pings[1:])]
        self.assertLess(max(gaps), 0.4, gaps)  # within the watchdog interval
        self.assertEqual(texts[-1], "STOPPING=1")

    def test_server_speaks_type_notify_with_the_watchdog_and_serves_health_and_metrics(self):
        with tempfile.TemporaryDirectory() as tmp:
            domain = 100 + os.getpid() % 100
            with socket.socket() as probe:  # a free port for /healthz and /metrics
                probe.bind(("127.0.0.1", 0))
                port = probe.getsockname()[1]
            proc, messages, collect = self.start(tmp, [
                os.path.join(BUILD, "bin", "fusion_server"), "run", "-c",
                os.path.join(SOURCE, "deploy", "config", "fusion_server.yaml"), "--set", f"output.directory={tmp}/out",
                "--set", f"dds.domain_id={domain}", "--set", f"metrics.port={port}"])
            collect(2.5)
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=5) as r:
                health = (r.status, r.read().decode())
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=5) as r:
                metrics = (r.headers.get("Content-Type"), r.read().decode())
            self.check_protocol(messages, *self.stop(proc, collect))
            # The health and metrics endpoint of the running daemon (metrics.port).
            self.assertEqual(health, (200, "ok\n"))
            self.assertIn("version=0.0.4", metrics[0])
            self.assertIn("# TYPE cooptraj_server_ticks_total counter", metrics[1])
            ticks = [l for l in metrics[1].splitlines() if l.startswith("cooptraj_server_ticks_total ")]
            self.assertTrue(ticks and float(ticks[0].split()[1]) > 0, metrics[1][:2000])
            self.assertIn("cooptraj_server_tick_duration_seconds_bucket{le=\"+Inf\"}", metrics[1])

    def test_scripted_agent_speaks_type_notify_with_the_watchdog(self):
        # The shipped agent config as written (scripted drive, looped): READY=1 once its writers exist, pings
        # while it waits for a reader and while it replays.
        with tempfile.TemporaryDirectory() as tmp:
            domain = 100 + (os.getpid() + 1) % 100
            proc, messages, collect = self.start(tmp, [
                os.path.join(BUILD, "bin", "edge_agent"), "run", "-c",
                os.path.join(SOURCE, "deploy", "config", "edge_agent.yaml"), "--set", f"dds.domain_id={domain}",
                "--set", "source.loop=true", "--set", "wait_for_subscribers=1s"])
            collect(3.0)
            code, log = self.stop(proc, collect)
            self.check_protocol(messages, code, log)
            self.assertIn("STATUS=agent cav1: replaying ", messages[0][1])
            self.assertIn("no subscriber", log)  # it pinged through the wait, then replayed


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
