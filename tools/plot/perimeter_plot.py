#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Draws the figures of a perimeter run in the style of Pimenta et al. 2013.

Run by `perimeter plot RUN_DIR`, which prepares the data (decimated, with
emergency-stop flags and Gamma traced: see src/perimeter/report/plot_data.hpp)
in a folder DATA and calls

    /usr/bin/python3 perimeter_plot.py --data DATA --out RUN_DIR [--format png,svg,pdf] [--log]

Needs Debian's python3-matplotlib and python3-numpy. One figure per file:
  paths3d       Fig. 6 (a-c): 3D paths, Gamma in black, start (o) and end (*)
  W             Fig. 6 (d-f) / Fig. 8 (a): W(t) of eq. (6) (--log: log axis)
  min_distance  Fig. 8 (b): smallest Delta_ij, with r_i + r_j, 2 r~ and 2 r~ + eps
  sum_speed     Fig. 8 (c): sum of speeds, with N v_max
  modulation    phi, lambda, rho (eq. (5)) per robot, and emergency stops
  idle          idle time of each bin of Gamma along its arc length, with L / (N v)
                (when summary.json has "surveillance"; docs/run_folder.md)
  idle3d        Gamma in 3D coloured by each bin's idle time (open bins grey)
Writes RUN_DIR/figures.json: for each figure its files, pixel size and the
values it drew (tests compare them with summary.json).
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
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


def fig_paths3d(info, paths, curve, out, formats):
    rec = {"robots": [], "starts": [], "ends": []}
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    if curve is not None and curve["x"].size:
        comp = curve["component"]
        for c in np.unique(comp):
            k = comp == c
            ax.plot(curve["x"][k], curve["y"][k], curve["z"][k], color="black", lw=2.4,
                    label=r"$\Gamma$" if c == comp[0] else None, zorder=1)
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
    # Legend entries for the markers (one each, not one per robot).
    ax.scatter([], [], [], color="white", marker="o", edgecolors="black", label="start")
    ax.scatter([], [], [], color="white", marker="*", s=110, edgecolors="black", label="end")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]", labelpad=10)
    xs = np.concatenate([paths["x"], curve["x"] if curve is not None else []])
    ys = np.concatenate([paths["y"], curve["y"] if curve is not None else []])
    zs = np.concatenate([paths["z"], curve["z"] if curve is not None else []])
    span = [max(1e-9, float(np.ptp(v))) for v in (xs, ys, zs)]
    # Equal scale on the three axes, as the paper's Fig. 6; a team spread far
    # in x, y keeps a z axis at least 15% of the widest side, to stay readable.
    span[2] = max(span[2], 0.15 * max(span))
    ax.set_box_aspect(span)
    ax.zaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    title = f"{info['name']}: {info['robots']} robots"
    if len(ids) < info["robots"]:
        title += f" ({len(ids)} drawn)"
    ax.set_title(title)
    ax.legend(loc="upper left")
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
    ax.set_xlabel("t [s]")
    ax.set_ylabel("smallest distance between robots [m]")
    ax.set_title(f"{info['name']}: smallest pairwise distance")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    ax.legend(loc="best")
    rec = {"points": int(np.count_nonzero(ok)), "lines": lines}
    if np.any(ok):
        k = int(np.nanargmin(np.where(ok, d, np.inf)))
        rec.update({"min": float(d[k]), "t_at_min": float(t[k]), "last": float(d[ok][-1])})
        ax.plot([t[k]], [d[k]], "o", color="tab:blue", ms=6)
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
    ax.legend(loc="lower right")
    rec = {"points": int(t.size), "N_v_max": nv, "last": float(s[-1]), "max": float(np.max(s))}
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
            ax.plot(t_all[k], paths[col][k], color=colour, lw=1.1, label=f"robot {rid}" if len(ids) <= 12 else None)
        ax.set_ylabel(label + " (eq. 5)")
        ax.set_ylim(-0.05, 1.05)
    if len(ids) <= 12:
        axes[0].legend(loc="lower right", ncol=min(6, len(ids)), fontsize=9)
    ax = axes[3]
    for row, (colour, rid) in enumerate(zip(colours, ids)):
        k = paths["id"] == rid
        t, f = t_all[k], paths["estop"][k]
        iv = estop_intervals(t, f)
        if iv:
            ax.broken_barh(iv, (row - 0.4, 0.8), facecolors="tab:red")
        rec["emergency_seconds"][str(rid)] = float(sum(d for _, d in iv))
        rec["emergency_frames"][str(rid)] = int(np.count_nonzero(f))
    step = max(1, -(-len(ids) // 12))  # at most 12 labels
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
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right", fontsize=10)
    drawn = f" ({len(ids)} of {info['robots']} robots drawn)" if len(ids) < info["robots"] else ""
    axes[0].set_title(f"{info['name']}: modulation of eq. (5) per robot{drawn}")
    axes[0].set_xlim(t_all.min(), t_all.max())
    fig.tight_layout()
    rec["team_max_emergency"] = int(np.max(team["emergency"]))
    rec["team_max_yielding"] = int(np.max(team["yielding"]))
    save(fig, out, "modulation", formats, rec)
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
    ax.set_ylim(bottom=0)
    ax.set_xlabel("arc length s along $\\Gamma$ [m]")
    ax.set_ylabel("idle time [s]")
    since = "" if w["from"] is None else f" from t = {w['from']:.2f} s"
    ax.set_title(f"{info['name']}: idle time along $\\Gamma${since}")
    ax.legend(loc="best")
    rec["open"] = int(len(open_s))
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
    fig.colorbar(sm, ax=ax, shrink=0.7, label="longest idle time [s]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{info['name']}: $\\Gamma$ coloured by idle time (grey: open)")
    rec["max_idle"] = vmax if known.any() else None
    save(fig, out, "idle3d", formats, rec)
    return rec


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="folder prepared by `perimeter plot`")
    ap.add_argument("--out", required=True, help="run folder (figures are written there)")
    ap.add_argument("--format", default="png", help="comma-separated: png, svg, pdf")
    ap.add_argument("--log", action="store_true", help="W(t) on a log axis")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    formats = [f for f in a.format.split(",") if f]
    for f in formats:
        if f not in ("png", "svg", "pdf"):
            sys.exit(f"perimeter_plot.py: unknown format '{f}' (png, svg, pdf)")
    style()
    with open(os.path.join(a.data, "info.json")) as fh:
        info = json.load(fh)
    metrics = load_csv(os.path.join(a.data, "metrics.csv"))
    paths = load_csv(os.path.join(a.data, "paths.csv"))
    team = load_csv(os.path.join(a.data, "team.csv"))
    curve_path = os.path.join(a.out, "curve.csv")
    curve = load_csv(curve_path) if os.path.exists(curve_path) else None
    figures = {
        "paths3d": fig_paths3d(info, paths, curve, a.out, formats),
        "W": fig_W(info, metrics, a.out, formats, a.log),
        "min_distance": fig_min_distance(info, metrics, a.out, formats),
        "sum_speed": fig_sum_speed(info, metrics, a.out, formats),
        "modulation": fig_modulation(info, paths, team, a.out, formats),
    }
    idle_path = os.path.join(a.data, "idle.csv")
    if info.get("surveillance") and os.path.exists(idle_path):
        idle = load_csv(idle_path)
        figures["idle"] = fig_idle(info, idle, a.out, formats)
        figures["idle3d"] = fig_idle3d(info, idle, a.out, formats)
    side = {"run": info["name"], "robots": info["robots"], "frames": info["frames"],
            "frame_stride": info["frame_stride"], "emergency_rule":
            "theta < 1 (Def. 4), recomputed from the logged positions: some robot j with "
            "Delta_ij <= R_i (Def. 1) and Delta_ij < 2 r~ + eps", "figures": figures}
    tmp = os.path.join(a.out, "figures.json.partial")
    with open(tmp, "w") as fh:
        json.dump(side, fh, indent=2)
        fh.write("\n")
    os.replace(tmp, os.path.join(a.out, "figures.json"))
    if not a.quiet:
        names = ", ".join(n + "." + "/".join(formats) for n in figures)
        print(f"wrote {a.out}/: {names}, figures.json")


if __name__ == "__main__":
    main()
