"""Figures of a walking bag (ROS-free; matplotlib Agg): what a roboticist looks at first.

- ``top_view.png``: footprints (sole rectangles, left blue / right red, from
  /walking/planned_footprints or else /walking/footprints), desired ZMP (/zmp/desired), measured
  ZMP (/zmp/measured) and the root path (/odom), in ``odom`` seen from above.
- ``zmp.png``: desired vs measured ZMP x and y over time, with the support phases shaded
  (single support left / right, double support, no contact), the phases taken from the sole
  wrenches' normal forces (/l_sole/wrench, /r_sole/wrench: a foot is in contact when
  ``Fz > contact_threshold``).
- ``joints_<side>_leg.png``: commanded (/walking/executed, or else the /joint_commands chunks
  spliced as the simulator sees them) vs measured (/joint_states) angles of one leg's joints.
- ``balancer.png``: what the robot's Online Balancer added to each leg joint's reference
  (/balancer/correction), left leg above, right leg below, support phases shaded.

A plot whose topics are missing is skipped with a reason instead of failing. Times on the axes
are seconds from the first sample on the recording clock; a message's header stamp is used when
all of that topic's stamps are set (else its log time).
"""

import dataclasses
import logging
import os

import numpy as np

from .bag_reader import read_messages

_log = logging.getLogger(__name__)

FOOTPRINT_TOPICS = ("/walking/planned_footprints", "/walking/footprints")
ZMP_DESIRED = "/zmp/desired"
ZMP_MEASURED = "/zmp/measured"
ODOM = "/odom"
WRENCH = {"l": "/l_sole/wrench", "r": "/r_sole/wrench"}
COMMANDED = ("/walking/executed", "/joint_commands")
MEASURED = "/joint_states"
CORRECTION = "/balancer/correction"
PLOT_TOPICS = FOOTPRINT_TOPICS + (ZMP_DESIRED, ZMP_MEASURED, ODOM) + tuple(WRENCH.values()) + (
    COMMANDED + (MEASURED, CORRECTION))

SIDE_COLOUR = {"l": "tab:blue", "r": "tab:red"}
PHASE_COLOUR = {"double": "0.85", "left": "#cfe0f5", "right": "#f7d3d3", "none": "#fff2b3"}


@dataclasses.dataclass(frozen=True)
class PlotOptions:
    """contact_threshold: sole normal force above which a foot is in contact [N].
    side: leg of the joint plot, ``'l'`` or ``'r'``. dpi: figure resolution [dots/inch].
    footprint_merge: landings closer than this (same foot) are drawn once [m]."""

    contact_threshold: float = 20.0
    side: str = "l"
    dpi: int = 110
    footprint_merge: float = 0.005


def _stamp_s(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _yaw(q):
    """Yaw [rad] of a quaternion (rotation about z of the pose, REP-103)."""
    return np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class _Series:
    """Samples of one topic: times (stamp or log) [s] and rows of values."""

    def __init__(self):
        self.log_t, self.stamp_t, self.rows = [], [], []

    def add(self, log_t, stamp_t, row):
        self.log_t.append(log_t)
        self.stamp_t.append(stamp_t)
        self.rows.append(row)

    def __len__(self):
        return len(self.rows)

    def times(self):
        stamps = np.array(self.stamp_t, dtype=float)
        if len(stamps) and np.all(stamps > 0):
            return stamps
        return np.array(self.log_t, dtype=float)

    def values(self):
        return np.array(self.rows, dtype=float)


@dataclasses.dataclass
class BagData:
    """What the plots need, gathered in one pass over the bag."""

    topics: set = dataclasses.field(default_factory=set)
    footprints: dict = dataclasses.field(default_factory=dict)  # topic -> [(side, x, y, yaw)]
    xy: dict = dataclasses.field(default_factory=dict)  # topic -> _Series of (x, y)
    fz: dict = dataclasses.field(default_factory=dict)  # side -> _Series of (fz,)
    joints: dict = dataclasses.field(default_factory=dict)  # topic -> (_Series, names)
    chunks: list = dataclasses.field(default_factory=list)  # /joint_commands: (t, names, q)
    correction: object = None  # /balancer/correction: _Series of both legs' joints


def _side_of(frame_id):
    f = frame_id.lower()
    if f.startswith("l"):
        return "l"
    if f.startswith("r"):
        return "r"
    return None


def load(path, side="l"):
    """Read the plot topics of a bag into BagData (cut-off bags too)."""
    from h7_description import LEFT_LEG, RIGHT_LEG

    leg = LEFT_LEG if side == "l" else RIGHT_LEG
    data = BagData()
    for m in read_messages(path, PLOT_TOPICS):
        msg, topic, log_t = m.message, m.topic, m.log_time
        data.topics.add(topic)
        if topic in FOOTPRINT_TOPICS:
            fps = data.footprints.setdefault(topic, [])
            for ps in msg.poses:
                s = _side_of(ps.header.frame_id)
                if s is not None:
                    p = ps.pose.position
                    fps.append((s, p.x, p.y, float(_yaw(ps.pose.orientation))))
        elif topic in (ZMP_DESIRED, ZMP_MEASURED):
            data.xy.setdefault(topic, _Series()).add(
                log_t, _stamp_s(msg.header), (msg.point.x, msg.point.y))
        elif topic == ODOM:
            p = msg.pose.pose.position
            data.xy.setdefault(topic, _Series()).add(log_t, _stamp_s(msg.header), (p.x, p.y))
        elif topic in WRENCH.values():
            s = "l" if topic == WRENCH["l"] else "r"
            data.fz.setdefault(s, _Series()).add(
                log_t, _stamp_s(msg.header), (msg.wrench.force.z,))
        elif topic in ("/walking/executed", MEASURED):
            index = {n: i for i, n in enumerate(msg.name)}
            pos = msg.position
            row = [pos[index[j]] if j in index and index[j] < len(pos) else np.nan for j in leg]
            series, _ = data.joints.setdefault(topic, (_Series(), leg))
            series.add(log_t, _stamp_s(msg.header), row)
        elif topic == CORRECTION:
            index = {n: i for i, n in enumerate(msg.name)}
            pos = msg.position
            row = [pos[index[j]] if j in index and index[j] < len(pos) else np.nan
                   for j in LEFT_LEG + RIGHT_LEG]
            if data.correction is None:
                data.correction = _Series()
            data.correction.add(log_t, _stamp_s(msg.header), row)
        elif topic == "/joint_commands":
            index = {n: i for i, n in enumerate(msg.joint_names)}
            cols = [index.get(j) for j in leg]
            if not msg.points:
                continue
            t0 = _stamp_s(msg.header)
            t = t0 + np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
                               for p in msg.points])
            q = np.full((len(msg.points), len(leg)), np.nan)
            for k, p in enumerate(msg.points):
                for c, col in enumerate(cols):
                    if col is not None and col < len(p.positions):
                        q[k, c] = p.positions[col]
            data.chunks.append((t, q))
    return data


def splice_chunks(chunks):
    """The reference the simulator executes from /joint_commands chunks, in arrival order.

    A later chunk replaces the buffered references from its first point on (docs/interfaces.md).
    Returns (t (N,), q (N, J)); empty arrays when there are no chunks.
    """
    if not chunks:
        return np.zeros(0), np.zeros((0, 0))
    t_all, q_all = chunks[0]
    for t, q in chunks[1:]:
        keep = t_all < t[0]
        t_all = np.concatenate([t_all[keep], t])
        q_all = np.concatenate([q_all[keep], q])
    return t_all, q_all


def unique_footprints(footprints, merge=0.005):
    """Drop repeated landings (replans send the same step again): same foot within ``merge``."""
    out = []
    for fp in footprints:
        if not any(o[0] == fp[0] and np.hypot(o[1] - fp[1], o[2] - fp[2]) < merge for o in out):
            out.append(fp)
    return out


def sole_corners(x, y, yaw, length, width):
    """(4, 2) corners of a sole rectangle centred on (x, y), rotated by yaw [m, rad]."""
    local = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [length / 2, width / 2]
    c, s = np.cos(yaw), np.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + [x, y]


def support_phases(t_l, fz_l, t_r, fz_r, threshold):
    """Support phase runs from the sole normal forces.

    Both force series are sampled at the union of their times (last value held). Returns a list
    of (t_start, t_end, phase) with phase in 'double', 'left', 'right', 'none'.
    """
    t = np.union1d(t_l, t_r)
    if len(t) == 0:
        return []

    def held(ts, vs):
        i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 1)
        return vs[i]

    left = held(t_l, fz_l) > threshold
    right = held(t_r, fz_r) > threshold
    code = left.astype(int) + 2 * right.astype(int)  # 0 none, 1 left, 2 right, 3 double
    edges = np.flatnonzero(np.diff(code)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(t) - 1]])
    names = np.array(["none", "left", "right", "double"])
    return [(float(t[a]), float(t[b]), str(names[code[a]])) for a, b in zip(starts, ends)]


def _figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt, plt.subplots(*args, **kwargs)


def _save(plt, fig, out_dir, name, dpi):
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_top_view(data, out_dir, options=PlotOptions()):
    """top_view.png; returns its path, or a string reason why it was skipped (no path)."""
    from h7_description import leg_geometry

    fp_topic = next((t for t in FOOTPRINT_TOPICS if data.footprints.get(t)), None)
    lines = [t for t in (ZMP_DESIRED, ZMP_MEASURED, ODOM) if t in data.xy]
    if fp_topic is None and not lines:
        return None, (f"top view: none of {FOOTPRINT_TOPICS + (ZMP_DESIRED, ZMP_MEASURED, ODOM)}"
                      " in the bag")
    geo = leg_geometry()
    plt, (fig, ax) = _figure(figsize=(9, 6))
    if fp_topic is not None:
        fps = unique_footprints(data.footprints[fp_topic], options.footprint_merge)
        labelled = set()
        for side, x, y, yaw in fps:
            corners = sole_corners(x, y, yaw, geo.sole_length, geo.sole_width)
            label = None
            if side not in labelled:
                label = f"{'left' if side == 'l' else 'right'} sole ({fp_topic})"
                labelled.add(side)
            ax.add_patch(plt.Polygon(corners, closed=True, fill=True, alpha=0.15,
                                     facecolor=SIDE_COLOUR[side], edgecolor=SIDE_COLOUR[side],
                                     linewidth=1.2, label=label))
            ax.plot([x], [y], "+", color=SIDE_COLOUR[side], markersize=6)
    style = {ZMP_DESIRED: ("-", "desired ZMP", "black", 1.4),
             ZMP_MEASURED: ("-", "measured ZMP", "tab:orange", 0.9),
             ODOM: ("--", "root path (/odom)", "tab:green", 1.4)}
    for t in lines:
        xy = data.xy[t].values()
        linestyle, label, colour, width = style[t]
        ax.plot(xy[:, 0], xy[:, 1], linestyle=linestyle, color=colour, label=label,
                linewidth=width)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [m] (odom)")
    ax.set_ylabel("y [m] (odom)")
    ax.set_title("Top view: footprints, ZMP and root path")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return _save(plt, fig, out_dir, "top_view.png", options.dpi), None


def _t0(data):
    starts = [s.times()[0] for s in list(data.xy.values()) + list(data.fz.values()) if len(s)]
    starts += [s.times()[0] for s, _ in data.joints.values() if len(s)]
    starts += [c[0][0] for c in data.chunks]
    if data.correction is not None and len(data.correction):
        starts.append(data.correction.times()[0])
    return min(starts) if starts else 0.0


def _shade_phases(ax, data, t0, options, shown):
    """Shade the support phases (from the sole forces) on ``ax``; labels once per phase."""
    if "l" not in data.fz or "r" not in data.fz:
        return False
    names = {"double": "double support", "left": "single support left",
             "right": "single support right", "none": "no contact"}
    for a, b, phase in support_phases(data.fz["l"].times() - t0, data.fz["l"].values()[:, 0],
                                      data.fz["r"].times() - t0, data.fz["r"].values()[:, 0],
                                      options.contact_threshold):
        ax.axvspan(a, b, color=PHASE_COLOUR[phase], alpha=0.8, linewidth=0,
                   label=names[phase] if phase not in shown else None)
        shown.add(phase)
    return True


def plot_zmp(data, out_dir, options=PlotOptions()):
    """zmp.png: desired vs measured ZMP x, y over time, support phases shaded."""
    present = [t for t in (ZMP_DESIRED, ZMP_MEASURED) if t in data.xy]
    if not present:
        return None, f"ZMP plot: neither {ZMP_DESIRED} nor {ZMP_MEASURED} in the bag"
    t0 = _t0(data)
    plt, (fig, axes) = _figure(2, 1, figsize=(10, 6), sharex=True)
    for ax in axes:
        shaded = _shade_phases(ax, data, t0, options, set())
    for k, (ax, coord) in enumerate(zip(axes, "xy")):
        for t, colour, label in ((ZMP_DESIRED, "black", "desired"),
                                 (ZMP_MEASURED, "tab:orange", "measured")):
            if t in data.xy:
                s = data.xy[t]
                ax.plot(s.times() - t0, s.values()[:, k], color=colour, label=f"{label} ZMP",
                        linewidth=1.3 if t == ZMP_DESIRED else 0.9)
        ax.set_ylabel(f"ZMP {coord} [m] (odom)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8, ncol=3)
    axes[1].set_xlabel("time [s]")
    note = "" if shaded else " (no sole wrenches: phases not shown)"
    axes[0].set_title(f"Desired vs measured ZMP, support phases from |Fz| > "
                      f"{options.contact_threshold:g} N{note}")
    fig.tight_layout()
    return _save(plt, fig, out_dir, "zmp.png", options.dpi), None


def plot_joints(data, out_dir, options=PlotOptions()):
    """joints_<side>_leg.png: commanded vs measured angles of the leg's joints."""
    from h7_description import LEFT_LEG, RIGHT_LEG

    leg = LEFT_LEG if options.side == "l" else RIGHT_LEG
    measured = data.joints.get(MEASURED)
    if "/walking/executed" in data.joints:
        cmd_series, _ = data.joints["/walking/executed"]
        cmd_t, cmd_q, cmd_label = cmd_series.times(), cmd_series.values(), "/walking/executed"
    elif data.chunks:
        cmd_t, cmd_q = splice_chunks(data.chunks)
        cmd_label = "/joint_commands"
    else:
        cmd_t, cmd_q, cmd_label = None, None, None
    if measured is None and cmd_t is None:
        return None, f"joint plot: none of {COMMANDED + (MEASURED,)} in the bag"
    t0 = _t0(data)
    rows = (len(leg) + 1) // 2
    plt, (fig, axes) = _figure(rows, 2, figsize=(11, 2.2 * rows), sharex=True)
    axes = axes.ravel()
    for j, name in enumerate(leg):
        ax = axes[j]
        if cmd_t is not None:
            ax.plot(cmd_t - t0, cmd_q[:, j], color="black", linewidth=1.2,
                    label=f"commanded ({cmd_label})")
        if measured is not None:
            s, _ = measured
            ax.plot(s.times() - t0, s.values()[:, j], color="tab:orange", linewidth=0.9,
                    label="measured (/joint_states)")
        title = name
        if cmd_t is not None and measured is not None and len(cmd_t) and len(measured[0]):
            s, _ = measured
            err = np.interp(cmd_t, s.times(), s.values()[:, j]) - cmd_q[:, j]
            inside = (cmd_t >= s.times()[0]) & (cmd_t <= s.times()[-1]) & np.isfinite(err)
            if inside.any():
                rms = np.sqrt(np.mean(err[inside] ** 2))
                title += f"   (RMS error {rms * 1e3:.1f} mrad)"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("[rad]")
        ax.grid(True, alpha=0.3)
    for ax in axes[len(leg):]:
        ax.axis("off")
    axes[0].legend(fontsize=7, loc="best")
    for ax in axes[len(leg) - 2:len(leg)]:  # the last plot of each column
        ax.set_xlabel("time [s]")
        ax.tick_params(labelbottom=True)
    side = "left" if options.side == "l" else "right"
    fig.suptitle(f"{side} leg: commanded vs measured joint angles")
    fig.tight_layout()
    return _save(plt, fig, out_dir, f"joints_{options.side}_leg.png", options.dpi), None


def plot_balancer(data, out_dir, options=PlotOptions()):
    """balancer.png: the Online Balancer's correction of each leg joint [rad] over time."""
    from h7_description import LEFT_LEG, RIGHT_LEG

    c = data.correction
    if c is None or not len(c):
        return None, f"balancer plot: no {CORRECTION} in the bag (the balancer was off)"
    t0 = _t0(data)
    t, q = c.times() - t0, c.values()
    plt, (fig, axes) = _figure(2, 1, figsize=(10, 6), sharex=True)
    shaded = False
    for k, (ax, leg, side) in enumerate(zip(axes, (LEFT_LEG, RIGHT_LEG), ("left", "right"))):
        shaded = _shade_phases(ax, data, t0, options, set())
        cols = q[:, k * len(LEFT_LEG):(k + 1) * len(LEFT_LEG)]
        for j, name in enumerate(leg):
            ax.plot(t, cols[:, j], linewidth=0.9, label=name)
        peak = np.nanmax(np.abs(cols)) if np.isfinite(cols).any() else 0.0
        ax.set_ylabel(f"{side} leg correction [rad]")
        ax.set_title(f"{side} leg, largest |correction| {peak * 1e3:.1f} mrad", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=7, ncol=4)
    axes[1].set_xlabel("time [s]")
    note = "" if shaded else " (no sole wrenches: phases not shown)"
    fig.suptitle(f"Online Balancer: corrections added to the leg references ({CORRECTION})"
                 f"{note}", fontsize=10)
    fig.tight_layout()
    return _save(plt, fig, out_dir, "balancer.png", options.dpi), None


def plot_bag(path, out_dir, options=PlotOptions()):
    """All figures of a bag. Returns ({name: png path}, [skip reasons])."""
    data = load(path, options.side)
    made, skipped = {}, []
    for name, fn in (("top_view", plot_top_view), ("zmp", plot_zmp), ("joints", plot_joints),
                     ("balancer", plot_balancer)):
        png, reason = fn(data, out_dir, options)
        if png:
            made[name] = png
        else:
            skipped.append(reason)
            _log.info("skipped %s", reason)
    return made, skipped
