#!/usr/bin/env python3
"""The Debian packages installed on a booted systemd, their services started and stopped (standard library only).

The machine's PID 1 need not be systemd (a container, a VM's own init): the test boots a systemd of its own,
much as systemd-nspawn would, and keeps the host out of its reach:
  - a throw-away root: an overlay whose lower layer is the host's `/` and whose upper and work folders are on a
    tmpfs mounted on a temporary folder, inside a private mount namespace (no mount propagates either way);
  - new PID, mount, UTS, IPC, network and cgroup namespaces (`unshare`), pivoted into that root, where
    /lib/systemd/systemd is PID 1 with mounts of its own wherever it would otherwise remount a superblock the host
    shares: a fresh proc (/proc/sys read-only: no sysctl reaches the host), the network namespace's own sysfs
    (read-only: udev stays out), cgroup2 seen from the cgroup namespace (its root a new cgroup below the test's
    own), a tmpfs /dev with null, zero, full, random, urandom, tty and a pty as the console, a tmpfs /run, a
    machine id of its own; `container=` tells systemd where it runs; no CAP_SYS_MODULE, CAP_SYS_TIME,
    CAP_SYS_RAWIO, CAP_SYSLOG in its bounding set; udev, timesyncd, pstore and the fusectl mount (one superblock
    for every namespace) masked; it boots cooptraj-test.target (sysinit and sockets: none of the host's services);
  - at the end SIGKILL of that PID 1 ends every process of its PID namespace; the namespaces and their mounts go
    with the last of them.
The host's /proc/self/mountinfo (super options included), the sysctl keys systemd and the packages could set and
its network interfaces must be the same before and after, and the test's cgroup gone.

Inside, through `nsenter`: `apt-get install ./cooptraj-*.deb` without network (every dependency must be installed
already; a missing one fails the install, nothing is fetched); the service user, its state folder, /etc/cooptraj;
an instance cooptraj-edge-agent@cav1 as the unit's header says (`cp /etc/cooptraj/edge_agent.yaml
/etc/cooptraj/cav1.yaml`, its source set to the scripted drive deploy/demo/slice/cav1.csv, looped);
`systemctl start` of it and of cooptraj-fusion-server: active once READY=1 came (Type=notify), the same main PID
without a restart for 2.5 watchdog periods while systemd's watchdog stamp moves; the daemons' lines in the
journal (stdout, the service user); the hardening in force for the running processes (user, NoNewPrivs,
capabilities, seccomp, umask, /usr /etc read-only and the state folder writable from the service's mount
namespace, its own /tmp, homes hidden, kernel tunables, logs and cgroups protected, the server's device policy,
the agent's group and nice level); `systemctl stop`: the main process exited with status 0 (SIGTERM handled) and
the server wrote what it received from the agent over DDS; started again, `dpkg --purge` stops both (prerm) and
unloads the units. What this machine cannot show prints a SKIP line with the reason; the whole test skips,
saying why, where systemd cannot be booted (not root, no unshare, overlayfs or cgroup2).

Usage: test_services.py BUILD_DIR SOURCE_DIR
  COOPTRAJ_DEBS=FOLDER: install the four .deb files there instead of building them with cpack.
"""

import ctypes
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import uuid

BUILD = SOURCE = None
PACKAGES = ["cooptraj-common", "cooptraj-edge-agent", "cooptraj-fusion-server", "cooptraj-tools"]
SERVER, AGENT = "cooptraj-fusion-server.service", "cooptraj-edge-agent@cav1.service"
TOOLS = ["unshare", "nsenter", "setpriv", "pivot_root", "ip", "mount", "umount"]
# Units of the inner system that would touch the host: udev (host devices, uevents), timesyncd (the clock),
# pstore (moves the kernel's crash records away), the fusectl mount (one superblock for every namespace).
MASKED = ["systemd-udevd.service", "systemd-udevd-control.socket", "systemd-udevd-kernel.socket",
          "systemd-udev-trigger.service", "systemd-udev-settle.service", "systemd-timesyncd.service",
          "systemd-pstore.service", "sys-fs-fuse-connections.mount"]
TARGET = """[Unit]
Description=CoopTraj service test: system initialisation and sockets, none of the host's services
Requires=sysinit.target sockets.target
After=sysinit.target sockets.target
"""
# PID 1 of the new namespaces until it becomes systemd: $1 the temporary folder, $2 the console (a pty).
# Exit status 97: this machine cannot build the system (the test skips).
BOOT = r"""
fail() { echo "cannot set up the throw-away system: $*" >&2; exit 97; }
T=$1 CONSOLE=$2 R=$1/root
mount -t tmpfs -o mode=700,size=2g cooptraj-layers "$T" || fail "tmpfs on $T"
mkdir "$T/upper" "$T/work" "$R"
mount -t overlay -o "lowerdir=/,upperdir=$T/upper,workdir=$T/work" cooptraj-root "$R" || fail "overlay lowerdir=/"
mount -t proc proc "$R/proc" || fail "proc"
for f in sys sysrq-trigger; do
  [ -e "$R/proc/$f" ] || continue
  mount --bind "$R/proc/$f" "$R/proc/$f" && mount -o remount,bind,ro "$R/proc/$f" || fail "read-only /proc/$f"
done
mount -t sysfs -o ro,nosuid,nodev,noexec sysfs "$R/sys" || fail "sysfs"
mount -t cgroup2 -o nosuid,nodev,noexec cgroup2 "$R/sys/fs/cgroup" || fail "cgroup2"
# systemd manages the cgroup it starts in: a child of the namespace's root, the unshare process stays above.
mkdir "$R/sys/fs/cgroup/payload" && echo $$ > "$R/sys/fs/cgroup/payload/cgroup.procs" || fail "payload cgroup"
mount -t tmpfs -o mode=755,nosuid,size=4m cooptraj-dev "$R/dev" || fail "tmpfs /dev"
for d in null:1:3 zero:1:5 full:1:7 random:1:8 urandom:1:9 tty:5:0; do
  n=${d%%:*} mm=${d#*:}
  mknod -m 666 "$R/dev/$n" c "${mm%:*}" "${mm#*:}" || fail "mknod /dev/$n"
done
mkdir "$R/dev/pts" "$R/dev/shm"
ln -s pts/ptmx "$R/dev/ptmx" && ln -s /proc/self/fd "$R/dev/fd"
ln -s /proc/self/fd/0 "$R/dev/stdin" && ln -s /proc/self/fd/1 "$R/dev/stdout" && ln -s /proc/self/fd/2 "$R/dev/stderr"
touch "$R/dev/console" && mount --bind "$CONSOLE" "$R/dev/console" || fail "console"
mount -t tmpfs -o mode=755,nosuid,nodev,size=256m cooptraj-run "$R/run" || fail "tmpfs /run"
# DDS discovery is multicast: the namespace's loopback carries it.
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || fail "loopback multicast"
mkdir -p "$R/etc/systemd/system"
for u in $MASKED; do ln -sf /dev/null "$R/etc/systemd/system/$u"; done
printf '%s' "$TARGET" > "$R/etc/systemd/system/cooptraj-test.target"
# A machine of its own: its journal in its own folder, apart from the host's journal files.
printf '%s\n' "$MACHINE_ID" > "$R/etc/machine-id"
mkdir "$R/run/oldroot" && cd "$R" && pivot_root . run/oldroot || fail "pivot_root"
umount -l /run/oldroot && rmdir /run/oldroot || fail "detach the old root"
exec env -i container=cooptraj-test TERM=dumb SYSTEMD_COLORS=0 \
  setpriv --bounding-set -sys_module,-sys_time,-sys_rawio,-syslog,-wake_alarm,-block_suspend,-mac_admin,-mac_override \
  /lib/systemd/systemd --system --unit=cooptraj-test.target </dev/console >/dev/console 2>&1
"""
UNSHARE = ["unshare", "--pid", "--fork", "--kill-child", "--mount", "--uts", "--ipc", "--net", "--cgroup",
           "--propagation", "private"]
INSIDE_ENV = {"PATH": "/usr/sbin:/usr/bin:/sbin:/bin", "LANG": "C.UTF-8", "TERM": "dumb", "SYSTEMD_COLORS": "0",
              "SYSTEMD_PAGER": "", "DEBIAN_FRONTEND": "noninteractive"}
# Capability numbers (linux/capability.h).
CAP_NET_ADMIN, CAP_NET_RAW, CAP_SYS_RESOURCE = 12, 13, 24
# systemd's journal message id of a unit's process exit (SD_MESSAGE_UNIT_PROCESS_EXIT).
PROCESS_EXIT = "98e322203f7a4ed290d09fe03c09fe15"


def say(text):
    print(f"[services] {text}", file=sys.stderr, flush=True)


def skip_line(text):
    print(f"SKIP: {text}", file=sys.stderr, flush=True)


def mountinfo():
    with open("/proc/self/mountinfo") as f:
        lines = f.read().splitlines()
    # `ip netns add` of other tests on a shared machine adds nsfs mounts under /run/netns; this test makes none.
    return [l for l in lines if not (l.split()[4].startswith("/run/netns/") and " - nsfs " in l)]


def sysctl_keys():
    """The keys the sysctl.d files (the host's and cooptraj-common's) set, and what systemd's PID 1 raises."""
    keys = {"fs.nr_open", "fs.file-max", "kernel.hostname", "kernel.core_pattern", "kernel.printk"}
    files = glob.glob("/usr/lib/sysctl.d/*.conf") + glob.glob("/etc/sysctl.d/*.conf") + ["/etc/sysctl.conf"]
    files.append(os.path.join(SOURCE, "deploy", "systemd", "99-cooptraj-sysctl.conf"))
    for path in files:
        if os.path.isfile(path):
            with open(path) as f:
                for line in f:
                    line = line.strip()
                    if "=" in line and not line.startswith(("#", ";")):
                        keys.add(line.split("=")[0].strip().lstrip("-"))
    return keys


def host_state():
    values = {}
    for key in sorted(sysctl_keys()):
        try:
            with open("/proc/sys/" + key.replace(".", "/")) as f:
                values[key] = f.read().strip()
        except OSError:
            pass
    return {"mountinfo": mountinfo(), "sysctl": values, "interfaces": sorted(os.listdir("/sys/class/net"))}


def cgroup2_mount():
    """Where the host's cgroup2 hierarchy is mounted ('' when it is not)."""
    for line in mountinfo():
        fields = line.split()
        if fields[fields.index("-") + 1] == "cgroup2":
            return fields[4]
    return ""


def duration_us(text):
    """A systemd time span ('10s', '1min 30s', '500ms') in microseconds."""
    units = {"us": 1, "ms": 1000, "s": 10**6, "min": 60 * 10**6, "h": 3600 * 10**6}
    total = 0
    for part in text.split():
        number = part.rstrip("abcdefghijklmnopqrstuvwxyz")
        total += int(float(number) * units[part[len(number):]])
    return total


_prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up before any fork


def die_with_parent():
    """In the child before exec: SIGKILL when the test dies (unshare --kill-child then ends the namespaces)."""
    _prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


class System:
    """systemd booted as PID 1 of new namespaces in a throw-away root (see the module's doc)."""

    def __init__(self):
        self.tmp = tempfile.mkdtemp(prefix="cooptraj-services-")
        with open("/proc/self/cgroup") as f:
            own = [l for l in f.read().splitlines() if l.startswith("0::")]
        self.cgroup = os.path.join(cgroup2_mount(), own[0][3:].lstrip("/"), f"cooptraj-services-{os.getpid()}")
        self.console = []
        self.master, self.slave = os.openpty()
        self.launcher = None
        self.pid1 = None

    def read_console(self):
        while True:
            try:
                data = os.read(self.master, 65536)
            except OSError:
                return
            if not data:
                return
            self.console.append(data.decode(errors="replace"))

    def boot(self):
        """Starts systemd; returns the host PID of the namespaces' PID 1 once it is systemd."""
        os.mkdir(self.cgroup)
        env = dict(os.environ, MASKED=" ".join(MASKED), TARGET=TARGET, MACHINE_ID=uuid.uuid4().hex)
        # The cgroup namespace's root is the cgroup unshare is in.
        self.launcher = subprocess.Popen(
            ["sh", "-c", 'echo $$ > "$0/cgroup.procs" && exec "$@"', self.cgroup, *UNSHARE,
             "--", "sh", "-c", BOOT, "boot", self.tmp, os.ttyname(self.slave)],
            env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            preexec_fn=die_with_parent)
        threading.Thread(target=self.read_console, daemon=True).start()
        end = time.monotonic() + 30
        while time.monotonic() < end:
            if self.launcher.poll() is not None:
                err = self.launcher.stderr.read().strip()
                if self.launcher.returncode == 97:
                    raise unittest.SkipTest(f"{err}: the services were not run under systemd")
                raise AssertionError(f"the namespaces' PID 1 ended (status {self.launcher.returncode}): {err}\n"
                                     + self.console_tail())
            child = self.child_of(self.launcher.pid)
            if child and self.comm(child) == "systemd":
                self.pid1 = child
                return child
            time.sleep(0.05)
        raise AssertionError("systemd did not start within 30 s\n" + self.console_tail())

    @staticmethod
    def child_of(pid):
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                try:
                    with open(f"/proc/{entry}/stat") as f:
                        if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                            return int(entry)
                except (OSError, IndexError, ValueError):
                    continue
        return None

    @staticmethod
    def comm(pid):
        try:
            with open(f"/proc/{pid}/comm") as f:
                return f.read().strip()
        except OSError:
            return ""

    def wait_for_manager(self, seconds=30):
        """Until systemd listens on its private socket (systemctl's way in without D-Bus)."""
        end = time.monotonic() + seconds
        while not os.path.exists(self.path("/run/systemd/private")):
            if time.monotonic() > end or self.launcher.poll() is not None:
                raise AssertionError("systemd's manager socket did not appear\n" + self.console_tail())
            time.sleep(0.05)

    def console_tail(self, chars=4000):
        return "console:\n" + "".join(self.console)[-chars:]

    def run(self, *cmd, timeout=120, check=True):
        """A command inside (every namespace and the root of PID 1)."""
        r = subprocess.run(["nsenter", "-t", str(self.pid1), "-a", "-r", "-w", *cmd], capture_output=True, text=True,
                           env=INSIDE_ENV, timeout=timeout)
        if check and r.returncode != 0:
            raise AssertionError(f"{' '.join(cmd)} (inside): status {r.returncode}\n"
                                 f"{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        return r

    def path(self, inner):
        """An inner path as the host reaches it."""
        return f"/proc/{self.pid1}/root{inner}"

    def destroy(self):
        if self.pid1 is not None:
            try:
                os.kill(self.pid1, signal.SIGKILL)  # the kernel ends every process of the PID namespace
            except ProcessLookupError:
                pass
        if self.launcher is not None:
            if self.pid1 is None and self.launcher.poll() is None:
                self.launcher.kill()  # --kill-child: its child, PID 1, goes too
            try:
                self.launcher.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.launcher.kill()
                self.launcher.wait()
            self.launcher.stderr.close()
        # The mount namespace is gone with its last process: the overlay, its tmpfs and every inner mount.
        end = time.monotonic() + 10
        for d in sorted((d for d, _, _ in os.walk(self.cgroup)), key=len, reverse=True):  # the deepest first
            while True:
                try:
                    os.rmdir(d)
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    if time.monotonic() > end:
                        raise
                    time.sleep(0.1)  # its processes are still exiting
        os.rmdir(self.tmp)  # empty on the host: the tmpfs over it was the namespace's
        os.close(self.master)
        os.close(self.slave)


def unit(system, name, *props):
    out = system.run("systemctl", "show", name, *[f"-p{p}" for p in props]).stdout
    return dict(line.split("=", 1) for line in out.splitlines() if "=" in line)


def status_fields(system, pid):
    with open(system.path(f"/proc/{pid}/status")) as f:
        return dict(line.split(":\t", 1) for line in f.read().splitlines() if ":\t" in line)


class Services(unittest.TestCase):
    def setUp(self):
        if os.geteuid() != 0:
            self.skipTest("booting systemd in namespaces needs root: the services were not run")
        missing = [t for t in TOOLS if shutil.which(t) is None]
        if missing:
            self.skipTest(f"{', '.join(missing)} not installed: the services were not run")
        if not os.access("/lib/systemd/systemd", os.X_OK):
            self.skipTest("/lib/systemd/systemd not installed: the services were not run")
        with open("/proc/filesystems") as f:
            if "overlay" not in f.read():
                self.skipTest("no overlayfs in this kernel: the services were not run")
        if not cgroup2_mount():
            self.skipTest("no cgroup2 hierarchy mounted: the services were not run")

    def packages(self):
        folder = os.environ.get("COOPTRAJ_DEBS")
        if not folder:
            folder = tempfile.mkdtemp(prefix="cooptraj-services-debs-")
            self.addCleanup(shutil.rmtree, folder, True)
            r = subprocess.run(["cpack", "-G", "DEB", "-B", folder, "--config",
                                os.path.join(BUILD, "CPackConfig.cmake")], cwd=BUILD, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, f"cpack failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        debs = {os.path.basename(p).split("_")[0]: p for p in glob.glob(os.path.join(folder, "*.deb"))}
        self.assertEqual(sorted(debs), PACKAGES, folder)
        say(f"packages: {', '.join(sorted(os.path.basename(p) for p in debs.values()))} from {folder}")
        return debs

    def check_host_unchanged(self, before):
        after = host_state()
        gone = [l for l in before["mountinfo"] if l not in after["mountinfo"]]
        added = [l for l in after["mountinfo"] if l not in before["mountinfo"]]
        changed = {k: (v, after["sysctl"].get(k)) for k, v in before["sysctl"].items() if after["sysctl"].get(k) != v}
        self.assertEqual((gone, added, changed), ([], [], {}), "the host's mounts or kernel settings changed")
        self.assertEqual(after["interfaces"], before["interfaces"], "the host's network interfaces changed")
        self.assertFalse(os.path.exists(self.system.cgroup), self.system.cgroup)
        say(f"host unchanged: {len(after['mountinfo'])} mounts (super options included), "
            f"{len(after['sysctl'])} sysctl keys, network interfaces {' '.join(after['interfaces'])}; "
            f"cgroup {self.system.cgroup} removed")

    def test_packages_install_and_services_start_run_and_stop_under_systemd(self):
        started = time.monotonic()
        debs = self.packages()
        before = host_state()
        say(f"host: {len(before['mountinfo'])} mounts, cgroup2 at {cgroup2_mount()}, PID 1 is "
            f"'{System.comm(1)}'; sysctl keys watched: {', '.join(before['sysctl'])}")
        self.system = system = System()
        self.addCleanup(self.check_host_unchanged, before)  # last: after the system is gone
        self.addCleanup(system.destroy)
        t0 = time.monotonic()
        pid1 = system.boot()
        say(f"boot: {' '.join(UNSHARE)}; overlay lowerdir=/ with upper and work on a tmpfs over {system.tmp}; "
            f"pivot_root; /lib/systemd/systemd is PID 1 (host PID {pid1}), cgroup {system.cgroup}/payload; "
            f"masked: {', '.join(MASKED)}")
        system.wait_for_manager()
        r = system.run("systemctl", "is-system-running", "--wait", timeout=90, check=False)
        state = r.stdout.strip()
        failed = system.run("systemctl", "--failed", "--plain", "--no-legend").stdout.strip()
        self.assertIn(state, ("running", "degraded"), system.console_tail())
        say(f"boot: '{state}' after {time.monotonic() - t0:.1f} s{'; failed units: ' + failed if failed else ''}")
        inner = system.run("systemd-detect-virt", check=False).stdout.strip()
        self.assertEqual(inner, "container-other")  # what systemd made of container=

        self.install(system, debs)
        self.start(system)
        self.watch(system)
        self.check_journal(system)
        self.check_hardening(system)
        self.stop(system)
        self.purge(system)
        say(f"done in {time.monotonic() - started:.1f} s")

    def install(self, system, debs):
        os.makedirs(system.path("/root/cooptraj-packages"))
        for name, path in debs.items():
            shutil.copy(path, system.path("/root/cooptraj-packages/"))
        files = [f"/root/cooptraj-packages/{os.path.basename(p)}" for p in debs.values()]
        t0 = time.monotonic()
        if system.run("sh", "-c", "command -v apt-get", check=False).returncode == 0:
            # No network inside (the namespace has only its loopback): every dependency must be installed already.
            r = system.run("apt-get", "install", "-y", "-o", "Dpkg::Use-Pty=0", *files, check=False)
            how = "apt-get install ./cooptraj-*.deb (no network)"
        else:
            r = system.run("dpkg", "-i", *files, check=False)
            how = "dpkg -i"
        self.assertEqual(r.returncode, 0, f"{how} failed (a dependency missing on this machine?):\n"
                                          f"{r.stdout[-4000:]}\n{r.stderr[-4000:]}")
        if how.startswith("apt-get"):  # the four alone: every dependency was there
            self.assertIn("0 upgraded, 4 newly installed, 0 to remove", r.stdout, "apt installed more than ours")
        installed = system.run("dpkg-query", "-W", "-f", "${Package} ${Status}\\n", *PACKAGES).stdout.split("\n")
        self.assertEqual(sorted(l for l in installed if l), sorted(f"{p} install ok installed" for p in PACKAGES))
        say(f"install: {how} in {time.monotonic() - t0:.1f} s")
        # The service user, its state folder, the configs.
        user = system.run("getent", "passwd", "cooptraj").stdout.strip().split(":")
        self.assertEqual((user[5], user[6]), ("/var/lib/cooptraj", "/usr/sbin/nologin"), user)
        self.uid, self.gid = int(user[2]), int(user[3])
        self.assertLess(self.uid, 1000, "not a system user")
        st = os.stat(system.path("/var/lib/cooptraj"))
        self.assertEqual((st.st_uid, st.st_gid, st.st_mode & 0o777), (self.uid, self.gid, 0o750))
        for conf in ("edge_agent.yaml", "server.yaml"):
            self.assertTrue(os.path.isfile(system.path(f"/etc/cooptraj/{conf}")), conf)
        say(f"install: user cooptraj (uid {self.uid}, gid {self.gid}), /var/lib/cooptraj 0750, "
            f"/etc/cooptraj/edge_agent.yaml and server.yaml")
        # The agent instance, as the unit's header says: its config copied from the template, the source set.
        shutil.copy(os.path.join(SOURCE, "deploy", "demo", "slice", "cav1.csv"),
                    system.path("/var/lib/cooptraj/cav1.csv"))
        with open(system.path("/etc/cooptraj/edge_agent.yaml")) as f:
            text = f.read()
        for old, new in (("  path: ../demo/slice/cav1.csv", "  path: /var/lib/cooptraj/cav1.csv"),
                         ("  loop: false ", "  loop: true  ")):
            self.assertEqual(text.count(old), 1, old)
            text = text.replace(old, new)
        with open(system.path("/etc/cooptraj/cav1.yaml"), "w") as f:
            f.write(text)
        say("agent instance: /etc/cooptraj/cav1.yaml = edge_agent.yaml with source.path /var/lib/cooptraj/cav1.csv "
            "(deploy/demo/slice/cav1.csv), source.loop true")

    def start(self, system):
        system.run("systemctl", "daemon-reload")
        self.main_pid = {}
        for name in (SERVER, AGENT):
            t0 = time.monotonic()
            # Type=notify: `systemctl start` returns once READY=1 came (or the start failed).
            r = system.run("systemctl", "start", name, check=False, timeout=150)
            props = unit(system, name, "ActiveState", "SubState", "Result", "MainPID", "NRestarts", "Type",
                         "StatusText", "WatchdogUSec")
            log = system.run("journalctl", "-u", name, "--no-pager", "-n", "30").stdout
            self.assertEqual(r.returncode, 0, f"{name}: {r.stderr}\n{props}\n{log}")
            self.assertEqual(system.run("systemctl", "is-active", name, check=False).stdout.strip(), "active")
            self.assertEqual([props[k] for k in ("Type", "ActiveState", "SubState", "Result", "NRestarts")],
                             ["notify", "active", "running", "success", "0"], props)
            self.assertNotEqual(props["StatusText"], "", "no STATUS= with READY=1")
            self.main_pid[name] = int(props["MainPID"])
            say(f"start: {name} active after {time.monotonic() - t0:.1f} s: MainPID {props['MainPID']}, "
                f"STATUS '{props['StatusText']}', WatchdogSec {props['WatchdogUSec']}")

    def watch(self, system):
        """2.5 watchdog periods: the same main process, no restart, systemd's watchdog stamp keeps moving."""
        watchdog_us = max(duration_us(unit(system, n, "WatchdogUSec")["WatchdogUSec"]) for n in (SERVER, AGENT))
        self.assertGreater(watchdog_us, 0)
        end = time.monotonic() + 2.5 * watchdog_us / 1e6
        stamps = {n: set() for n in (SERVER, AGENT)}
        while time.monotonic() < end:
            for name in (SERVER, AGENT):
                props = unit(system, name, "ActiveState", "MainPID", "NRestarts", "WatchdogTimestampMonotonic",
                             "WatchdogUSec")
                self.assertEqual((props["ActiveState"], int(props["MainPID"]), props["NRestarts"]),
                                 ("active", self.main_pid[name], "0"), name)
                stamp = int(props["WatchdogTimestampMonotonic"])
                # CLOCK_MONOTONIC is the host's: no time namespace.
                self.assertLess(time.monotonic_ns() // 1000 - stamp, duration_us(props["WatchdogUSec"]), name)
                stamps[name].add(stamp)
            time.sleep(1.0)
        for name in (SERVER, AGENT):
            self.assertGreater(len(stamps[name]), 3, f"{name}: watchdog pings seen by systemd: {len(stamps[name])}")
        log = system.run("journalctl", "--no-pager", "-u", SERVER, "-u", AGENT).stdout
        self.assertNotIn("Watchdog timeout", log)
        say(f"watchdog: {2.5 * watchdog_us / 1e6:.0f} s (2.5 x {watchdog_us / 1e6:.0f} s): same main PIDs, no restart, "
            f"{len(stamps[SERVER])} and {len(stamps[AGENT])} distinct ping stamps (server, agent)")

    def check_journal(self, system):
        expected = {SERVER: ("fusion_server", "listening on fastdds domain 0"),
                    AGENT: ("edge_agent", "loaded /var/lib/cooptraj/cav1.csv: 100 frames")}
        for name, (identifier, text) in expected.items():
            out = system.run("journalctl", "-u", name, "-o", "json", "--no-pager").stdout
            entries = [json.loads(l) for l in out.splitlines() if l.strip()]
            lines = [e for e in entries if e.get("SYSLOG_IDENTIFIER") == identifier]
            found = [e for e in lines if text in str(e.get("MESSAGE"))]
            self.assertTrue(found, f"{name}: {[e.get('MESSAGE') for e in lines]}")
            line = found[0]
            self.assertEqual((line["_TRANSPORT"], line["_UID"], line["_SYSTEMD_UNIT"]),
                             ("stdout", str(self.uid), name))
            say(f"journal: {name}: {len(lines)} lines of {identifier} (stdout, uid {self.uid}), "
                f"e.g. '{line['MESSAGE']}'")

    def check_hardening(self, system):
        own_ns = {ns: os.readlink(system.path(f"/proc/1/ns/{ns}")) for ns in ("mnt", "uts")}
        own_mounts = mount_options(system, 1)
        dialout = int(system.run("getent", "group", "dialout").stdout.split(":")[2])
        probe = self.device_probe(system)
        for name, pid in self.main_pid.items():
            s = status_fields(system, pid)
            caps = {k: int(s[k], 16) for k in ("CapPrm", "CapEff", "CapBnd", "CapAmb")}
            expected_caps = (1 << CAP_NET_RAW) | (1 << CAP_NET_ADMIN) if name == AGENT else 0
            mounts = mount_options(system, pid)

            def inside_service(script):
                return system.run("nsenter", "-t", str(pid), "-m", "sh", "-c", script, check=False)

            with self.subTest(unit=name, check="User, NoNewPrivileges, seccomp filters, UMask"):
                self.assertEqual(s["Uid"].split(), [str(self.uid)] * 4)
                self.assertEqual(s["Gid"].split(), [str(self.gid)] * 4)
                self.assertEqual(s["NoNewPrivs"], "1")
                # Filter mode: SystemCallArchitectures, RestrictAddressFamilies, RestrictNamespaces, ... are filters.
                self.assertEqual(s["Seccomp"], "2")
                self.assertEqual(s["Umask"], "0027")
            with self.subTest(unit=name, check="CapabilityBoundingSet, AmbientCapabilities"):
                self.assertEqual(caps, dict.fromkeys(caps, expected_caps), {k: hex(v) for k, v in caps.items()})
            with self.subTest(unit=name, check="own mount and UTS namespaces (ProtectSystem, ProtectHostname)"):
                for ns, link in own_ns.items():
                    self.assertNotEqual(os.readlink(system.path(f"/proc/{pid}/ns/{ns}")), link, ns)
            with self.subTest(unit=name, check="ProtectSystem=strict, ReadWritePaths=/var/lib/cooptraj"):
                for path in ("/usr", "/etc", "/var/lib/dpkg"):
                    r = inside_service(f"touch {path}/cooptraj-probe")
                    self.assertIn("Read-only file system", r.stderr, path)  # even as root: a read-only mount
                r = inside_service("touch /var/lib/cooptraj/probe && rm /var/lib/cooptraj/probe")
                self.assertEqual(r.returncode, 0, r.stderr)
            with self.subTest(unit=name, check="PrivateTmp, ProtectHome"):
                with open(system.path("/tmp/cooptraj-probe"), "w"):
                    pass
                r = inside_service("test ! -e /tmp/cooptraj-probe && stat -c %a /home /root")
                os.remove(system.path("/tmp/cooptraj-probe"))
                self.assertEqual(r.stdout.split(), ["0", "0"], r.stderr)  # systemd's inaccessible folder
            with self.subTest(unit=name, check="ProtectKernelTunables, ProtectKernelLogs, ProtectControlGroups"):
                # /proc/irq, /proc/bus and /sys/fs/cgroup are writable outside the service, /proc/kmsg readable.
                for path in ("/proc/irq", "/proc/bus", "/sys/fs/cgroup", "/proc/sys", "/sys"):
                    if path in own_mounts or os.path.exists(system.path(path)):
                        self.assertIn("ro", mounts.get(path, []), f"{path}: {mounts.get(path)}")
                self.assertIn("rw", own_mounts["/sys/fs/cgroup"])
                self.assertIn("/proc/kmsg", mounts)
            with self.subTest(unit=name, check="device policy"):
                # A process of the service's cgroup opens a character device of a major no driver has: the server's
                # BPF device program (PrivateDevices: DevicePolicy=closed) refuses it (EPERM) before the kernel finds
                # no driver (ENXIO); the agent has no device policy (serial GNSS receivers: /dev/ttyUSB*, /dev/ttyS*).
                props = unit(system, name, "ControlGroup", "DevicePolicy", "DeviceAllow")
                r = system.run("sh", "-c", f'echo $$ > "/sys/fs/cgroup$0/cgroup.procs" && : > {probe}',
                               props["ControlGroup"], check=False)
                if name == SERVER:
                    self.assertEqual(props["DevicePolicy"], "closed")
                    self.assertIn("Operation not permitted", r.stderr, props)
                else:
                    # An empty DeviceAllow= is not shown.
                    self.assertEqual((props["DevicePolicy"], props.get("DeviceAllow", "")), ("auto", ""))
                    self.assertIn("No such device or address", r.stderr, props)
            if name == SERVER:
                with self.subTest(unit=name, check="PrivateDevices"):
                    r = inside_service("test -e /dev/null && test ! -e /dev/console")
                    self.assertEqual(r.returncode, 0, "the service sees the system's /dev/console")
            if name == AGENT:
                with self.subTest(unit=name, check="SupplementaryGroups=dialout, Nice=-5"):
                    self.assertIn(str(dialout), s["Groups"].split())
                    with open(system.path(f"/proc/{pid}/stat")) as f:
                        self.assertEqual(int(f.read().rsplit(")", 1)[1].split()[16]), -5)
                self.check_rtprio(system, pid)
                self.check_can(system)
            with self.subTest(unit=name, check="ProtectKernelModules"):
                modules = [p for p in ("/usr/lib/modules", "/lib/modules") if os.path.isdir(system.path(p))]
                for path in modules:
                    self.assertIn(path, mounts, "kernel modules visible to the service")
                if not modules and name == AGENT:
                    skip_line("ProtectKernelModules: no /usr/lib/modules on this machine to hide (only the dropped "
                              "CAP_SYS_MODULE and the module system calls' seccomp filter apply)")
            say(f"hardening: {name} (pid {pid}): uid {self.uid}, NoNewPrivs 1, Seccomp 2 ({s['Seccomp_filters']} "
                f"filters), CapEff/CapBnd/CapAmb {expected_caps:#x}, umask {s['Umask']}, own mount and UTS namespaces, "
                f"/usr /etc /var/lib/dpkg read-only, /var/lib/cooptraj writable, own /tmp, /home and /root hidden, "
                f"/proc/irq /proc/bus /sys/fs/cgroup read-only, /proc/kmsg hidden"
                + (", device policy closed (an unlisted device: EPERM), no /dev/console" if name == SERVER else
                   ", no device policy (serial GNSS), group dialout, nice -5"))
        skip_line("the seccomp filters' rules (SystemCallArchitectures, RestrictAddressFamilies, RestrictNamespaces, "
                  "RestrictRealtime, RestrictSUIDSGID, LockPersonality, the system calls of ProtectClock and "
                  "ProtectKernelModules) are not probed one by one: only that the main processes run under seccomp")

    def device_probe(self, system):
        """A character device node of a major no driver has (local use, 240..254): opening it outside gives ENXIO."""
        with open("/proc/devices") as f:
            taken = {int(l.split()[0]) for l in f.read().split("Block devices:")[0].splitlines()[1:] if l.strip()}
        major = min(set(range(240, 255)) - taken)
        probe = "/dev/cooptraj-probe"
        system.run("mknod", "-m", "600", probe, "c", str(major), "0")
        r = system.run("sh", "-c", f": > {probe}", check=False)
        self.assertIn("No such device or address", r.stderr)  # no policy outside the services
        return probe

    def check_rtprio(self, system, pid):
        """LimitRTPRIO=50: systemd raises the hard limit only with CAP_SYS_RESOURCE, else keeps the closest."""
        with open(system.path(f"/proc/{pid}/limits")) as f:
            limit = [l.split()[3:5] for l in f if l.startswith("Max realtime priority")][0]
        if limit == ["50", "50"]:
            say(f"hardening: {AGENT}: LimitRTPRIO 50")
            return
        with open("/proc/self/status") as f:
            bounding = int([l for l in f if l.startswith("CapBnd:")][0].split()[1], 16)
        with open("/proc/self/limits") as f:
            hard = [l.split()[4] for l in f if l.startswith("Max realtime priority")][0]
        if not bounding & (1 << CAP_SYS_RESOURCE) and hard != "unlimited" and int(hard) < 50:
            skip_line(f"LimitRTPRIO=50 not in force ({AGENT}: soft/hard {'/'.join(limit)}): this machine's "
                      f"processes have no CAP_SYS_RESOURCE (bounding set {bounding:#x}) and a hard RLIMIT_RTPRIO of "
                      f"{hard}, so systemd can only keep the closest limit")
            return
        self.fail(f"LimitRTPRIO=50 not in force: {limit}")

    def check_can(self, system):
        """The agent's ExecStartPre brings can0 up as root, its failure allowed ('-+'): the test's network has none."""
        log = system.run("journalctl", "-u", AGENT, "--no-pager", "-o", "cat").stdout
        self.assertIn('Cannot find device "can0"', log)
        with open("/proc/net/protocols") as f:
            kernel = "" if "CAN" in f.read() else " (nor AF_CAN in this kernel)"
        skip_line(f"CAN: no can0 in the test's network namespace{kernel}: the agent's ExecStartPre "
                  "'ip link set can0 up' failed, as the unit allows, and the agent started without CAN")

    def ended_cleanly(self, system, name, cursor, pid):
        """The main process exited with status 0 (SIGTERM handled) and systemd took it as success.

        The unit is unloaded once inactive (nothing refers to it), so `systemctl show` forgets its
        ExecMainStatus: the manager's journal keeps it (its debug level, raised by the caller).
        """
        out = system.run("journalctl", "-u", name, f"--after-cursor={cursor}", "-o", "json", "--no-pager").stdout
        entries = [json.loads(l) for l in out.splitlines() if l.strip()]
        manager = [str(e.get("MESSAGE")) for e in entries if e.get("_PID") == "1"]
        exits = [e for e in entries
                 if e.get("MESSAGE_ID") == PROCESS_EXIT and "Main process" in str(e.get("MESSAGE"))]
        self.assertEqual([(e.get("EXIT_CODE"), e.get("EXIT_STATUS")) for e in exits], [("exited", "0")], manager)
        self.assertIn(f"{name}: Deactivated successfully.", manager)
        for bad in ("timed out", "Failed with result", "Killing process"):
            self.assertFalse([m for m in manager if bad in m], manager)
        self.assertFalse(os.path.exists(system.path(f"/proc/{pid}")), f"{name}: main process {pid} still there")
        return [str(e.get("MESSAGE")) for e in entries if e.get("_PID") == str(pid)]

    def debug_manager(self, system):
        """The manager logs a clean main-process exit at debug level: raised until the returned undo."""
        level = system.run("systemctl", "log-level").stdout.strip()
        system.run("systemctl", "log-level", "debug")
        return lambda: system.run("systemctl", "log-level", level)

    def stop(self, system):
        undo = self.debug_manager(system)
        for name in (AGENT, SERVER):
            cursor = journal_cursor(system)
            t0 = time.monotonic()
            system.run("systemctl", "stop", name, timeout=60)
            took = time.monotonic() - t0
            props = unit(system, name, "ActiveState", "SubState", "MainPID")
            self.assertEqual(props, {"ActiveState": "inactive", "SubState": "dead", "MainPID": "0"})
            last = self.ended_cleanly(system, name, cursor, self.main_pid[name])
            say(f"stop: {name} in {took:.1f} s: inactive (dead), 'Deactivated successfully', main process exited "
                f"with status 0; its last line: '{last[-1] if last else ''}'")
        undo()
        # The server's summary, written on the way out: what it received from the agent over DDS.
        with open(system.path("/var/lib/cooptraj/output/summary.json")) as f:
            summary = json.load(f)
        detections = summary["agents"]["cav1"]["streams"]["detections"]["accepted"]
        self.assertGreater(detections, 0, summary["agents"])
        say(f"server output: /var/lib/cooptraj/output/summary.json: {detections} detection frames of cav1 accepted")

    def purge(self, system):
        for name in (SERVER, AGENT):
            system.run("systemctl", "start", name, timeout=150)
        pids = {n: int(unit(system, n, "MainPID")["MainPID"]) for n in (SERVER, AGENT)}
        undo = self.debug_manager(system)
        cursor = journal_cursor(system)
        system.run("dpkg", "--purge", *PACKAGES)
        for name, pid in pids.items():
            self.ended_cleanly(system, name, cursor, pid)  # stopped by prerm
        undo()
        units = system.run("systemctl", "list-units", "--all", "--plain", "--no-legend", "cooptraj-*.service").stdout
        self.assertEqual(units.strip(), "", "units still loaded after the purge (postrm daemon-reload)")
        status = system.run("dpkg-query", "-W", "-f", "${Package} ${db:Status-Abbrev}\\n", *PACKAGES,
                            check=False).stdout
        for package in PACKAGES:
            self.assertNotRegex(status, f"(?m)^{package} i", package)
        for path in ("/usr/bin/edge_agent", "/usr/bin/fusion_server", "/etc/cooptraj/server.yaml",
                     "/etc/cooptraj/edge_agent.yaml", "/usr/lib/systemd/system/cooptraj-fusion-server.service"):
            self.assertFalse(os.path.exists(system.path(path)), path)
        # What the user made stays: the instance config, the user, the state folder (deploy/debian/postrm).
        self.assertTrue(os.path.exists(system.path("/etc/cooptraj/cav1.yaml")))
        self.assertTrue(os.path.isdir(system.path("/var/lib/cooptraj/output")))
        self.assertEqual(system.run("getent", "passwd", "cooptraj", check=False).returncode, 0)
        say("purge: dpkg --purge stopped both running services (prerm; 'Deactivated successfully'), the units are "
            "unloaded, programs and conffiles gone; cav1.yaml, /var/lib/cooptraj and the user stay")


def mount_options(system, pid):
    """Mount point -> its mount options, as the process sees them."""
    mounts = {}
    with open(system.path(f"/proc/{pid}/mountinfo")) as f:
        for line in f:
            fields = line.split()
            mounts[fields[4]] = fields[5].split(",")
    return mounts


def journal_cursor(system):
    out = system.run("journalctl", "-n", "0", "--show-cursor", "--no-pager").stdout
    return [l for l in out.splitlines() if l.startswith("-- cursor: ")][0][len("-- cursor: "):]


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
