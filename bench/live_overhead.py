"""What the live Foxglove server costs the simulation: the demo's real-time factor without and
with ``--live`` and a client subscribed to everything it serves.

    .venv/bin/python bench/live_overhead.py [--pairs 2] [--no-record] [--client-nice 19]
        [--out out/bench/live_overhead]

Runs the short demo (lockstep: the simulation is as fast as the machine lets the whole system
run) alternately without and with the server, ``--pairs`` times each. By default both record
the bag, as ``make demo`` does, and ``--live`` then serves from the recorder's process
(h7_viewer.live_recorder_node); with ``--no-record`` neither records and ``--live`` starts the
server node (h7_viewer.foxglove_node). The runs alternate, so that a change of the machine's
load hits both alike. It prints the real-time factors, their
medians and the slowdown ``1 - rtf_live / rtf_off`` as the last line (JSON). With ``--live``
a Foxglove WebSocket client (h7_viewer.ws_client) subscribes to every advertised channel, as
the app with a 3D panel and plots would, and reads (without decoding: the app's work is not
the server's) until the run ends. The machine's load
average is recorded before and after each run: on a shared machine the numbers are only
comparable within a pair. Also the CPU time of every process of the run: the server's share
of it is what it takes from the simulation when the machine is CPU-bound (lockstep), whatever
the other load; and this process's own CPU time (``cpu_s_bench``: the sampler, and in a live
run the client with its receiving thread). ``--client-nice 19`` runs the client at the lowest
priority, so that it takes only CPU time nothing else wants, as an app on another machine
would take none: what remains of the slowdown is the server's.
"""

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _watch(port, proc, counts, client_cpu, nice=0):
    """Subscribe to every channel of the server on ``port`` until ``proc`` ends; the thread's
    CPU time [s] goes to ``client_cpu["s"]``. ``nice`` > 0 lowers this thread's priority (Linux
    schedules threads as tasks), as a client on another machine would take none of this one's
    CPU."""
    from websockets.exceptions import ConnectionClosed

    from h7_viewer.ws_client import FoxgloveClient

    if nice:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), nice)
    cpu0 = time.thread_time()

    deadline = time.monotonic() + 300
    while True:
        try:
            client = FoxgloveClient(f"ws://127.0.0.1:{port}")
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                return
            time.sleep(0.5)
    try:
        client.wait_for_channels(["/tf", "/joint_states"], timeout=300)
        client.receive(1.0)
        client.subscribe(sorted(client.channels))
        while proc.poll() is None:
            for topic, _, _ in client.receive(1.0, decode=False):
                counts[topic] = counts.get(topic, 0) + 1
    except (OSError, TimeoutError, ConnectionClosed):
        pass
    finally:
        client.close()
        client_cpu["s"] = time.thread_time() - cpu0


def _sample_cpu(proc, cpu):
    """Keep the largest CPU time [s] seen of every process of the run (pid -> (name, s))."""
    import psutil

    try:
        root = psutil.Process(proc.pid)
    except psutil.Error:
        return
    while proc.poll() is None:
        try:
            procs = [root] + root.children(recursive=True)
        except psutil.Error:
            break
        for p in procs:
            try:
                t = p.cpu_times()
                name = " ".join(p.cmdline()[1:4])
            except psutil.Error:
                continue
            cpu[p.pid] = (name, max(cpu.get(p.pid, ("", 0.0))[1], t.user + t.system))
        time.sleep(0.5)


def run_once(live, out_dir, record=True, client_nice=0):
    cmd = [sys.executable, "-m", "h7_bringup.walking_demo", "--short", "--out", out_dir]
    if not record:
        cmd.append("--no-record")
    port = _free_port() if live else None
    if live:
        cmd += ["--live", str(port)]
    load0 = os.getloadavg()[0]
    self0 = os.times()
    with open(os.path.join(out_dir + ".log"), "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        counts, cpu, client_cpu = {}, {}, {}
        sampler = threading.Thread(target=_sample_cpu, args=(proc, cpu), daemon=True)
        sampler.start()
        watcher = None
        if live:
            watcher = threading.Thread(target=_watch, daemon=True,
                                       args=(port, proc, counts, client_cpu, client_nice))
            watcher.start()
        proc.wait()
        sampler.join(timeout=10)
        if watcher is not None:
            watcher.join(timeout=30)
    self1 = os.times()
    with open(os.path.join(out_dir, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    total = sum(c for _, c in cpu.values())
    server = sum(c for n, c in cpu.values() if "foxglove_node" in n)
    recorder = sum(c for n, c in cpu.values() if "recorder_node" in n)
    return {"live": live, "record": record, "rtf": summary.get("real_time_factor"),
            "fell": summary.get("fell"), "sim_s": summary.get("sim_time_s"),
            "cpu_s_total": total, "cpu_s_server": server, "cpu_s_recorder": recorder,
            "cpu_s_client": client_cpu.get("s"),
            # this process: the CPU sampler, and in a live run the client with its threads
            "cpu_s_bench": (self1.user + self1.system) - (self0.user + self0.system),
            "client_nice": client_nice if live else None,
            "cpu_s_by_process": {n: round(c, 2) for n, c in cpu.values()},
            "server_cpu_share": server / total if total else None,
            "load_before": load0, "load_after": os.getloadavg()[0],
            "messages_received": sum(counts.values()), "topics_received": len(counts)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=2)
    parser.add_argument("--no-record", action="store_true",
                        help="no bag in either run; --live is then the server node")
    parser.add_argument("--out", default="out/bench/live_overhead")
    parser.add_argument("--client-nice", type=int, default=0,
                        help="run the WebSocket client at this nice value (19: it takes only "
                             "idle CPU, as a Foxglove app on another machine takes none)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    runs = []
    for k in range(args.pairs):
        for live in ((False, True) if k % 2 == 0 else (True, False)):
            name = f"run{len(runs)}_{'live' if live else 'off'}"
            r = run_once(live, os.path.join(args.out, name), record=not args.no_record,
                         client_nice=args.client_nice)
            runs.append(r)
            print(json.dumps(r), file=sys.stderr, flush=True)
    off = [r["rtf"] for r in runs if not r["live"]]
    on = [r["rtf"] for r in runs if r["live"]]
    pair_ratios = []
    for k in range(0, len(runs), 2):
        a, b = runs[k], runs[k + 1]
        live_r, off_r = (a, b) if a["live"] else (b, a)
        pair_ratios.append(live_r["rtf"] / off_r["rtf"])
    shares = [r["server_cpu_share"] for r in runs if r["live"]]
    # With a bag the server lives in the recorder: its cost is the recorder's extra CPU time.
    rec_off = [r["cpu_s_recorder"] for r in runs if not r["live"]]
    rec_on = [r["cpu_s_recorder"] for r in runs if r["live"]]
    out = {"server_cpu_share_of_the_run": shares, "rtf_off": off, "rtf_live": on,
           "rtf_off_median": statistics.median(off), "rtf_live_median": statistics.median(on),
           "slowdown_median": 1.0 - statistics.median(on) / statistics.median(off),
           "live_over_off_per_pair": pair_ratios,
           "recorder_cpu_s_off": rec_off, "recorder_cpu_s_live": rec_on,
           "bench_cpu_s_live": [r["cpu_s_bench"] for r in runs if r["live"]],
           "client_nice": args.client_nice, "cpus": os.cpu_count(), "runs": runs}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
