#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Draws the figures of a perimeter run in the style of Pimenta et al. 2013.

Run by `perimeter plot RUN_DIR`, which prepares the data (decimated, with
emergency-stop flags and Gamma traced: see src/perimeter/report/plot_data.hpp)
in a folder DATA and calls

    /usr/bin/python3 perimeter_plot.py --data DATA --out RUN_DIR [--format png,svg,pdf] [--log]

or, for several runs overlaid (`perimeter plot RUN1 RUN2 ... --out DIR`),
with one --data per run: compare_W, compare_min_distance, compare_sum_speed, and
compare_idle when every run measured its idle times.

Needs Debian's python3-matplotlib and python3-numpy. One figure per file:
  paths3d       Fig. 6 (a-c): 3D paths, Gamma in black, start (o) and end (*)
  W             Fig. 6 (d-f) / Fig. 8 (a): W(t) of eq. (6) (--log: log axis)
  min_distance  Fig. 8 (b): smallest Delta_ij, with r_i + r_j, 2 r~ and 2 r~ + eps
  sum_speed     Fig. 8 (c): sum of speeds, with N v_max
  modulation    phi, lambda, rho (eq. (5)) per robot, and emergency stops
  idle          idle time of each bin of Gamma along its arc length, with L / (N v)
                (when summary.json has "surveillance"; docs/run_folder.md)
  idle3d        Gamma in 3D coloured by each bin's idle time (open bins grey)
  vehicles      quadrotor runs (vehicle_state.csv): tilt, collective thrust / (m g),
                |v_cmd - qdot| and |q_d - q| per vehicle over time
Writes RUN_DIR/figures.json: for each figure its files, pixel size and the
values it drew (tests compare them with summary.json), and its layout as
drawn ("layout": legends outside the axes, no axis label over a tick label,
3D axes limits and box aspect). A run without a trajectory (`--trajectory
none`) gets the metric figures; "not_drawn" names the others and why.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import matplotlib.lines  # noqa: E402
import matplotlib.colors  # noqa: E402
import matplotlib.cm  # noqa: E402
import numpy as np  # noqa: E402

DPI = 200
SIZE = (9.0, 6.0)  # inches: 1800 x 1200 px at DPI
MOD_SIZE = (9.0, 11.0)  # 1800 x 2200 px


def load_csv(path):
    """Columns by name; empty fields become nan. A file with one row still gives 1-D arrays."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float, ndmin=1)
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}


def save(fig, out, name, formats, record):
    files = []
    for fmt in formats:
        path = os.path.join(out, name + "." + fmt)
        fig.savefig(path, dpi=DPI, format=fmt)
        files.append(os.path.basename(path))
    w, h = fig.get_size_inches() * DPI
    record["files"] = files
    record["width_px"] = int(round(w))
    record["height_px"] = int(round(h))
    plt.close(fig)


def style():
    plt.rcParams.update({
        "font.size": 13, "axes.labelsize": 14, "axes.titlesize": 14, "legend.fontsize": 11,
        "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.6,
    })


def robot_colours(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "viridis")
    return [cmap(i if n <= 10 else i / max(1, n - 1)) for i in range(n)]


def key_robots(fig, ax_or_axes, ids, colours, rec, cax=None):
    """A key for the robots' colours: a legend up to 10 robots, else a colour bar of robot ids (in `cax` if given)."""
    if len(ids) <= 10:
        handles = [matplotlib.lines.Line2D([], [], color=c, lw=2, label=f"robot {rid}") for c, rid in zip(colours, ids)]
        rec["key"] = "legend"
        return handles
    cmap = plt.get_cmap("viridis")
    norm = matplotlib.colors.Normalize(vmin=0, vmax=max(1, len(ids) - 1))
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=cax) if cax is not None else fig.colorbar(sm, ax=ax_or_axes, fraction=0.04, pad=0.02)
    step = max(1, -(-len(ids) // 10))
    ticks = list(range(0, len(ids), step))
    cb.set_ticks(ticks)
    cb.set_ticklabels([str(ids[k]) for k in ticks])
    cb.set_label("robot id")
    rec["key"] = "colorbar"
    return []


def colorbar_axes(fig):
    """An axes for a colour bar at the right edge, clear of a 3D axes' z labels."""
    cax = fig.add_axes([0.88, 0.15, 0.02, 0.7])
    cax.grid(False)
    return cax


def outside_legend(ax, handles=None, **kw):
    """A legend to the right of the axes, off the data."""
    args = dict(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kw)
    return ax.legend(handles=handles, **args) if handles is not None else ax.legend(**args)


def _overlap(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def layout_record(fig, rec):
    """What the drawn figure looks like: legends inside an axes' box, axis labels over tick labels, clipping."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    fb = fig.bbox
    over, clipped, legends = [], [], 0
    texts = []  # every axis label and tick label of the plotting axes
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>":
            continue
        for axis in [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else []):
            boxes = [t.get_window_extent(r) for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            texts += boxes
            if axis.label.get_text():
                texts.append(axis.label.get_window_extent(r))
            for a, b in zip(boxes, boxes[1:]):
                if _overlap(a, b):
                    over.append(f"ticklabels/{axis.axis_name}")
    for cb in [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]:
        cbox = cb.get_tightbbox(r)
        if any(_overlap(cbox, t) for t in texts):
            over.append("colorbar")
        if cbox.x1 > fb.x1 + 1:
            clipped.append("colorbar")
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>":
            continue
        box = ax.get_window_extent(r)
        if ax.get_legend() is not None:
            legends += 1
            lb = ax.get_legend().get_window_extent(r)
            if _overlap(lb, box):
                over.append("legend")
            if lb.x1 > fb.x1 + 1 or lb.y0 < fb.y0 - 1 or lb.x0 < fb.x0 - 1 or lb.y1 > fb.y1 + 1:
                clipped.append("legend")
        axes = [("x", ax.xaxis), ("y", ax.yaxis)] + ([("z", ax.zaxis)] if hasattr(ax, "zaxis") else [])
        for name, axis in axes:
            label = axis.label
            if not label.get_text() or not label.get_visible():
                continue
            lb = label.get_window_extent(r)
            for t in axis.get_ticklabels():
                if t.get_visible() and t.get_text() and _overlap(lb, t.get_window_extent(r)):
                    over.append(f"{name}label/{t.get_text()}")
            if lb.x0 < fb.x0 - 1 or lb.x1 > fb.x1 + 1 or lb.y0 < fb.y0 - 1 or lb.y1 > fb.y1 + 1:
                clipped.append(f"{name}label")
    for leg in fig.legends:  # a figure legend (paths3d) sits beside every axes
        legends += 1
        lb = leg.get_window_extent(r)
        if any(_overlap(lb, ax.get_window_extent(r)) for ax in fig.axes if ax.get_label() != "<colorbar>"):
            over.append("legend")
        if lb.x1 > fb.x1 + 1 or lb.y0 < fb.y0 - 1 or lb.x0 < fb.x0 - 1 or lb.y1 > fb.y1 + 1:
            clipped.append("legend")
    rec["layout"] = {"legends": legends, "overlaps": over, "clipped": clipped}


def equal_aspect_3d(ax, xs, ys, zs, rec, min_z_fraction=0.15):
    """Equal scale on the three axes (1 m is as long on each), as the paper's Fig. 6.

    The limits are the data's extent padded by 4% of the widest side; a flat
    team's z range is widened (not stretched) to min_z_fraction of it to stay
    readable. Records the limits and the box aspect set."""
    lo = [float(np.nanmin(v)) for v in (xs, ys, zs)]
    hi = [float(np.nanmax(v)) for v in (xs, ys, zs)]
    span = [max(1e-9, h - l) for l, h in zip(lo, hi)]
    pad = 0.04 * max(span)
    span = [s + 2 * pad for s in span]
    span[2] = max(span[2], min_z_fraction * max(span))
    mid = [(l + h) / 2 for l, h in zip(lo, hi)]
    ax.set_xlim3d(mid[0] - span[0] / 2, mid[0] + span[0] / 2)
    ax.set_ylim3d(mid[1] - span[1] / 2, mid[1] + span[1] / 2)
    ax.set_zlim3d(mid[2] - span[2] / 2, mid[2] + span[2] / 2)
    ax.set_box_aspect(span)
    rec["limits"] = [list(map(float, ax.get_xlim3d())), list(map(float, ax.get_ylim3d())), list(map(float, ax.get_zlim3d()))]
    rec["box_aspect"] = [float(v) for v in ax.get_box_aspect()]


def label_3d(ax):
    ax.set_xlabel("x [m]", labelpad=14)
    ax.set_ylabel("y [m]", labelpad=14)
    ax.set_zlabel("z [m]", labelpad=10)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
    ax.zaxis.set_major_locator(matplotlib.ticker.MaxNLocator(3))  # the z side is often the shortest


def fig_paths3d(info, paths, curve, out, formats):
    rec = {"robots": [], "starts": [], "ends": []}
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=0.78 if len(info["drawn_ids"]) <= 10 else 0.84, bottom=0.04, top=0.93)
    handles = []
    if curve is not None and curve["x"].size:
        comp = curve["component"]
        for c in np.unique(comp):
            k = comp == c
            ax.plot(curve["x"][k], curve["y"][k], curve["z"][k], color="black", lw=2.4, zorder=1)
        handles.append(matplotlib.lines.Line2D([], [], color="black", lw=2.4, label=r"$\Gamma$"))
        rec["curve_points"] = int(curve["x"].size)
    ids = [int(i) for i in info["drawn_ids"]]
    colours = robot_colours(len(ids))
    for colour, rid in zip(colours, ids):
        k = paths["id"] == rid
        if not np.any(k):
            continue
        x, y, z = paths["x"][k], paths["y"][k], paths["z"][k]
        ax.plot(x, y, z, color=colour, lw=1.3)
        ax.scatter([x[0]], [y[0]], [z[0]], color=colour, marker="o", s=36, edgecolors="black", linewidths=0.6)
        ax.scatter([x[-1]], [y[-1]], [z[-1]], color=colour, marker="*", s=110, edgecolors="black", linewidths=0.6)
        rec["robots"].append(rid)
        rec["starts"].append([float(x[0]), float(y[0]), float(z[0])])
        rec["ends"].append([float(x[-1]), float(y[-1]), float(z[-1])])
    # Legend entries for the markers (one each, not one per robot), and a key to the robots' colours.
    handles.append(matplotlib.lines.Line2D([], [], color="white", marker="o", markeredgecolor="black", ls="", label="start"))
    handles.append(matplotlib.lines.Line2D([], [], color="white", marker="*", markersize=12, markeredgecolor="black",
                                           ls="", label="end"))
    cax = colorbar_axes(fig) if len(ids) > 10 else None
    handles += key_robots(fig, ax, ids, colours, rec, cax=cax)
    label_3d(ax)
    xs = np.concatenate([paths["x"], curve["x"] if curve is not None else []])
    ys = np.concatenate([paths["y"], curve["y"] if curve is not None else []])
    zs = np.concatenate([paths["z"], curve["z"] if curve is not None else []])
    equal_aspect_3d(ax, xs, ys, zs, rec)
    title = f"{info['name']}: {info['robots']} robots"
    if len(ids) < info["robots"]:
        title += f" ({len(ids)} drawn)"
    ax.set_title(title)
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.80 if rec["key"] == "legend" else 0.01, 0.95),
               fontsize=10)
    layout_record(fig, rec)
    save(fig, out, "paths3d", formats, rec)
    return rec


def fig_W(info, metrics, out, formats, log):
    t, W = metrics["t"], metrics["W"]
    fig, ax = plt.subplots(figsize=SIZE)
    ax.plot(t, W, color="tab:blue")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$W = \sum_i (\alpha_1^2 + \alpha_2^2)$  (eq. 6)")
    ax.set_title(f"{info['name']}: W(t), {info['robots']} robots")
    ax.set_xlim(t[0], t[-1])
    rec = {"points": int(t.size), "t_first": float(t[0]), "t_last": float(t[-1]), "W_first": float(W[0]),
           "W_last": float(W[-1]), "log": bool(log)}
    fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "W", formats, rec)
    return rec


def fig_min_distance(info, metrics, out, formats):
    t, d = metrics["t"], metrics["min_distance"]
    ok = np.isfinite(d)
    rt, eps = info["augmented_radius"], info["epsilon"]
    collide = info["min_body_radius"] * 2 if info["min_body_radius"] == info["max_body_radius"] else \
        2 * info["max_body_radius"]
    fig, ax = plt.subplots(figsize=SIZE)
    ax.plot(t[ok], d[ok], color="tab:blue", label=r"$\min_{i \neq j} \Delta_{ij}$")
    lines = {"r_i+r_j": collide, "2r~": 2 * rt, "2r~+eps": 2 * rt + eps}
    ax.axhline(collide, color="tab:red", ls="-", lw=1.3,
               label=r"$r_i + r_j$ = %.3g m (collision)" % collide)
    ax.axhline(2 * rt, color="black", ls="--", lw=1.3, label=r"$2\tilde r$ = %.3g m" % (2 * rt))
    ax.axhline(2 * rt + eps, color="gray", ls=":", lw=1.6, label=r"$2\tilde r + \epsilon$ = %.3g m" % (2 * rt + eps))
    # R_i (Def. 1): a neighbour farther than this is not detected.
    r_lo, r_hi = info.get("min_sensing_radius"), info.get("max_sensing_radius")
    if r_lo is not None:
        for k, R in enumerate(sorted({r_lo, r_hi})):
            ax.axhline(R, color="tab:green", ls="-.", lw=1.4,
                       label=(r"$R_i$ = %.3g m (sensing, Def. 1)" % R) if r_lo == r_hi else
                       (r"$R_i$ from %.3g to %.3g m (sensing)" % (r_lo, r_hi) if k == 0 else None))
        lines["R_i"] = r_lo
        if r_hi != r_lo:
            lines["R_i_max"] = r_hi
    ax.set_xlabel("t [s]")
    ax.set_ylabel("smallest distance between robots [m]")
    ax.set_title(f"{info['name']}: smallest pairwise distance")
    ax.set_xlim(t[0], t[-1])
    top = max([float(np.nanmax(d[ok])) if np.any(ok) else 0.0] + list(lines.values()))
    ax.set_ylim(bottom=0, top=1.08 * top)
    outside_legend(ax, fontsize=10)
    rec = {"points": int(np.count_nonzero(ok)), "lines": lines}
    if np.any(ok):
        k = int(np.nanargmin(np.where(ok, d, np.inf)))
        rec.update({"min": float(d[k]), "t_at_min": float(t[k]), "last": float(d[ok][-1])})
        ax.plot([t[k]], [d[k]], "o", color="tab:blue", ms=6)
    fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "min_distance", formats, rec)
    return rec


def fig_sum_speed(info, metrics, out, formats):
    t, s = metrics["t"], metrics["sum_speed"]
    nv = info["robots"] * info["v_max"]
    fig, ax = plt.subplots(figsize=SIZE)
    ax.plot(t, s, color="tab:blue", label=r"$\sum_i \|\dot q_i\|$")
    ax.axhline(nv, color="black", ls="--", lw=1.3, label=r"$N\,v_{max}$ = %.3g m/s" % nv)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("sum of speeds [m/s]")
    ax.set_title(f"{info['name']}: sum of speeds")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0, top=max(nv, float(np.max(s))) * 1.08)
    outside_legend(ax, fontsize=10)
    rec = {"points": int(t.size), "N_v_max": nv, "last": float(s[-1]), "max": float(np.max(s))}
    fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "sum_speed", formats, rec)
    return rec


def estop_intervals(t, flag):
    """[(start, duration)] of the runs where flag is 1; an interval lasts to the next frame."""
    out = []
    k, n = 0, t.size
    while k < n:
        if flag[k]:
            j = k
            while j + 1 < n and flag[j + 1]:
                j += 1
            end = t[j + 1] if j + 1 < n else t[j]
            out.append((float(t[k]), float(end - t[k])))
            k = j + 1
        else:
            k += 1
    return out


def fig_modulation(info, paths, team, out, formats):
    ids = [int(i) for i in info["drawn_ids"]]
    colours = robot_colours(len(ids))
    fig, axes = plt.subplots(5, 1, figsize=MOD_SIZE, sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1, 1.1, 0.9]})
    names = [("phi", r"$\phi$"), ("lambda", r"$\lambda$"), ("rho", r"$\rho$")]
    rec = {"robots": ids, "emergency_seconds": {}, "emergency_frames": {}}
    t_all = paths["t"]
    for ax, (col, label) in zip(axes[:3], names):
        for colour, rid in zip(colours, ids):
            k = paths["id"] == rid
            ax.plot(t_all[k], paths[col][k], color=colour, lw=1.1)
        ax.set_ylabel(label + " (eq. 5)")
        ax.set_ylim(-0.05, 1.05)
    if len(ids) > 10:  # the colour bar takes its room from the axes laid out here
        fig.subplots_adjust(left=0.09, right=0.86, top=0.96, bottom=0.05, hspace=0.32)
    handles = key_robots(fig, list(axes), ids, colours, rec)
    if handles:
        outside_legend(axes[0], handles=handles, fontsize=9)
    ax = axes[3]
    for row, (colour, rid) in enumerate(zip(colours, ids)):
        k = paths["id"] == rid
        t, f = t_all[k], paths["estop"][k]
        iv = estop_intervals(t, f)
        if iv:
            ax.broken_barh(iv, (row - 0.4, 0.8), facecolors="tab:red")
        rec["emergency_seconds"][str(rid)] = float(sum(d for _, d in iv))
        rec["emergency_frames"][str(rid)] = int(np.count_nonzero(f))
    step = max(1, -(-len(ids) // 8))  # at most 8 labels
    ax.set_yticks(range(0, len(ids), step))
    ax.set_yticklabels([str(ids[k]) for k in range(0, len(ids), step)])
    ax.set_ylim(-0.6, len(ids) - 0.4)
    ax.set_ylabel("robot id")
    ax.set_title(r"emergency stop ($\theta < 1$: a neighbour closer than $2\tilde r + \epsilon$, Def. 4)", fontsize=12)
    ax.grid(False)
    ax = axes[4]
    ax.plot(team["t"], team["emergency"], color="tab:red", label="emergency stop")
    ax.plot(team["t"], team["yielding"], color="tab:orange", label=r"yielding (some $\xi < 1$, $\theta = 1$)")
    ax.set_ylabel("robots")
    ax.set_xlabel("t [s]")
    top = max(1, int(np.max(team["emergency"])), int(np.max(team["yielding"])))
    ax.set_ylim(0, top * 1.1 + 0.2)
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True, nbins=5))  # counts: whole robots
    if len(ids) > 10:
        ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), ncol=2, borderaxespad=0.0, fontsize=9)  # above: off the data
    else:
        outside_legend(ax, fontsize=9)
    drawn = f" ({len(ids)} of {info['robots']} robots drawn)" if len(ids) < info["robots"] else ""
    axes[0].set_title(f"{info['name']}: modulation of eq. (5) per robot{drawn}")
    axes[0].set_xlim(t_all.min(), t_all.max())
    if rec["key"] == "legend":
        fig.tight_layout()
    rec["team_max_emergency"] = int(np.max(team["emergency"]))
    rec["team_max_yielding"] = int(np.max(team["yielding"]))
    fig.canvas.draw()
    rec["team_yticks"] = [float(v) for v in axes[4].get_yticks() if axes[4].get_ylim()[0] <= v <= axes[4].get_ylim()[1]]
    layout_record(fig, rec)
    save(fig, out, "modulation", formats, rec)
    return rec


def fig_vehicles(info, paths, veh, out, formats):
    """A quadrotor run's tracking: tilt, thrust over weight, velocity and position error per vehicle."""
    ids = [int(i) for i in info["drawn_ids"]]
    colours = robot_colours(len(ids))
    fig, axes = plt.subplots(4, 1, figsize=MOD_SIZE, sharex=True)
    rows = [("tilt_deg", "tilt [deg]"), ("thrust", r"thrust / $mg$"), ("velocity_error", r"$|v_{cmd} - \dot q|$ [m/s]"),
            ("position_error", r"$|q_d - q|$ [m]")]
    rec = {"robots": ids, "max_tilt_deg": {}, "max_velocity_error": {}, "max_thrust": {}}
    weight = info.get("weight") or 1.0
    for ax, (col, label) in zip(axes, rows):
        for colour, rid in zip(colours, ids):
            k = veh["id"] == rid
            v = veh[col][k] / (weight if col == "thrust" else 1.0)
            ax.plot(veh["t"][k], v, color=colour, lw=1.1)
        ax.set_ylabel(label)
    axes[1].axhline(1.0, color="black", ls="--", lw=1.2)
    for rid in ids:
        k = veh["id"] == rid
        rec["max_tilt_deg"][str(rid)] = float(np.max(veh["tilt_deg"][k]))
        rec["max_velocity_error"][str(rid)] = float(np.max(veh["velocity_error"][k]))
        rec["max_thrust"][str(rid)] = float(np.max(veh["thrust"][k]))
    if len(ids) > 10:
        fig.subplots_adjust(left=0.1, right=0.86, top=0.96, bottom=0.05, hspace=0.25)
    handles = key_robots(fig, list(axes), ids, colours, rec)
    if handles:
        outside_legend(axes[0], handles=handles, fontsize=9)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{info['name']}: vehicle tracking (vehicle_state.csv)")
    axes[0].set_xlim(float(np.min(veh["t"])), float(np.max(veh["t"])))
    if rec["key"] == "legend":
        fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "vehicles", formats, rec)
    return rec


def fig_idle(info, idle, out, formats):
    w = info["surveillance"]
    rec = {"bins": int(len(idle["s"])), "max_idle": w["max_idle"], "ideal_idle": w["ideal_idle"]}
    fig, ax = plt.subplots(figsize=SIZE)
    s, mx, mean = idle["s"], idle["max_idle"], idle["mean_idle"]
    ax.plot(s, mx, color="tab:red", label="longest idle time of the bin")
    ax.plot(s, mean, color="tab:blue", label="mean idle time of the bin")
    if w["ideal_idle"] is not None:
        ax.axhline(w["ideal_idle"], color="black", ls="--", label=r"$L / (N v)$: evenly spaced")
    open_s = s[np.isnan(mx)]
    if len(open_s):
        ax.plot(open_s, np.zeros_like(open_s), "|", color="grey", ms=12, label="open (passed < 2 times)")
    ax.set_xlim(0, w["length"])
    known = [v for v in list(mx[np.isfinite(mx)]) + [w["ideal_idle"]] if v is not None]
    ax.set_ylim(bottom=0, top=1.1 * max(known) if known else None)  # lines off the frame
    ax.set_xlabel("arc length s along $\\Gamma$ [m]")
    ax.set_ylabel("idle time [s]")
    since = "" if w["from"] is None else f" from t = {w['from']:.2f} s"
    ax.set_title(f"{info['name']}: idle time along $\\Gamma${since}")
    outside_legend(ax, fontsize=10)
    rec["open"] = int(len(open_s))
    fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "idle", formats, rec)
    return rec


def fig_idle3d(info, idle, out, formats):
    rec = {"bins": int(len(idle["s"]))}
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    x, y, z, v = idle["x"], idle["y"], idle["z"], idle["max_idle"]
    known = ~np.isnan(v)
    vmax = float(np.nanmax(v)) if known.any() else 1.0
    cmap = plt.get_cmap("plasma")
    norm = matplotlib.colors.Normalize(vmin=0.0, vmax=vmax)
    n = len(x)
    for k in range(n):  # one segment per bin, between neighbouring centres
        k1 = (k + 1) % n
        c = cmap(norm(v[k])) if known[k] else (0.6, 0.6, 0.6, 1.0)
        ax.plot([x[k], x[k1]], [y[k], y[k1]], [z[k], z[k1]], color=c, lw=3)
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.subplots_adjust(left=0.0, right=0.84, bottom=0.04, top=0.93)
    fig.colorbar(sm, cax=colorbar_axes(fig), label="longest idle time [s]")
    label_3d(ax)
    equal_aspect_3d(ax, x, y, z, rec)
    ax.set_title(f"{info['name']}: $\\Gamma$ coloured by idle time (grey: open)")
    rec["max_idle"] = vmax if known.any() else None
    layout_record(fig, rec)
    save(fig, out, "idle3d", formats, rec)
    return rec


RUN_STYLES = ["-", "--", ":", "-."]


def run_labels(infos):
    """One label per run: its scenario name and model, with its folder when names repeat."""
    labels = [f"{i['name']} ({i['model']})" for i in infos]
    if len(set(labels)) < len(labels):
        labels = [f"{l}: {os.path.basename(os.path.normpath(i['run_dir']))}" for l, i in zip(labels, infos)]
    return labels


def compare_figures(infos, metrics, out, formats, log, idles=None):
    """Several runs' metrics on one figure each (the paper's Fig. 8: kinematic against dynamic)."""
    labels = run_labels(infos)
    colours = [plt.get_cmap("tab10")(k % 10) for k in range(len(infos))]
    figures = {}

    def one(name, column, ylabel, title, refs):
        fig, ax = plt.subplots(figsize=SIZE)
        rec = {"runs": []}
        t_lo, t_hi = np.inf, -np.inf
        for k, (info, m) in enumerate(zip(infos, metrics)):
            t, v = m["t"], m[column]
            ok = np.isfinite(v)
            ax.plot(t[ok], v[ok], color=colours[k], ls=RUN_STYLES[k % len(RUN_STYLES)], lw=1.7, label=labels[k])
            r = {"label": labels[k], "name": info["name"], "model": info["model"], "run_dir": info["run_dir"],
                 "points": int(np.count_nonzero(ok))}
            if np.any(ok):
                kmin = int(np.nanargmin(np.where(ok, v, np.inf)))
                r.update({"first": float(v[ok][0]), "last": float(v[ok][-1]), "min": float(v[kmin]),
                          "t_at_min": float(t[kmin]), "max": float(np.nanmax(v[ok]))})
            rec["runs"].append(r)
            t_lo, t_hi = min(t_lo, float(t[0])), max(t_hi, float(t[-1]))
        rec["lines"] = {}
        for label, value, style in refs:
            ax.axhline(value, **style, label=label)
            rec["lines"][label] = value
        if log and column == "W":
            ax.set_yscale("log")
        ax.set_xlim(t_lo, t_hi)
        if column != "W":
            top = max([r.get("max", 0.0) for r in rec["runs"]] + [v for _, v, _ in refs])
            ax.set_ylim(bottom=0, top=1.08 * top)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        outside_legend(ax, fontsize=10)
        rec["log"] = bool(log and column == "W")
        fig.tight_layout()
        layout_record(fig, rec)
        save(fig, out, name, formats, rec)
        figures[name] = rec

    one("compare_W", "W", r"$W = \sum_i (\alpha_1^2 + \alpha_2^2)$  (eq. 6)", "W(t) of each run (Fig. 8a)", [])
    # Reference lines: every distinct value among the runs' teams.
    refs = []
    seen = set()
    for info in infos:
        rt, eps, rb = info["augmented_radius"], info["epsilon"], info["max_body_radius"]
        for label, value, style in [
                (r"$r_i + r_j$ = %.3g m (collision)" % (2 * rb), 2 * rb, dict(color="tab:red", ls="-", lw=1.3)),
                (r"$2\tilde r$ = %.3g m" % (2 * rt), 2 * rt, dict(color="black", ls="--", lw=1.3)),
                (r"$2\tilde r + \epsilon$ = %.3g m" % (2 * rt + eps), 2 * rt + eps, dict(color="gray", ls=":", lw=1.6))]:
            if label not in seen:
                seen.add(label)
                refs.append((label, value, style))
        R = info.get("min_sensing_radius")
        if R is not None and ("R", R) not in seen:
            seen.add(("R", R))
            refs.append((r"$R_i$ = %.3g m (sensing)" % R, R, dict(color="tab:green", ls="-.", lw=1.4)))
    one("compare_min_distance", "min_distance", "smallest distance between robots [m]",
        "smallest pairwise distance of each run (Fig. 8b)", refs)
    refs = []
    for info in infos:
        nv = info["robots"] * info["v_max"]
        label = r"$N\,v_{max}$ = %.3g m/s" % nv
        if all(label != r[0] for r in refs):
            refs.append((label, nv, dict(color="black", ls="--", lw=1.3)))
    one("compare_sum_speed", "sum_speed", "sum of speeds [m/s]", "sum of speeds of each run (Fig. 8c)", refs)
    if idles is not None and all(i is not None for i in idles):
        figures["compare_idle"] = fig_compare_idle(infos, idles, labels, colours, out, formats)
    return figures, labels


def fig_compare_idle(infos, idles, labels, colours, out, formats):
    """Each run's longest idle time per bin along Gamma (arc length as a fraction of its L) and its
    L / (N v) dashed: with and without even spacing on one figure."""
    fig, ax = plt.subplots(figsize=SIZE)
    rec = {"runs": []}
    top = 0.0
    for k, (info, idle) in enumerate(zip(infos, idles)):
        w = info["surveillance"]
        s, mx = idle["s"] / w["length"], idle["max_idle"]
        ax.plot(s, mx, color=colours[k], ls=RUN_STYLES[k % len(RUN_STYLES)], lw=1.7, label=info["name"])
        r = {"label": labels[k], "name": info["name"], "max_idle": w["max_idle"], "ideal_idle": w["ideal_idle"],
             "bins": int(len(s))}
        if w["ideal_idle"] is not None:
            ax.axhline(w["ideal_idle"], color=colours[k], ls=(0, (2, 2)), lw=1.2,
                       label=f"$L / (N v)$ = {w['ideal_idle']:.3g} s")
        top = max([top] + [v for v in (w["max_idle"], w["ideal_idle"]) if v is not None])
        rec["runs"].append(r)
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0, top=1.1 * top if top > 0 else None)
    ax.set_xlabel("arc length along $\\Gamma$, as a fraction of its length $L$")
    ax.set_ylabel("longest idle time of the bin [s]")
    ax.set_title("idle time along $\\Gamma$ of each run (dotted: its $L / (N v)$)")
    outside_legend(ax, fontsize=9)
    fig.tight_layout()
    layout_record(fig, rec)
    save(fig, out, "compare_idle", formats, rec)
    return rec


def write_index(out, side):
    tmp = os.path.join(out, "figures.json.partial")
    with open(tmp, "w") as fh:
        json.dump(side, fh, indent=2)
        fh.write("\n")
    os.replace(tmp, os.path.join(out, "figures.json"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, action="append",
                    help="folder prepared by `perimeter plot` (several: the runs overlaid)")
    ap.add_argument("--out", required=True, help="folder the figures are written to (a run folder, or --out)")
    ap.add_argument("--format", default="png", help="comma-separated: png, svg, pdf")
    ap.add_argument("--log", action="store_true", help="W(t) on a log axis")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    formats = [f for f in a.format.split(",") if f]
    for f in formats:
        if f not in ("png", "svg", "pdf"):
            sys.exit(f"perimeter_plot.py: unknown format '{f}' (png, svg, pdf)")
    style()
    infos, metrics_of = [], []
    for d in a.data:
        with open(os.path.join(d, "info.json")) as fh:
            infos.append(json.load(fh))
        metrics_of.append(load_csv(os.path.join(d, "metrics.csv")))
    if len(a.data) > 1:
        idles = [load_csv(os.path.join(d, "idle.csv")) if i.get("surveillance") and
                 os.path.exists(os.path.join(d, "idle.csv")) else None for d, i in zip(a.data, infos)]
        figures, labels = compare_figures(infos, metrics_of, a.out, formats, a.log, idles)
        write_index(a.out, {"runs": [{"label": l, "name": i["name"], "model": i["model"], "run_dir": i["run_dir"]}
                                     for l, i in zip(labels, infos)], "figures": figures})
        if not a.quiet:
            names = ", ".join(n + "." + "/".join(formats) for n in figures)
            print(f"wrote {a.out}/: {names}, figures.json ({len(infos)} runs: {'; '.join(labels)})")
        return
    info, metrics = infos[0], metrics_of[0]
    has_trajectory = info.get("trajectory", True)
    curve_path = os.path.join(a.out, "curve.csv")
    curve = load_csv(curve_path) if os.path.exists(curve_path) else None
    figures, not_drawn = {}, {}
    if has_trajectory:
        paths = load_csv(os.path.join(a.data[0], "paths.csv"))
        team = load_csv(os.path.join(a.data[0], "team.csv"))
        figures["paths3d"] = fig_paths3d(info, paths, curve, a.out, formats)
    else:
        why = "the run folder has no trajectory (run with --trajectory csv or binary to draw it)"
        not_drawn = {"paths3d": why, "modulation": why}
    figures["W"] = fig_W(info, metrics, a.out, formats, a.log)
    figures["min_distance"] = fig_min_distance(info, metrics, a.out, formats)
    figures["sum_speed"] = fig_sum_speed(info, metrics, a.out, formats)
    if has_trajectory:
        figures["modulation"] = fig_modulation(info, paths, team, a.out, formats)
    veh_path = os.path.join(a.data[0], "vehicles.csv")
    if info.get("vehicles") and os.path.exists(veh_path):
        figures["vehicles"] = fig_vehicles(info, paths, load_csv(veh_path), a.out, formats)
    idle_path = os.path.join(a.data[0], "idle.csv")
    if info.get("surveillance") and os.path.exists(idle_path):
        idle = load_csv(idle_path)
        figures["idle"] = fig_idle(info, idle, a.out, formats)
        figures["idle3d"] = fig_idle3d(info, idle, a.out, formats)
    side = {"run": info["name"], "robots": info["robots"], "frames": info["frames"],
            "frame_stride": info["frame_stride"], "emergency_rule":
            "theta < 1 (Def. 4), recomputed from the logged positions: some robot j with "
            "Delta_ij <= R_i (Def. 1) and Delta_ij < 2 r~ + eps", "figures": figures}
    if not_drawn:
        side["not_drawn"] = not_drawn
    write_index(a.out, side)
    if not a.quiet:
        names = ", ".join(n + "." + "/".join(formats) for n in figures)
        print(f"wrote {a.out}/: {names}, figures.json")
    if not_drawn:
        # Said even with --quiet: the user asked for figures that cannot be drawn.
        print(f"perimeter plot: not drawn: {', '.join(not_drawn)}: {next(iter(not_drawn.values()))}", file=sys.stderr)


if __name__ == "__main__":
    main()
