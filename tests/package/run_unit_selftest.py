#!/usr/bin/env python3
"""Self-test of run_unit.py: it must pass a service that follows the protocol and fail each way one can break it
(no READY=1, no WATCHDOG=1, pings slower than WatchdogSec, dying after READY, ignoring SIGTERM, notifying from a
child process). Uses tiny stand-in services written here; runs in a few seconds."""
import os
import subprocess
import sys
import tempfile
import textwrap

HERE = os.path.dirname(os.path.abspath(__file__))

SERVICE = textwrap.dedent("""\
    #!/usr/bin/env python3
    import os, signal, socket, subprocess, sys, time
    mode = sys.argv[1]
    signal.signal(signal.SIGTERM, (lambda *a: None) if mode == "ignore-term" else (lambda *a: sys.exit(0)))
    s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    s.connect(os.environ["NOTIFY_SOCKET"])
    assert os.environ["WATCHDOG_PID"] == str(os.getpid())
    period = int(os.environ["WATCHDOG_USEC"]) / 2e6
    if mode == "child-notify":
        subprocess.run(["sh", "-c", "exec python3 -c 'import os,socket; s=socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM); s.connect(os.environ[\\"NOTIFY_SOCKET\\"]); s.send(b\\"READY=1\\")'"])
    elif mode != "no-ready":
        s.send(b"READY=1\\nSTATUS=up")
    if mode == "die":
        time.sleep(0.3); sys.exit(3)
    while True:
        time.sleep(period * (3 if mode == "slow-pings" else 1))
        if mode not in ("no-watchdog",):
            s.send(b"WATCHDOG=1")
""")

UNIT = textwrap.dedent("""\
    [Unit]
    Description=stand-in
    [Service]
    Type=notify
    Environment=MODE=ok "OTHER=a b"
    EnvironmentFile=-/etc/default/standin
    ExecStart=/usr/sbin/standin ${MODE}
    WatchdogSec=1s
    TimeoutStartSec=3s
    TimeoutStopSec=2s
""")


def run(prefix, mode):
    cmd = [sys.executable, os.path.join(HERE, "run_unit.py"), "/lib/systemd/system/standin.service",
           "--prefix", prefix, "--watch", "2.5"]
    if mode != "ok":
        cmd += ["--env", f"MODE={mode}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


def main():
    with tempfile.TemporaryDirectory() as prefix:
        os.makedirs(os.path.join(prefix, "usr/sbin"))
        os.makedirs(os.path.join(prefix, "lib/systemd/system"))
        service = os.path.join(prefix, "usr/sbin/standin")
        with open(service, "w") as f:
            f.write(SERVICE)
        os.chmod(service, 0o755)
        with open(os.path.join(prefix, "lib/systemd/system/standin.service"), "w") as f:
            f.write(UNIT)
        # mode -> (exit status, text the verdict must contain)
        expected = {"ok": (0, "run-unit: PASS"),
                    "no-ready": (1, "no READY=1 within TimeoutStartSec"),
                    "no-watchdog": (1, "no WATCHDOG=1 after READY=1"),
                    "slow-pings": (1, "watchdog gap"),
                    "die": (1, "exited with status 3"),
                    "ignore-term": (1, "did not exit within TimeoutStopSec"),
                    "child-notify": (1, "no READY=1 within TimeoutStartSec")}
        bad = 0
        for mode, (want, text) in expected.items():
            rc, out = run(prefix, mode)
            good = rc == want and text in out
            print(f"selftest {mode:13s} rc={rc} want={want} '{text}' {'ok' if good else 'WRONG'}")
            if not good:
                bad += 1
                print(out)
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
