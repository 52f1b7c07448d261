#!/usr/bin/env python3
"""Runs an installed systemd unit's ExecStart= the way systemd would, without systemd as PID 1.

Parses the unit file (Environment=, EnvironmentFile=, ExecStart=, WatchdogSec=, TimeoutStartSec=,
TimeoutStopSec=, User=, Group=, SupplementaryGroups=, LimitRTPRIO=, LimitMEMLOCK=, RuntimeDirectory=,
StateDirectory=), gives the process a real NOTIFY_SOCKET (a unix datagram socket created here, SO_PASSCRED so the
sender's pid is checked like NotifyAccess=main does) and WATCHDOG_USEC/WATCHDOG_PID, then requires READY=1 within
TimeoutStartSec and WATCHDOG=1 pings at least every WatchdogSec for --watch seconds, sends SIGTERM and requires a
clean exit within TimeoutStopSec.

Two ways to find the installed files:
  --root DIR     DIR is a complete root file system with the package installed (clean-root test): the process
                 is chrooted into DIR and runs as the unit's User=/Group=.
  --prefix DIR   DIR is a DESTDIR staging tree (CTest): absolute paths in the command line that exist under DIR
                 are redirected there; the process runs as the invoking user on the host.
Exit status 0 = pass; failures print what was expected and what arrived.
"""
import argparse
import array
import os
import re
import select
import shlex
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

# ---------------------------------------------------------------------------------------------------------------
# unit file parsing (the subset of systemd.syntax(7) our units use: sections, continuation lines, comments,
# repeated keys accumulate, an empty assignment resets)


def parse_unit(path):
    sections = {}
    current = None
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        while line.endswith("\\") and i < len(lines):
            line = line[:-1] + " " + lines[i].strip()
            i += 1
        if not line or line[0] in "#;":
            continue
        if line.startswith("[") and line.endswith("]"):
            current = sections.setdefault(line[1:-1], {})
            continue
        if current is None or "=" not in line:
            raise SystemExit(f"{path}: cannot parse line '{line}'")
        key, value = line.split("=", 1)
        key, value = key.strip(), value.strip()
        if value == "":
            current[key] = []
        else:
            current.setdefault(key, []).append(value)
    return sections


def last(section, key, default=None):
    values = section.get(key) or []
    return values[-1] if values else default


def parse_timespan(text, default_s):
    """systemd.time(7) spans: '5s', '500ms', '1min 30s', plain number = seconds; 'infinity' -> None."""
    if text is None:
        return default_s
    if text == "infinity":
        return None
    units = {"us": 1e-6, "usec": 1e-6, "ms": 1e-3, "msec": 1e-3, "s": 1, "sec": 1, "second": 1, "seconds": 1,
             "m": 60, "min": 60, "minute": 60, "minutes": 60, "h": 3600, "hr": 3600, "hour": 3600, "hours": 3600}
    total = 0.0
    for number, unit in re.findall(r"([0-9.]+)\s*([a-z]*)", text):
        if unit and unit not in units:
            raise SystemExit(f"time span '{text}': unknown unit '{unit}'")
        total += float(number) * units[unit or "s"]
    return total


def _bad(msg):
    raise SystemExit(msg)


def parse_env_assignments(text):
    """Environment= values: space-separated VAR=value words, shell-like quoting."""
    env = {}
    for word in shlex.split(text):
        if "=" not in word:
            raise SystemExit(f"Environment=: '{word}' is not VAR=value")
        k, v = word.split("=", 1)
        env[k] = v
    return env


def read_env_file(path):
    env = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line or line[0] in "#;":
                continue
            env.update(parse_env_assignments(line))
    return env


def expand(word, env):
    """ExecStart= variable expansion: ${VAR} keeps the word whole, $VAR alone as a word splits on spaces."""
    m = re.fullmatch(r"\$([A-Za-z_][A-Za-z0-9_]*)", word)
    if m:
        return env.get(m.group(1), "").split()
    return [re.sub(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}", lambda mm: env.get(mm.group(1), ""), word)]


# ---------------------------------------------------------------------------------------------------------------


def lookup_ids(root, user, group, extra_groups):
    """uid/gid from the root's own /etc/passwd and /etc/group (not the host's)."""
    def table(name):
        rows = {}
        with open(os.path.join(root, "etc", name), encoding="utf-8") as f:
            for line in f:
                parts = line.rstrip("\n").split(":")
                if len(parts) >= 3:
                    rows[parts[0]] = int(parts[2])
        return rows
    passwd, groups = table("passwd"), table("group")
    if user not in passwd:
        raise SystemExit(f"User={user}: not in {root}/etc/passwd (postinst did not create it?)")
    uid = passwd[user]
    gid = groups[group] if group else None
    if group and group not in groups:
        raise SystemExit(f"Group={group}: not in {root}/etc/group")
    if gid is None:
        with open(os.path.join(root, "etc", "passwd"), encoding="utf-8") as f:
            for line in f:
                parts = line.split(":")
                if parts[0] == user:
                    gid = int(parts[3])
    extra = []
    for g in extra_groups:
        if g not in groups:
            raise SystemExit(f"SupplementaryGroups={g}: not in {root}/etc/group")
        extra.append(groups[g])
    return uid, gid, extra


def rlimit_value(text):
    import resource
    return resource.RLIM_INFINITY if text == "infinity" else int(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("unit", help="unit file path, relative to --root/--prefix if it starts with /")
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--root", help="root file system with the package installed (chroot)")
    where.add_argument("--prefix", help="DESTDIR staging tree (path redirection, no chroot)")
    ap.add_argument("--env", action="append", default=[],
                    help="VAR=value applied like an EnvironmentFile= line (after the unit's Environment=)")
    ap.add_argument("--watch", type=float, default=None,
                    help="seconds to keep watching WATCHDOG=1 pings after READY (default: 2.5 x WatchdogSec)")
    ap.add_argument("--log", help="write the process's stdout+stderr here")
    ap.add_argument("--expect-udp", type=int, metavar="PORT",
                    help="also require result datagrams on this UDP port (any local address, broadcast included) "
                         "between READY and the end of --watch")
    args = ap.parse_args()
    base = args.root or args.prefix
    unit_path = os.path.join(base, args.unit.lstrip("/")) if args.unit.startswith("/") else args.unit
    unit = parse_unit(unit_path)
    svc = unit.get("Service") or _bad(f"{unit_path}: no [Service] section")

    # Environment: unit Environment=, then EnvironmentFile= (inside the root), then --env (an EnvironmentFile line).
    env = {"PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin", "LANG": "C.UTF-8"}
    for value in svc.get("Environment", []):
        env.update(parse_env_assignments(value))
    for value in svc.get("EnvironmentFile", []):
        optional = value.startswith("-")
        path = os.path.join(base, value.lstrip("-").lstrip("/"))
        if os.path.exists(path):
            env.update(read_env_file(path))
        elif not optional:
            raise SystemExit(f"EnvironmentFile={value}: {path} does not exist")
    for assignment in args.env:
        env.update(parse_env_assignments(assignment))

    exec_start = last(svc, "ExecStart") or _bad(f"{unit_path}: no ExecStart=")
    words = shlex.split(exec_start)
    while words and words[0][:1] in "-@:+!":  # prefixes: the process runs the same for our purposes
        words[0] = words[0][1:]
    argv = [part for w in words for part in expand(w, env)]
    if args.prefix:
        argv = [os.path.join(args.prefix, a.lstrip("/")) if a.startswith("/") and
                os.path.exists(os.path.join(args.prefix, a.lstrip("/"))) else a for a in argv]

    watchdog_s = parse_timespan(last(svc, "WatchdogSec"), 0)
    start_timeout = parse_timespan(last(svc, "TimeoutStartSec"), 90) or 90
    stop_timeout = parse_timespan(last(svc, "TimeoutStopSec"), 90) or 90
    if not watchdog_s:
        raise SystemExit(f"{unit_path}: WatchdogSec= is not set: nothing to check the daemon's pings against")
    watch = args.watch if args.watch is not None else 2.5 * watchdog_s

    tmp = tempfile.mkdtemp(prefix="run-unit-")
    # The notify socket must be reachable from inside the chroot: put it in the root's /run.
    sock_dir = os.path.join(args.root, "run") if args.root else tmp
    os.makedirs(sock_dir, exist_ok=True)
    sock_path = os.path.join(sock_dir, f"notify-{os.getpid()}.sock")
    notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    notify.bind(sock_path)
    os.chmod(sock_path, 0o777)  # the service user must be able to send
    notify.setsockopt(socket.SOL_SOCKET, socket.SO_PASSCRED, 1)
    env["NOTIFY_SOCKET"] = "/run/" + os.path.basename(sock_path) if args.root else sock_path
    env["WATCHDOG_USEC"] = str(int(watchdog_s * 1e6))

    results = None
    if args.expect_udp:
        results = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        results.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        results.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        results.bind(("", args.expect_udp))
        results.setblocking(False)
    datagrams = 0

    def drain_results():
        nonlocal datagrams
        while results is not None:
            try:
                results.recv(65536)
            except BlockingIOError:
                return
            if ready_at is not None:
                datagrams += 1

    preexec = None
    if args.root:
        user, group = last(svc, "User"), last(svc, "Group")
        extra = [g for v in svc.get("SupplementaryGroups", []) for g in v.split()]
        uid, gid, extra_gids = lookup_ids(args.root, user, group, extra) if user else (None, None, [])
        # Set here (the child inherits them). Raising a hard limit needs CAP_SYS_RESOURCE, which a container may
        # not grant: then the soft limit goes as high as the hard one allows and the difference is reported.
        import resource
        for key, res in (("LimitRTPRIO", resource.RLIMIT_RTPRIO), ("LimitMEMLOCK", resource.RLIMIT_MEMLOCK)):
            if last(svc, key):
                v = rlimit_value(last(svc, key))
                try:
                    resource.setrlimit(res, (v, v))
                except (ValueError, OSError):
                    hard = resource.getrlimit(res)[1]
                    soft = hard if v == resource.RLIM_INFINITY else min(v, hard)
                    resource.setrlimit(res, (soft, hard))
                    print(f"run-unit: note: {key}={last(svc, key)} not settable here (no CAP_SYS_RESOURCE); "
                          f"running with {soft}", flush=True)
        # systemd creates these before starting the process, owned by User=.
        for key, parent in (("RuntimeDirectory", "run"), ("StateDirectory", "var/lib")):
            for d in (w for v in svc.get(key, []) for w in v.split()):
                path = os.path.join(args.root, parent, d)
                os.makedirs(path, exist_ok=True)
                if uid is not None:
                    os.chown(path, uid, gid)
        umask = int(last(svc, "UMask", "0022"), 8)

        def preexec():  # runs in the child between fork and exec
            os.chroot(args.root)
            os.chdir("/")
            os.umask(umask)
            if uid is not None:
                os.setgroups(extra_gids)
                os.setgid(gid)
                os.setuid(uid)

    # WATCHDOG_PID must be the service's own pid: a shell that execs keeps its pid.
    full = ["/bin/sh", "-c", 'WATCHDOG_PID=$$; export WATCHDOG_PID; exec "$@"', "sh"] + argv
    print(f"run-unit: {' '.join(shlex.quote(a) for a in argv)}  (WatchdogSec={watchdog_s}s, "
          f"{'chroot ' + args.root if args.root else 'prefix ' + args.prefix})", flush=True)
    out = open(args.log, "wb") if args.log else None  # None: inherit (the test log shows the daemon's output)
    proc = subprocess.Popen(full, env=env, preexec_fn=preexec, stdout=out, stderr=subprocess.STDOUT if out else None,
                            start_new_session=True)
    failures = []
    t_start = time.monotonic()
    ready_at = None
    pings = []
    statuses = []
    foreign = 0

    def receive(deadline):
        nonlocal foreign
        drain_results()
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return None
        r, _, _ = select.select([notify], [], [], min(remaining, 0.2))
        if not r:
            return []
        data, anc, _, _ = notify.recvmsg(4096, socket.CMSG_SPACE(struct.calcsize("3i")))
        for level, kind, payload in anc:
            if level == socket.SOL_SOCKET and kind == socket.SCM_CREDENTIALS:
                pid = struct.unpack("3i", payload[:12])[0]
                if pid != proc.pid:
                    foreign += 1  # NotifyAccess=main would drop it
                    return []
        return data.decode("utf-8", "replace").split("\n")

    try:
        deadline = t_start + start_timeout
        while ready_at is None:
            if proc.poll() is not None:
                failures.append(f"exited with status {proc.returncode} before READY=1")
                break
            msgs = receive(deadline)
            if msgs is None:
                failures.append(f"no READY=1 within TimeoutStartSec={start_timeout}s")
                break
            for m in msgs:
                if m == "READY=1":
                    ready_at = time.monotonic()
                    print(f"run-unit: READY=1 after {ready_at - t_start:.2f}s", flush=True)
                elif m.startswith("STATUS="):
                    statuses.append(m[7:])
                elif m == "WATCHDOG=1":
                    pings.append(time.monotonic())
        if ready_at is not None:
            end = ready_at + watch
            while time.monotonic() < end:
                if proc.poll() is not None:
                    failures.append(f"exited with status {proc.returncode} {time.monotonic() - ready_at:.1f}s after READY")
                    break
                for m in receive(end) or []:
                    if m == "WATCHDOG=1":
                        pings.append(time.monotonic())
                    elif m.startswith("STATUS="):
                        statuses.append(m[7:])
            after = [p for p in pings if p >= ready_at]
            edges = [ready_at] + after + [min(end, time.monotonic())]
            worst = max(b - a for a, b in zip(edges, edges[1:]))
            print(f"run-unit: {len(after)} WATCHDOG=1 in {watch:.1f}s after READY, longest gap {worst:.2f}s "
                  f"(WatchdogSec={watchdog_s}s)", flush=True)
            if not after:
                failures.append("no WATCHDOG=1 after READY=1")
            elif worst >= watchdog_s:
                failures.append(f"watchdog gap {worst:.2f}s >= WatchdogSec={watchdog_s}s: systemd would kill it")
        if results is not None:
            drain_results()
            print(f"run-unit: {datagrams} result datagram(s) on UDP port {args.expect_udp} after READY", flush=True)
            if ready_at is not None and datagrams == 0:
                failures.append(f"no result datagram on UDP port {args.expect_udp} within {watch:.1f}s after READY")
        if foreign:
            failures.append(f"{foreign} notify message(s) from a pid other than the main process (NotifyAccess=main)")
        if statuses:
            print(f"run-unit: last STATUS={statuses[-1]}", flush=True)
    finally:
        if proc.poll() is None:
            t_stop = time.monotonic()
            os.kill(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=stop_timeout)
                print(f"run-unit: SIGTERM -> exit {proc.returncode} in {time.monotonic() - t_stop:.2f}s", flush=True)
                if proc.returncode != 0 and not failures:
                    failures.append(f"exit status {proc.returncode} after SIGTERM (expected 0)")
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                failures.append(f"did not exit within TimeoutStopSec={stop_timeout}s after SIGTERM")
        notify.close()
        os.unlink(sock_path)
    for f in failures:
        print(f"run-unit: FAIL: {f}", file=sys.stderr)
    if args.log and failures:
        with open(args.log, "rb") as f:
            tail = f.read()[-4000:].decode("utf-8", "replace")
        print(f"run-unit: last output of the process:\n{tail}", file=sys.stderr)
    print("run-unit: PASS" if not failures else "run-unit: FAILED", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
