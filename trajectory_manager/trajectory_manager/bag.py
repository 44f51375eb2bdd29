"""The bag tool: ``python -m trajectory_manager.bag info|echo|plot BAG`` (entry point ``bag``).

- ``info BAG [--json]``: topics, types, message counts, rates, duration, start/end times;
  works on a bag whose recorder was killed (no summary, no footer).
- ``echo BAG TOPIC [--json] [--limit N]``: the messages as YAML documents (default) or JSON
  lines ``{"topic", "log_time_ns", "message"}``, field names as in the message definitions.
  Non-finite floats are written as JSON ``NaN`` / ``Infinity`` (Python's json reads them).
- ``plot BAG --out DIR``: PNG figures (see :mod:`bag_plots`); plots whose topics are missing
  are skipped with a message.
- ``recover BAG OUT``: copy what a killed bag holds into a complete bag (summary + footer), for
  readers that need those (mcap_ros2, rosbags, ros2 bag).

For other code: ``read_messages``, ``iter_raw``, ``summarize``, ``message_to_dict`` (re-exported
from :mod:`bag_reader`) and ``recover``.
"""

import argparse
import datetime
import json
import os
import sys

import yaml

from .bag_reader import (  # noqa: F401  (re-exported API)
    BagMessage, BagSummary, RawMessage, TopicSummary, is_complete, iter_raw, message_to_dict,
    read_messages, summarize)
from .bag_plots import PlotOptions
from .recorder_errors import RecorderError

# Times above this are taken as wall clock (UNIX epoch) and also printed as dates [s].
_EPOCH_LIKE_S = 1e9


def _format_time(ns):
    s = ns * 1e-9
    text = f"{s:.6f} s"
    if s > _EPOCH_LIKE_S:
        text += "  (" + datetime.datetime.fromtimestamp(s).isoformat(timespec="milliseconds") + ")"
    return text


def _format_size(n):
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024.0
    return f"{n} B"


def format_info(summary):
    """The human-readable ``bag info`` text of a BagSummary."""
    state = ("yes (summary and footer written)" if summary.complete
             else "no (no footer: the recorder did not close it; all flushed chunks are read)")
    lines = [
        f"path:        {summary.path}",
        f"size:        {_format_size(summary.size_bytes)}",
        f"complete:    {state}",
        f"profile:     {summary.profile or '-'}  ({summary.library or '-'})",
        f"compression: {', '.join(summary.chunk_compression) or '-'}",
        f"duration:    {summary.duration_s:.3f} s",
        f"start:       {_format_time(summary.start_ns) if summary.message_count else '-'}",
        f"end:         {_format_time(summary.end_ns) if summary.message_count else '-'}",
        f"messages:    {summary.message_count}",
        f"topics:      {len(summary.topics)}",
    ]
    if summary.topics:
        w_topic = max(len(t.topic) for t in summary.topics)
        w_type = max(len(t.type_name) for t in summary.topics)
        for t in summary.topics:
            lines.append(f"  {t.topic:<{w_topic}}  {t.type_name:<{w_type}}  "
                         f"{t.count:>8} msgs  {t.rate_hz:>9.2f} Hz")
    return "\n".join(lines)


def _cmd_info(args, out):
    summary = summarize(args.bag)
    if args.json:
        out.write(json.dumps(summary.to_dict()) + "\n")
    else:
        out.write(format_info(summary) + "\n")
    return 0


def _cmd_echo(args, out):
    n = 0
    for m in read_messages(args.bag, args.topic):
        if args.limit is not None and n >= args.limit:
            break
        d = message_to_dict(m.message)
        if args.json:
            out.write(json.dumps({"topic": m.topic, "log_time_ns": m.log_time_ns,
                                  "message": d}) + "\n")
        else:
            out.write(f"# {m.topic} [{m.type_name}] log time {m.log_time_ns * 1e-9:.9f} s\n")
            out.write(yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=99))
            out.write("---\n")
        n += 1
    if n == 0:
        known = [t.topic for t in summarize(args.bag).topics]
        if args.topic not in known:
            sys.stderr.write(f"bag: topic {args.topic!r} is not in {args.bag} "
                             f"(topics: {', '.join(known)})\n")
            return 1
    return 0


def _cmd_plot(args, out):
    from .bag_plots import plot_bag

    options = PlotOptions(contact_threshold=args.contact_threshold, side=args.side)
    made, skipped = plot_bag(args.bag, args.out, options)
    for name, path in made.items():
        out.write(f"wrote {path}\n")
    for reason in skipped:
        out.write(f"skipped {reason}\n")
    return 0 if made else 1


def recover(src, dst, options=None):
    """Copy every readable message of ``src`` (e.g. a killed bag) into a complete bag ``dst``.

    Schemas (their text as stored) and channel metadata are kept, so the copy opens in readers
    that need the summary and footer (mcap_ros2, rosbags, rosbag2). Returns the message count.
    """
    from .recorder import BagWriter, WriterOptions

    if os.path.abspath(src) == os.path.abspath(dst):
        raise RecorderError(f"recover: output {dst!r} must differ from the input")
    n = 0
    with BagWriter(dst, options or WriterOptions(), metadata={"recovered_from": src}) as w:
        for raw in iter_raw(src):
            if not w.has_topic(raw.topic):
                w.add_topic(raw.topic, raw.type_name,
                            definition=raw.schema.data.decode("utf-8") if raw.schema else None,
                            metadata=dict(raw.channel.metadata))
            w.write(raw.topic, raw.data, raw.log_time_ns, raw.publish_time_ns, raw.sequence)
            n += 1
    return n


def _cmd_recover(args, out):
    n = recover(args.bag, args.out)
    out.write(f"wrote {args.out}: {n} messages\n")
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="bag", description="Inspect and plot MCAP walking bags.")
    sub = p.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="topics, counts, rates, times")
    info.add_argument("bag")
    info.add_argument("--json", action="store_true", help="one JSON object")
    echo = sub.add_parser("echo", help="print the messages of a topic")
    echo.add_argument("bag")
    echo.add_argument("topic")
    echo.add_argument("--json", action="store_true", help="JSON lines instead of YAML")
    echo.add_argument("--limit", type=int, default=None, help="at most N messages")
    plot = sub.add_parser("plot", help="PNG figures: top view, ZMP, leg joints")
    plot.add_argument("bag")
    plot.add_argument("--out", required=True, help="output directory")
    plot.add_argument("--side", choices=("l", "r"), default="l", help="leg of the joint plot")
    plot.add_argument("--contact-threshold", type=float,
                      default=PlotOptions().contact_threshold,
                      help="sole Fz above which a foot is in contact [N]")
    rec = sub.add_parser("recover", help="copy a killed (footerless) bag into a complete one")
    rec.add_argument("bag")
    rec.add_argument("out", help="output .mcap")
    return p


def main(argv=None, out=None):
    out = out or sys.stdout
    args = build_parser().parse_args(argv)
    if getattr(args, "limit", None) is not None and args.limit < 0:
        sys.stderr.write(f"bag: --limit {args.limit} must be >= 0\n")
        return 2
    try:
        commands = {"info": _cmd_info, "echo": _cmd_echo, "plot": _cmd_plot,
                    "recover": _cmd_recover}
        return commands[args.command](args, out)
    except RecorderError as e:
        sys.stderr.write(f"bag: {e}\n")
        return 1
    except BrokenPipeError:  # `bag echo ... | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
