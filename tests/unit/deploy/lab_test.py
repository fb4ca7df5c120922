#!/usr/bin/python3
"""Tests of deploy/lab: manifest validation (clear errors, exit 2), the exact command lines it
runs on a local / network-namespace / ssh host (--dry-run), process management (start, status,
stop with the SIGKILL escalation, a service that dies at once) with stand-in executables, and the
systemd units and env files it renders (checked by systemd-analyze verify when installed)."""

import os
import shlex
import shutil
import subprocess
import tempfile
import textwrap
import time
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
LAB = ROOT / "deploy" / "lab"
LABS = ROOT / "deploy" / "labs"


def lab(*args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([str(LAB), *map(str, args)], capture_output=True, text=True, env=e,
                          timeout=60)


class Tmp(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="roachlab-labtest-"))

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def manifest(self, text, name="m.toml"):
        p = self.dir / name
        p.write_text(textwrap.dedent(text))
        return p


MINIMAL = """
[lab]
name = "t"
domain = 96
transport = "udp"
[hosts.a]
address = "10.0.0.1"
[hosts.a.services.sim]
flags = ["--seed", "3"]
"""


class Validation(Tmp):
    def expect_error(self, text, *needles, args=("check",)):
        r = lab(self.manifest(text), *args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        for n in needles:
            self.assertIn(n, r.stderr)
        self.assertNotIn("Traceback", r.stderr)

    def test_minimal_is_valid(self):
        r = lab(self.manifest(MINIMAL), "check")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("--host-name a --seed 3", r.stdout)
        self.assertIn("ROACHLAB_DOMAIN=96 ROACHLAB_TRANSPORT=udp", r.stdout)

    def test_unknown_service(self):
        self.expect_error(MINIMAL.replace("services.sim", "services.plannr"),
                          "unknown service 'plannr'", "planner")

    def test_unknown_host_selected(self):
        self.expect_error(MINIMAL, "no host 'z'", args=("status", "--host", "z"))

    def test_unknown_service_selected(self):
        self.expect_error(MINIMAL, "unknown service 'foo'", args=("stop", "--service", "foo"))

    def test_bad_domain(self):
        for d in ("300", "-1", '"x"', "1.5"):
            self.expect_error(MINIMAL.replace("domain = 96", f"domain = {d}"),
                              "domain must be an integer 0..232")

    def test_missing_domain(self):
        self.expect_error(MINIMAL.replace("domain = 96\n", ""), "domain must be")

    def test_bad_transport_and_discovery(self):
        self.expect_error(MINIMAL.replace('"udp"', '"tcp"'), "transport 'tcp'")
        self.expect_error(MINIMAL.replace('transport = "udp"',
                                          'transport = "udp"\ndiscovery = "gossip"'),
                          "discovery 'gossip'")

    def test_server_needs_a_known_host(self):
        text = MINIMAL.replace('transport = "udp"', 'transport = "udp"\ndiscovery = "server"')
        self.expect_error(text, "needs [lab.discovery_server]")
        self.expect_error(text.replace("[hosts.a]\n", '[lab.discovery_server]\nhost = "q"\n'
                                       "port = 11811\n[hosts.a]\n"), "host 'q' is not one of")

    def test_typo_key(self):
        self.expect_error(MINIMAL.replace("flags =", "flgs ="), "unknown key(s) flgs")
        self.expect_error(MINIMAL.replace("address =", "adress ="), "unknown key(s) adress")

    def test_bad_address_and_reach(self):
        self.expect_error(MINIMAL.replace("10.0.0.1", "10.0.0"), "IPv4 address")
        self.expect_error(MINIMAL.replace('address = "10.0.0.1"',
                                          'address = "10.0.0.1"\nreach = "telnet x"'),
                          "reach must be")
        self.expect_error(MINIMAL.replace('address = "10.0.0.1"',
                                          'address = "10.0.0.1"\nreach = "ssh u@h"'),
                          "needs root")

    def test_lab_wide_flags_rejected_per_service(self):
        self.expect_error(MINIMAL.replace('"--seed", "3"', '"--domain", "3"'),
                          "--domain is set for the whole lab")

    def test_placeholders_and_env(self):
        self.expect_error(MINIMAL.replace('"3"', '"{nope}"'), "unknown placeholder {nope}")
        self.expect_error(MINIMAL.replace('"3"', '"{address:zz}"'), "{address:zz} names no host")
        self.expect_error(MINIMAL.replace('"3"', '"${ROACHLAB_LABTEST_UNSET}"'),
                          "ROACHLAB_LABTEST_UNSET is not set")
        r = lab(self.manifest(MINIMAL.replace('"3"', '"${ROACHLAB_LABTEST_X:-7}{address:a}"')),
                "check")
        self.assertIn("--seed 710.0.0.1", r.stdout)
        r = lab(self.manifest(MINIMAL.replace('"3"', '"${ROACHLAB_LABTEST_X:-7}"')), "check",
                env={"ROACHLAB_LABTEST_X": "9"})
        self.assertIn("--seed 9", r.stdout)

    def test_not_toml_and_missing_file(self):
        self.expect_error("[lab\nname=", "not valid TOML")
        r = lab(self.dir / "absent.toml", "check")
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot read manifest", r.stderr)

    def test_shipped_manifests_are_valid(self):
        for m in sorted(LABS.glob("*.toml")):
            r = lab(m, "check")
            self.assertEqual(r.returncode, 0, f"{m}: {r.stderr}")

    def test_help(self):
        r = subprocess.run([str(LAB), "--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0)
        self.assertIn("systemd-units", r.stdout)


def dry_run(manifest, *args, env=None):
    """[(host line, argv)] of the commands deploy/lab would run."""
    r = lab(manifest, *args, "--dry-run", env=env)
    assert r.returncode == 0, r.stderr
    out, lines = [], r.stdout.split("\n")
    i = 0
    while i < len(lines):
        if lines[i].startswith("# on "):
            # The command is everything up to the next "# on" line (quoted scripts span lines).
            j = i + 1
            while j < len(lines) and not lines[j].startswith("# on "):
                j += 1
            out.append((lines[i], shlex.split("\n".join(lines[i + 1:j]))))
            i = j
        else:
            i += 1
    return out


class CommandLines(unittest.TestCase):
    def test_netns_server_start_order_and_environment(self):
        env = {"ROACHLAB_MH_DISCOVERY": "server", "ROACHLAB_MH_SUFFIX": "-77",
               "ROACHLAB_MH_BUILD": "/b"}
        runs = dry_run(LABS / "sim-three-netns.toml", "start", env=env)
        self.assertEqual([h for h, _ in runs][:2],
                         ["# on a (netns roachlab-mh-a-77):", "# on a (netns roachlab-mh-a-77):"])
        self.assertEqual([h.split()[2] for h, _ in runs], ["a", "a", "b", "c"])
        argv = runs[0][1]
        self.assertEqual(argv[:5], ["ip", "netns", "exec", "roachlab-mh-a-77", "sh"])
        self.assertIn("fast-discovery-server -i 0 -l 10.77.0.1 -p 11811", argv[6])
        self.assertNotIn("ROS_DISCOVERY_SERVER", argv[6])  # the server is no client
        script_a = runs[1][1][6]
        order = [script_a.index(f"/b/services/{s}/{s} ") for s in ("sim", "radio_gateway",
                                                                    "mocap")]
        self.assertEqual(order, sorted(order))
        for _, argv in runs[1:]:
            self.assertIn("ROS_DISCOVERY_SERVER=10.77.0.1:11811", argv[6])
            self.assertIn("ROACHLAB_DOMAIN=95 ROACHLAB_TRANSPORT=udp", argv[6])
        self.assertIn("--host-name c --planner mppi", runs[3][1][6])

    def test_multicast_has_no_server(self):
        runs = dry_run(LABS / "sim-three-netns.toml", "start")
        self.assertEqual(len(runs), 3)
        self.assertTrue(all("ROS_DISCOVERY_SERVER" not in a[6] and "fast-discovery" not in a[6]
                            for _, a in runs))

    def test_stop_is_reverse_order_with_grace(self):
        runs = dry_run(LABS / "sim-three-netns.toml", "stop", "--host", "a")
        script = runs[0][1][6]
        idx = [script.index(f"a/{s}: stopped") for s in ("mocap", "radio_gateway", "sim")]
        self.assertEqual(idx, sorted(idx))
        self.assertIn("kill -TERM", script)
        self.assertIn("-lt 50 ]", script)  # stop_grace_s = 5 in 0.1 s ticks
        self.assertIn("kill -KILL", script)

    def test_ssh_command_line(self):
        runs = dry_run(LABS / "real-lab.example.toml", "start", "--service", "mocap")
        self.assertEqual(len(runs), 1)
        argv = runs[0][1]
        self.assertEqual(argv[:6], ["ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=5",
                                    "roach@192.168.1.20"])
        self.assertEqual(len(argv), 7)  # one remote command string, run by the remote shell
        remote = shlex.split(argv[6])
        self.assertEqual(remote[:2], ["sh", "-c"])
        script = remote[2]
        self.assertIn("/home/roach/roachlab/build/services/mocap/mocap --host-name radio "
                      "--security /var/lib/roachlab/sec/identities/mocap@radio "
                      "--server 192.168.1.10 --multicast --interface 192.168.1.20", script)
        self.assertIn("mkdir -p /var/tmp/roachlab/roach-lab/radio", script)
        self.assertNotIn("radio_gateway", script)

    def test_status_asks_the_dds_view(self):
        runs = dry_run(LABS / "real-lab.example.toml", "status", "--host", "laptop")
        self.assertEqual(len(runs), 2)
        self.assertIn("/home/roach/roachlab/build/services/roachlab/roachlab", runs[1][1][6])
        self.assertIn("ROACHLAB_DOMAIN=7", runs[1][1][6])

    def test_local_is_plain_sh(self):
        runs = dry_run(LABS / "sim-one-host.toml", "logs", "--service", "planner")
        self.assertEqual(runs[0][1][:2], ["sh", "-c"])
        self.assertIn("sim-one-host/lab/planner.log", runs[0][1][2])


class Processes(Tmp):
    """Start / status / stop for real, with stand-in executables in place of the services (what is
    tested is deploy/lab's process handling; the services themselves run in the system tests)."""

    def fake(self, name, body):
        p = self.dir / "build" / "services" / name / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("#!/bin/sh\n" + body + "\n")
        p.chmod(0o755)

    def test_start_status_stop(self):
        self.fake("sim", 'echo "sim args: $*"; echo "domain $ROACHLAB_DOMAIN"; '
                  'touch "$4.ready"; exec sleep 60')
        self.fake("mocap", "trap '' TERM; while :; do sleep 0.1; done")  # ignores SIGTERM
        self.fake("planner", "echo 'planner: error: bad model' >&2; exit 1")
        m = self.manifest(f"""
            [lab]
            name = "p"
            domain = 97
            transport = "loopback"
            run_dir = "{self.dir}/run"
            stop_grace_s = 0.5
            [hosts.h]
            address = "127.0.0.1"
            build = "{self.dir}/build"
            [hosts.h.services.sim]
            flags = ["--radio-link", "{{run}}/radio0"]
            ready_file = "{{run}}/radio0.ready"
            [hosts.h.services.mocap]
            [hosts.h.services.planner]
        """)
        run = self.dir / "run" / "p" / "h"
        r = lab(m, "start", "--service", "sim", "--service", "mocap")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("h/sim: started", r.stdout)
        sim_pid = int((run / "sim.pid").read_text())
        os.kill(sim_pid, 0)
        log = (run / "sim.log").read_text()
        self.assertIn(f"sim args: --host-name h --radio-link {run}/radio0 --log-level info", log)
        self.assertIn("domain 97", log)
        r = lab(m, "start", "--service", "sim")
        self.assertIn("already running", r.stdout)
        self.assertEqual(int((run / "sim.pid").read_text()), sim_pid)

        r = lab(m, "start", "--service", "planner")
        self.assertEqual(r.returncode, 1)
        self.assertIn("h/planner: exited at once", r.stdout)
        self.assertIn("bad model", r.stdout)

        r = lab(m, "status", "--no-dds")
        self.assertEqual(r.returncode, 1)  # the planner is dead
        self.assertIn("h/sim: running", r.stdout)
        self.assertIn("h/mocap: running", r.stdout)
        self.assertIn("h/planner: dead (last log line: planner: error: bad model)", r.stdout)

        t0 = time.monotonic()
        r = lab(m, "stop")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("h/sim: stopped", r.stdout)
        self.assertIn("h/mocap: killed (still running 0.5 s after SIGTERM)", r.stdout)
        self.assertIn("h/planner: was not running (dead)", r.stdout)
        self.assertLess(time.monotonic() - t0, 5)
        self.assertLess(r.stdout.index("h/mocap"), r.stdout.index("h/sim"))  # reverse order
        self.assertFalse((run / "sim.pid").exists())
        r = lab(m, "status", "--no-dds")
        self.assertIn("h/sim: stopped", r.stdout)

    def test_a_dead_gateway_is_back_within_a_second(self):
        # The stand-in records every start; one that ignores SIGTERM checks the KILL escalation.
        self.fake("radio_gateway", f'echo "$$" >>"{self.dir}/starts"; exec sleep 60')
        self.fake("mocap", f'echo "$$" >>"{self.dir}/mocap_starts"; exec sleep 60')
        m = self.manifest(f"""
            [lab]
            name = "r"
            domain = 97
            transport = "loopback"
            run_dir = "{self.dir}/run"
            stop_grace_s = 1
            [hosts.h]
            address = "127.0.0.1"
            build = "{self.dir}/build"
            [hosts.h.services.radio_gateway]
            [hosts.h.services.mocap]
        """)
        run = self.dir / "run" / "r" / "h"
        r = lab(m, "start")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        starts = lambda f="starts": [int(x) for x in (self.dir / f).read_text().split()]
        for _ in range(50):
            if (self.dir / "starts").exists() and (self.dir / "mocap_starts").exists():
                break
            time.sleep(0.05)
        first = starts()[0]
        self.assertEqual(int((run / "radio_gateway.child.pid").read_text()), first)
        gaps = []
        for kill in range(3):
            os.kill(starts()[-1], 9)
            t0 = time.monotonic()
            while len(starts()) < kill + 2 and time.monotonic() - t0 < 3:
                time.sleep(0.02)
            gaps.append(time.monotonic() - t0)
        self.assertEqual(len(starts()), 4, gaps)
        self.assertLess(max(gaps), 1.0, gaps)
        self.assertIn("supervise: radio_gateway", (run / "radio_gateway.log").read_text())
        r = lab(m, "status", "--no-dds")
        self.assertIn("h/radio_gateway: running", r.stdout)
        # mocap is not supervised by default: a killed one stays dead.
        os.kill(starts("mocap_starts")[0], 9)
        time.sleep(1.2)
        self.assertEqual(len(starts("mocap_starts")), 1)
        last = starts()[-1]
        r = lab(m, "stop")
        self.assertIn("h/radio_gateway: stopped", r.stdout)
        time.sleep(0.7)
        self.assertEqual(len(starts()), 4, "the gateway was started again after stop")
        with self.assertRaises(ProcessLookupError):
            os.kill(last, 0)

    def test_missing_binary(self):
        m = self.manifest(MINIMAL.replace('address = "10.0.0.1"',
                                          f'address = "10.0.0.1"\nbuild = "{self.dir}/none"\n'
                                          f'run_dir = "{self.dir}/run"'))
        r = lab(m, "start")
        self.assertEqual(r.returncode, 1)
        self.assertIn("not found (build it", r.stdout)


class Systemd(Tmp):
    def test_units_and_env_files(self):
        for s in ("sim", "radio_gateway", "mocap", "vision_features", "planner"):
            p = self.dir / "build" / "services" / s / s
            p.parent.mkdir(parents=True)
            p.write_text("#!/bin/sh\n")
            p.chmod(0o755)
        out = self.dir / "units"
        env = {"ROACHLAB_MH_DISCOVERY": "server", "ROACHLAB_MH_BUILD": str(self.dir / "build")}
        r = lab(LABS / "sim-three-netns.toml", "systemd-units", "--out", out, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        unit = (out / "a" / "roachlab@.service").read_text()
        for line in ("After=network-online.target roachlab-discovery-server.service",
                     "Wants=network-online.target", "EnvironmentFile=/etc/roachlab/%i.env",
                     f"ExecStart={self.dir}/build/services/%i/%i $ROACHLAB_ARGS",
                     "Restart=on-failure", "RestartSec=500ms", "TimeoutStopSec=5"):
            self.assertIn(line, unit)
        self.assertNotIn("discovery-server", (out / "b" / "roachlab@.service").read_text())
        env_sim = (out / "a" / "env" / "sim.env").read_text().splitlines()
        self.assertIn("ROACHLAB_DOMAIN=95", env_sim)
        self.assertIn("ROACHLAB_TRANSPORT=udp", env_sim)
        self.assertIn("ROS_DISCOVERY_SERVER=10.77.0.1:11811", env_sim)
        self.assertIn("ROACHLAB_RUN_DIR=/var/tmp/roachlab/sim-three-netns/a", env_sim)
        args = [x for x in env_sim if x.startswith("ROACHLAB_ARGS=")][0]
        self.assertTrue(args.startswith('ROACHLAB_ARGS="--host-name a --seed 2 '))
        self.assertIn("--radio-link /var/tmp/roachlab/sim-three-netns/a/radio0", args)
        server = (out / "a" / "roachlab-discovery-server.service").read_text()
        self.assertIn("ExecStart=/usr/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811",
                      server)
        self.assertEqual(sorted(p.name for p in (out / "c" / "env").iterdir()), ["planner.env"])
        self.assertIn("systemctl enable --now roachlab@planner", (out / "c" / "README").read_text())
        if shutil.which("systemd-analyze"):
            # verify an instance of the template (it checks syntax and that ExecStart exists)
            for h, s in (("a", "sim"), ("b", "vision_features"), ("c", "planner")):
                inst = self.dir / f"roachlab@{s}.service"
                inst.write_text((out / h / "roachlab@.service").read_text())
                v = subprocess.run(["systemd-analyze", "verify", "--man=no", str(inst)],
                                   capture_output=True, text=True)
                self.assertEqual(v.returncode, 0, v.stdout + v.stderr)
                inst.unlink()

    def test_arguments_with_spaces_are_refused(self):
        m = self.manifest(MINIMAL.replace('"3"', '"a b"'))
        r = lab(m, "systemd-units", "--out", self.dir / "u")
        self.assertEqual(r.returncode, 2)
        self.assertIn("plain words", r.stderr)


class Security(Tmp):
    """[lab] security = DIR: every service gets its own bundle, status the host's monitor
    identity; security-init makes them (dry run here; the real one runs in the multi-host test)."""

    def secured(self, extra=""):
        return self.manifest(MINIMAL.replace('transport = "udp"',
                                             f'transport = "udp"\nsecurity = "{self.dir}/sec"\n'
                                             + extra) +
                             '[hosts.a.services.planner]\nflags = ["--planner", "diff"]\n')

    def test_every_service_gets_its_bundle(self):
        runs = dry_run(self.secured(), "start")
        script = runs[0][1][-1]
        self.assertIn(f"/services/sim/sim --host-name a --security {self.dir}/sec/identities/"
                      "sim@a --seed 3", script)
        self.assertIn(f"--security {self.dir}/sec/identities/planner@a --planner diff", script)
        status = dry_run(self.secured(), "status")
        self.assertIn(f"--security {self.dir}/sec/identities/monitor@a status", status[1][1][-1])
        r = lab(self.secured(), "check")
        self.assertIn(f"security {self.dir}/sec", r.stdout)
        self.assertIn("security off", lab(self.manifest(MINIMAL), "check").stdout)

    def test_security_init_makes_a_bundle_per_service_and_a_monitor(self):
        r = lab(self.secured(), "security-init", "--dry-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = [shlex.split(x) for x in r.stdout.splitlines()]
        self.assertEqual(lines[0][2:5], ["init", f"{self.dir}/sec", "--domains"])
        issued = [(x[4], x[6]) for x in lines[1:]]
        self.assertEqual(issued, [("sim@a", "sim"), ("planner@a", "planner"),
                                  ("monitor@a", "monitor")])

    def test_start_without_bundles_says_what_to_run(self):
        m = self.secured()
        r = lab(m, "start")
        self.assertEqual(r.returncode, 2)
        self.assertIn(f"no security bundle {self.dir}/sec/identities/sim@a", r.stderr)
        self.assertIn("security-init", r.stderr)

    def test_bad_security_settings(self):
        r = lab(self.manifest(MINIMAL.replace('transport = "udp"',
                                              'transport = "udp"\nsecurity = "rel/dir"')),
                "check")
        self.assertEqual(r.returncode, 2)
        self.assertIn("absolute folder path", r.stderr)
        r = lab(self.secured('discovery = "server"\n[lab.discovery_server]\nhost = "a"\n'),
                "check")
        self.assertEqual(r.returncode, 2)
        self.assertIn("security needs discovery = \"multicast\"", r.stderr)
        r = lab(self.manifest(MINIMAL.replace('"--seed", "3"', '"--security", "/x"')), "check")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--security is set for the whole lab", r.stderr)
        r = lab(self.manifest(MINIMAL), "security-init")
        self.assertEqual(r.returncode, 2)
        self.assertIn("needs [lab] security", r.stderr)


if __name__ == "__main__":
    unittest.main()
