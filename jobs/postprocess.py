"""Figures and tables of a retina sweep (the paper's Figs. 3-7) from the run outputs.

Usage:
    /usr/bin/python3 jobs/postprocess.py <sweep_dir> [--out <figure_dir>] [--convergence <dir> ...] [--dpi 120]

Inputs
    <sweep_dir> holds one subdirectory per case (a directory that itself holds a
    summary.json is taken as a single case). Each case directory may contain
    summary.json, timeseries.csv, periods.csv and fields_NNNNNN.h5 snapshots (see
    docs/OUTPUT.md). A case's parameters are read from its summary.json:
    alpha = parameters.inputs.alpha_deg, H = wall.buckle_height,
    T = parameters.derived.period_T. Directories without a summary.json, cases
    whose status starts with "failed" and cases missing the files a figure needs
    are skipped (with a printed line saying why); every other figure is still
    made. When several directories hold the same (alpha, H), the completed one
    with the most periods (and the needed files) is used.
    Each --convergence <dir> is a sweep-like directory of runs of the same
    case(s) on different grids (grid.refine) or time steps (run.dt).

Outputs (in --out, default <sweep_dir>/figures)
    fig3_snapshots_alpha8.png, fig4_snapshots_alpha15.png
        pressure (colour, RdBu_r, symmetric range clipped to [-4, 4]), streamlines,
        wall and flaps at t/T = 0, 1/8, 1/4, 3/8, 1/2 of the last complete period
        covered by the snapshots (rows) for H = 0, 1/12, 1/6 (columns).
    fig5_hbar_alpha8.png, fig6_hbar_alpha15.png
        hbar_i / hbar_i0 of the left and right flaps over the last complete period
        of each run, one curve per H (flat wall dashed red).
    fig7_hhat_vs_H.png, fig7_hhat_normalised_vs_H.png
        hhat_i (mean over the last periods when available, else the last period's,
        error bars = standard deviation over those periods) against H, per alpha.
    convergence.png (with --convergence)
        hhat, hhat_left, hhat_right against grid.refine and against run.dt.
    results.csv, results.md
        one row per case (sorted by alpha, then H), including failed ones.
The list of files written is printed at the end.
"""
import argparse
import csv
import json
import math
import os
import re
import sys
from dataclasses import dataclass, field

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

DPI = 120
H_COLUMNS = ((0.0, "0"), (1.0 / 12.0, "1/12"), (1.0 / 6.0, "1/6"))
H_TOL = 1e-3
ALPHA_TOL = 1e-3
PHASES = ((0.0, "0"), (0.125, "1/8"), (0.25, "1/4"), (0.375, "3/8"), (0.5, "1/2"))
WINDOW = (1.5, 4.5, 0.0, 1.2)  # x0, x1, y0, y1 of the snapshot panels
P_CLIP = 4.0
P_PERCENTILE = 99.5  # robust |p| maximum (the immersed boundaries make isolated spikes)
STREAM_GRID = (151, 61)  # uniform resampling grid (nx, ny) of the zoom window for streamplot
ALPHA_COLOURS = {8.0: "tab:blue", 12.0: "tab:green", 15.0: "tab:orange"}
SNAPSHOT_FIGURES = ((8.0, "fig3_snapshots_alpha8.png"), (15.0, "fig4_snapshots_alpha15.png"))
HBAR_FIGURES = ((8.0, "fig5_hbar_alpha8.png"), (15.0, "fig6_hbar_alpha15.png"))
SNAPSHOT_RE = re.compile(r"^fields_(\d{6})\.h5$")
TABLE_COLUMNS = ("alpha_deg", "H", "status", "periods", "periodic", "hhat_left", "hhat_right", "hhat",
                 "hhat_left_normalised", "hhat_right_normalised", "hhat_left_std", "hhat_right_std",
                 "reynolds", "period_T", "case")
FLAP_STYLE = {"flap_left": ("tab:green", "left flap"), "flap_right": ("darkviolet", "right flap")}


# --------------------------------------------------------------------------- reading

def num(x):
    """x as a float; NaN for None, booleans and anything not numeric."""
    if isinstance(x, bool) or x is None:
        return math.nan
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def dig(d, *keys):
    """d[k0][k1]...; None when a level is missing or not a dict."""
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def load_json(path):
    """The JSON object in path, or None (with the reason) when unreadable."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        return None, str(e)
    return (data, "") if isinstance(data, dict) else (None, "not a JSON object")


@dataclass
class Case:
    """One case output directory and what its summary.json says about it."""
    path: str
    summary: dict
    name: str = ""
    alpha: float = math.nan
    H: float = math.nan
    T: float = math.nan
    status: str = ""
    periods: float = math.nan
    snapshots: list = field(default_factory=list)  # [(time, path)] sorted by time

    @property
    def usable(self):
        return not self.status.startswith("failed")

    def has(self, filename):
        return os.path.isfile(os.path.join(self.path, filename))


def fmt_g(x):
    return "?" if not math.isfinite(x) else "%.4g" % x


def read_case(path):
    """The Case in directory path, or (None, reason)."""
    summary_path = os.path.join(path, "summary.json")
    if not os.path.isfile(summary_path):
        return None, "no summary.json"
    s, why = load_json(summary_path)
    if s is None:
        return None, "unreadable summary.json (%s)" % why
    c = Case(path=path, summary=s, name=os.path.basename(os.path.normpath(path)))
    c.alpha = num(dig(s, "parameters", "inputs", "alpha_deg"))
    c.H = num(dig(s, "wall", "buckle_height"))
    c.T = num(dig(s, "parameters", "derived", "period_T"))
    c.status = str(s.get("status") or "unknown")
    c.periods = num(s.get("periods"))
    c.snapshots = list_snapshots(path)
    return c, ""


def read_sweep_or_exit(who, sweep_dir, exclude=()):
    """read_sweep's cases; ends the script with an error if sweep_dir is missing, no directory, or holds none."""
    if not os.path.exists(sweep_dir):
        sys.exit("%s: error: %s does not exist" % (who, sweep_dir))
    if not os.path.isdir(sweep_dir):
        sys.exit("%s: error: %s is not a directory (give a sweep's output directory)" % (who, sweep_dir))
    cases = read_sweep(sweep_dir, exclude)
    if not cases:
        sys.exit("%s: error: no case runs in %s (a case is a directory with summary.json)" % (who, sweep_dir))
    return cases


def read_sweep(sweep_dir, exclude=()):
    """Cases of a sweep directory (or the directory itself if it is a case); prints what it skips."""
    own, _ = read_case(sweep_dir)
    if own is not None:
        return [own]
    cases = []
    excluded = {os.path.realpath(e) for e in exclude}
    try:
        entries = sorted(os.listdir(sweep_dir))
    except OSError as e:
        print("skipped %s: %s" % (sweep_dir, e))
        return cases
    for entry in entries:
        path = os.path.join(sweep_dir, entry)
        if entry.startswith(".") or not os.path.isdir(path) or os.path.realpath(path) in excluded:
            continue
        c, why = read_case(path)
        if c is None:
            print("skipped %s: %s" % (path, why))
            continue
        if not math.isfinite(c.alpha) or not math.isfinite(c.H):
            print("note: %s has no alpha or H in summary.json (status %s)" % (path, c.status))
        cases.append(c)
    return cases


def list_snapshots(path):
    """[(time, file)] of the fields_NNNNNN.h5 snapshots in path, sorted by time (unreadable ones left out)."""
    out = []
    try:
        names = sorted(n for n in os.listdir(path) if SNAPSHOT_RE.match(n))
    except OSError:
        return out
    for n in names:
        f = os.path.join(path, n)
        try:
            with h5py.File(f, "r") as h:
                t = num(h.attrs.get("time"))
        except (OSError, KeyError) as e:
            print("skipped snapshot %s: %s" % (f, e))
            continue
        if math.isfinite(t):
            out.append((t, f))
    out.sort()
    return out


def read_columns(path):
    """Columns of a CSV file with a header row, as {name: float array}; malformed rows are dropped."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header = [h.strip() for h in rows[0]]
    data = []
    for r in rows[1:]:
        if len(r) != len(header):
            continue  # e.g. a half-written last line
        try:
            data.append([float(x) for x in r])
        except ValueError:
            continue
    arr = np.array(data, dtype=float).reshape(-1, len(header))
    return {h: arr[:, k] for k, h in enumerate(header)}


def hhat_values(summary, normalised=False):
    """{left, right, both, left_std, right_std}: means over the last periods when present,
    else the last period's values (each value falls back on its own)."""
    suffix = "_normalised" if normalised else ""
    out, sources = {}, {}
    for key, name in (("left", "hhat_left"), ("right", "hhat_right"), ("both", "hhat")):
        mean, last = num(summary.get(name + "_mean" + suffix)), num(summary.get(name + suffix))
        out[key] = mean if math.isfinite(mean) else last
        sources[key] = "mean" if math.isfinite(mean) else "last" if math.isfinite(last) else "none"
    mixed = len(set(sources.values())) > 1
    if (mixed or not math.isfinite(out["both"])) and math.isfinite(out["left"]) and math.isfinite(out["right"]):
        out["both"] = 0.5 * (out["left"] + out["right"])  # consistent with the two values shown
    for side in ("left", "right"):  # the spread of the periods averaged (none for a last-period value)
        std = num(summary.get("hhat_%s_std" % side)) if sources[side] == "mean" else math.nan
        hbar0 = num(summary.get("hbar_%s0" % side))
        if normalised:
            std = std / hbar0 if math.isfinite(hbar0) and hbar0 > 0 else math.nan
        out[side + "_std"] = std
    return out


# --------------------------------------------------------------------------- choosing cases and times

def close(a, b, tol):
    return math.isfinite(a) and abs(a - b) <= tol


def pick_case(cases, alpha, H, need=None, what=""):
    """The best usable case with this alpha and H (and need(case) true), or None; notes duplicates."""
    found = [c for c in cases if c.usable and close(c.alpha, alpha, ALPHA_TOL) and close(c.H, H, H_TOL)]
    ok = [c for c in found if need is None or need(c)]
    if not ok:
        return None
    ok.sort(key=lambda c: (c.status == "completed", c.periods if math.isfinite(c.periods) else -1, c.name),
            reverse=True)
    if len(ok) > 1:
        print("note: %d cases for alpha=%s H=%s%s: using %s (not %s)" % (
            len(ok), fmt_g(alpha), fmt_g(H), " (" + what + ")" if what else "", ok[0].path,
            ", ".join(c.name for c in ok[1:])))
    return ok[0]


def distinct(values, tol):
    """The finite values, sorted, with those within tol of a previous one dropped."""
    out = []
    for v in sorted(v for v in values if math.isfinite(v)):
        if not out or v - out[-1] > tol:
            out.append(v)
    return out


def last_period_start(t_max, T):
    """Start of the last complete period ending at or before t_max (negative if there is none)."""
    return math.floor(t_max / T - 1.0 + 1e-9) * T


def choose_snapshots(case):
    """For each phase: (phase label, time, file, note) of the snapshot closest to t0 + phase*T."""
    times = np.array([t for t, _ in case.snapshots])
    T = case.T
    t0 = last_period_start(times[-1], T)
    notes = []
    if t0 < times[0] - 1e-9 * T:
        t0 = max(0.0, math.floor(times[0] / T + 1e-9) * T)
        notes.append("snapshots (t/T %.3f to %.3f) do not cover a full period; using the closest ones"
                     % (times[0] / T, times[-1] / T))
    chosen = []
    for phase, label in PHASES:
        target = t0 + phase * T
        k = int(np.argmin(np.abs(times - target)))
        off = (times[k] - target) / T
        note = "" if abs(off) < 1e-3 else "closest available, off by %+.3f T" % off
        chosen.append((label, times[k], case.snapshots[k][1], note))
    return t0, chosen, notes


# --------------------------------------------------------------------------- snapshot figures

def cell_faces(centres, faces):
    """The face coordinates, from the file or as midpoints of the centres."""
    if faces is not None and len(faces) == len(centres) + 1:
        return faces
    mid = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[2 * centres[0] - mid[0]], mid, [2 * centres[-1] - mid[-1]]])


def read_optional(h, name):
    return h[name][()] if name in h else None


def load_snapshot(path):
    """Pressure, velocity and bodies of one snapshot, cut to (a margin around) the zoom window."""
    x0, x1, y0, y1 = WINDOW
    with h5py.File(path, "r") as h:
        xc, yc = h["coordinates/x_centre"][()], h["coordinates/y_centre"][()]
        xf = cell_faces(xc, read_optional(h, "coordinates/x_face"))
        yf = cell_faces(yc, read_optional(h, "coordinates/y_face"))
        i = np.nonzero((xf[1:] >= x0 - 0.1) & (xf[:-1] <= x1 + 0.1))[0]
        j = np.nonzero((yf[1:] >= y0 - 0.1) & (yf[:-1] <= y1 + 0.1))[0]
        si, sj = slice(i[0], i[-1] + 1), slice(j[0], j[-1] + 1)
        vel = h["velocity"][sj, si, :2]
        snap = {"time": num(h.attrs.get("time")), "xc": xc[si], "yc": yc[sj],
                "xf": xf[i[0]:i[-1] + 2], "yf": yf[j[0]:j[-1] + 2],
                "p": h["p"][sj, si], "u": vel[..., 0], "v": vel[..., 1], "bodies": {}}
        for name in ("wall", "flap_left", "flap_right"):
            X = read_optional(h, "bodies/%s/X" % name)
            if X is not None and X.ndim == 2 and X.shape[1] >= 2:
                snap["bodies"][name] = X[:, :2]
    return snap


def interp_weights(src, dst):
    """Indices k and weights w with f(dst) = (1 - w) f[k] + w f[k + 1] (clamped at the ends)."""
    k = np.clip(np.searchsorted(src, dst) - 1, 0, len(src) - 2)
    w = np.clip((dst - src[k]) / (src[k + 1] - src[k]), 0.0, 1.0)
    return k, w


def resample(xc, yc, f, xs, ys):
    """f[j][i] given at (xc[i], yc[j]) interpolated bilinearly onto the grid (xs, ys)."""
    ki, wi = interp_weights(xc, xs)
    kj, wj = interp_weights(yc, ys)
    rows = f[kj, :] * (1 - wj)[:, None] + f[kj + 1, :] * wj[:, None]
    return rows[:, ki] * (1 - wi)[None, :] + rows[:, ki + 1] * wi[None, :]


def window_abs_max(snap):
    """Robust max |p| inside the zoom window."""
    x0, x1, y0, y1 = WINDOW
    inside = np.ix_((snap["yc"] >= y0) & (snap["yc"] <= y1), (snap["xc"] >= x0) & (snap["xc"] <= x1))
    p = np.abs(snap["p"][inside])
    p = p[np.isfinite(p)]
    return float(np.percentile(p, P_PERCENTILE)) if p.size else 0.0


def draw_snapshot(ax, snap, vmax):
    """Pressure colour map, streamlines, wall and flaps of one snapshot on ax; returns the colour mesh."""
    x0, x1, y0, y1 = WINDOW
    mesh = ax.pcolormesh(snap["xf"], snap["yf"], np.clip(snap["p"], -vmax, vmax), cmap="RdBu_r",
                         vmin=-vmax, vmax=vmax, shading="flat", rasterized=True)
    xs, ys = np.linspace(x0, x1, STREAM_GRID[0]), np.linspace(y0, y1, STREAM_GRID[1])
    u = np.nan_to_num(resample(snap["xc"], snap["yc"], snap["u"], xs, ys))
    v = np.nan_to_num(resample(snap["xc"], snap["yc"], snap["v"], xs, ys))
    if np.any(u) or np.any(v):
        ax.streamplot(xs, ys, u, v, density=1.1, color="0.15", linewidth=0.5, arrowsize=0.6)
    bodies = snap["bodies"]
    if "wall" in bodies:
        ax.plot(bodies["wall"][:, 0], bodies["wall"][:, 1], color="black", lw=2.5, solid_capstyle="butt")
    for name, (colour, _) in FLAP_STYLE.items():
        if name in bodies:
            ax.plot(bodies[name][:, 0], bodies[name][:, 1], color=colour, lw=3.0, solid_capstyle="round")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    return mesh


def empty_panel(ax, note):
    x0, x1, y0, y1 = WINDOW
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_facecolor("0.93")
    ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3", wrap=True)


def snapshot_columns(cases, alpha):
    """Per H column: (case, (t0, chosen snapshots)) or (None, reason); prints the choice."""
    columns = []
    for H, label in H_COLUMNS:
        c = pick_case(cases, alpha, H, need=lambda c: c.snapshots and math.isfinite(c.T) and c.T > 0,
                      what="snapshots")
        if c is None:
            why = "no usable case" if pick_case(cases, alpha, H) is None else "no snapshots / period_T"
            print("fig alpha=%g: column H=%s empty (%s)" % (alpha, label, why))
            columns.append((None, why))
            continue
        t0, chosen, notes = choose_snapshots(c)
        for n in notes:
            print("fig alpha=%g H=%s: %s" % (alpha, label, n))
        for phase, t, f, note in chosen:
            print("  alpha=%g H=%s t/T=%s -> %s (t = %.4g, t/T = %.4f)%s" % (
                alpha, label, phase, os.path.relpath(f, c.path), t, t / c.T, "  [" + note + "]" if note else ""))
        columns.append((c, (t0, chosen)))
    return columns


def snapshot_axes():
    """Figure, the phases x H grid of panels (shared axes) and a thin axis below for the legend."""
    fig = plt.figure(figsize=(13.5, 9.4), constrained_layout=True)
    gs = fig.add_gridspec(len(PHASES) + 1, len(H_COLUMNS), height_ratios=[1] * len(PHASES) + [0.12])
    axes = np.empty((len(PHASES), len(H_COLUMNS)), dtype=object)
    for row in range(len(PHASES)):
        for col in range(len(H_COLUMNS)):
            first = axes[0, 0] if row or col else None
            axes[row, col] = fig.add_subplot(gs[row, col], sharex=first, sharey=first)
            if col:
                axes[row, col].tick_params(labelleft=False)
            if row < len(PHASES) - 1:
                axes[row, col].tick_params(labelbottom=False)
    legend_ax = fig.add_subplot(gs[len(PHASES), :])
    legend_ax.axis("off")
    return fig, axes, legend_ax


def snapshot_figure(cases, alpha, out):
    """Figs. 3-4: phases (rows) x H (columns) of pressure, streamlines and structures."""
    columns = snapshot_columns(cases, alpha)
    if all(c is None for c, _ in columns):
        print("skipped %s: no case with snapshots for alpha=%g" % (os.path.basename(out), alpha))
        return False
    data = {}
    for col, (c, info) in enumerate(columns):
        if c is None:
            continue
        for row, (_, _, f, _) in enumerate(info[1]):
            try:
                data[row, col] = load_snapshot(f)
            except (OSError, KeyError, IndexError, ValueError) as e:
                print("skipped snapshot %s: %s" % (f, e))
    vmax = min(P_CLIP, max([window_abs_max(s) for s in data.values()] + [1e-6]))
    fig, axes, legend_ax = snapshot_axes()
    mesh = None
    for col, (c, info) in enumerate(columns):
        axes[0, col].set_title("$H$ = %s" % H_COLUMNS[col][1] + ("" if c is None else "   (%s)" % c.name),
                               fontsize=11)
        for row in range(len(PHASES)):
            ax = axes[row, col]
            if (row, col) in data:
                mesh = draw_snapshot(ax, data[row, col], vmax)
                t0, chosen = info
                t = chosen[row][1]
                ax.text(0.01, 0.97, "t = %.4g, (t - t_start)/T = %.3f%s" % (t, (t - t0) / c.T + 0.0,
                                                                          " (closest)" if chosen[row][3] else ""),
                        transform=ax.transAxes, va="top", fontsize=7, color="0.1",
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))
            else:
                empty_panel(ax, "alpha = %g deg, H = %s:\n%s" % (alpha, H_COLUMNS[col][1],
                                                                 info if c is None else "snapshot unreadable"))
            if col == 0:
                ax.set_ylabel("$t/T$ = %s\n\n$y/L$" % PHASES[row][1])
            if row == len(PHASES) - 1:
                ax.set_xlabel("$x/L$")
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes.ravel()), shrink=0.5, pad=0.01, label="pressure p (dimensionless, zero mean)")
    handles = [Line2D([], [], color="black", lw=2.5, label="wall")]
    handles += [Line2D([], [], color=col, lw=3, label=lab) for col, lab in FLAP_STYLE.values()]
    handles.append(Line2D([], [], color="0.15", lw=0.8, label="streamlines"))
    legend_ax.legend(handles=handles, loc="center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle(r"$\alpha$ = %g$^\circ$: pressure and streamlines over the last complete period "
                 "(rows: phase t/T, columns: buckle height H)" % alpha, fontsize=12)
    fig.savefig(out)
    plt.close(fig)
    return True


# --------------------------------------------------------------------------- hbar figures

def last_period(case):
    """(t0, t, hbar_left_norm, hbar_right_norm) of the last complete period in timeseries.csv, or a reason."""
    try:
        cols = read_columns(os.path.join(case.path, "timeseries.csv"))
    except OSError as e:
        return "timeseries.csv unreadable (%s)" % e
    need = ("t", "hbar_left_norm", "hbar_right_norm")
    if any(n not in cols for n in need) or cols["t"].size == 0:
        return "timeseries.csv lacks %s or rows" % ", ".join(need)
    t = cols["t"]
    t0 = last_period_start(float(np.nanmax(t)), case.T)
    if t0 < -1e-9 * case.T:
        return "less than one period in timeseries.csv (t/T max %.3f)" % (np.nanmax(t) / case.T)
    sel = (t >= t0 - 1e-9 * case.T) & (t <= t0 + case.T * (1 + 1e-9))
    return t0, t[sel], cols["hbar_left_norm"][sel], cols["hbar_right_norm"][sel]


def h_colour(H, Hs_nonzero):
    """Dashed red for the flat wall, a viridis shade (by rank) for the others."""
    if abs(H) <= H_TOL:
        return "red", "--"
    k = Hs_nonzero.index(H) if H in Hs_nonzero else 0
    return plt.cm.viridis(0.15 + 0.7 * k / max(1, len(Hs_nonzero) - 1)), "-"


def hbar_figure(cases, alpha, out):
    """Figs. 5-6: hbar_i/hbar_i0 over the last complete period, one curve per H."""
    Hs = distinct([c.H for c in cases if c.usable and close(c.alpha, alpha, ALPHA_TOL)], H_TOL)
    curves = []
    for H in Hs:
        c = pick_case(cases, alpha, H, need=lambda c: c.has("timeseries.csv") and math.isfinite(c.T) and c.T > 0,
                      what="timeseries")
        if c is None:
            print("fig hbar alpha=%g: skipped H=%s (no timeseries.csv or period_T)" % (alpha, fmt_g(H)))
            continue
        res = last_period(c)
        if isinstance(res, str):
            print("fig hbar alpha=%g: skipped %s: %s" % (alpha, c.path, res))
            continue
        curves.append((H, c, res))
    if not curves:
        print("skipped %s: no usable timeseries for alpha=%g" % (os.path.basename(out), alpha))
        return False
    nonzero = [H for H, _, _ in curves if abs(H) > H_TOL]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True, constrained_layout=True)
    for H, c, (t0, t, left, right) in curves:
        colour, ls = h_colour(H, nonzero)
        label = "$H$ = %.4f%s (period %d)" % (H, " (flat)" if ls == "--" else "", round(t0 / c.T) + 1)
        for ax, y in zip(axes, (left, right)):
            ax.plot((t - t0) / c.T, y, color=colour, ls=ls, lw=1.8, label=label)
    for ax, side in zip(axes, ("left", "right")):
        ax.axhline(1.0, color="0.4", lw=0.8, ls=":")
        ax.set_xlim(0, 1)
        ax.set_xlabel(r"$(t - t_\mathrm{start})/T$   ($t_\mathrm{start}$: start of the last complete period)")
        ax.set_title("%s flap" % side.capitalize())
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"$\bar{h}_i/\bar{h}_{i0}$  (mean flap height / initial)")
    axes[1].legend(fontsize=9, loc="best")
    fig.suptitle(r"$\alpha$ = %g$^\circ$: flap height over the last complete period, by buckle height H" % alpha)
    fig.savefig(out)
    plt.close(fig)
    return True


# --------------------------------------------------------------------------- hhat figures

def hhat_points(cases, normalised):
    """{alpha: [(H, values)]} of the usable cases having hhat values (one per alpha, H)."""
    alphas = distinct([c.alpha for c in cases if c.usable], ALPHA_TOL)
    points = {}
    for a in alphas:
        Hs = distinct([c.H for c in cases if c.usable and close(c.alpha, a, ALPHA_TOL)], H_TOL)
        for H in Hs:
            c = pick_case(cases, a, H, need=lambda c: math.isfinite(hhat_values(c.summary)["left"]) or
                          math.isfinite(hhat_values(c.summary)["right"]), what="hhat")
            if c is None:
                if not normalised:
                    print("fig7: skipped alpha=%g H=%s (no hhat in summary.json)" % (a, fmt_g(H)))
                continue
            points.setdefault(a, []).append((H, hhat_values(c.summary, normalised)))
    return points


def hhat_figure(cases, normalised, out):
    """Fig. 7: hhat_i (mean +- std over the last periods) against H, one curve per alpha."""
    points = hhat_points(cases, normalised)
    if not points:
        print("skipped %s: no case with hhat values" % os.path.basename(out))
        return False
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True, constrained_layout=True)
    for k, (a, pts) in enumerate(sorted(points.items())):
        colour = ALPHA_COLOURS.get(round(a, 3), "C%d" % (k + 3))
        H = np.array([p[0] for p in pts])
        for ax, side in zip(axes, ("left", "right")):
            y = np.array([p[1][side] for p in pts])
            err = np.array([p[1][side + "_std"] for p in pts])
            ok = np.isfinite(y)
            ax.errorbar(H[ok], y[ok], yerr=np.where(np.isfinite(err), err, 0.0)[ok], color=colour, marker="o",
                        ms=6, lw=1.6, capsize=3, label=r"$\alpha$ = %g$^\circ$" % a)
            flat = ok & (np.abs(H) <= H_TOL)
            ax.plot(H[flat], y[flat], ls="none", marker="o", ms=13, mfc="none", mec=colour, mew=2)
    what = r"$\hat{h}_i/\bar{h}_{i0}$" if normalised else r"$\hat{h}_i$"
    for ax, side in zip(axes, ("left", "right")):
        ax.set_xlabel("buckle height $H/L$")
        ax.set_title("%s flap" % side.capitalize())
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(("%s  (period-mean flap height / initial)" if normalised else
                        "%s  (period-mean flap height, units of L)") % what)
    handles, labels = axes[1].get_legend_handles_labels()
    handles.append(Line2D([], [], ls="none", marker="o", ms=13, mfc="none", mec="0.3", mew=2))
    labels.append("flat wall ($H$ = 0)")
    axes[1].legend(handles, labels, fontsize=9, loc="best")
    fig.suptitle("Period-averaged flap height%s against buckle height (mean over the last periods, "
                 "error bars: std)" % (r", normalised by $\bar{h}_{i0}$," if normalised else ""))
    fig.savefig(out)
    plt.close(fig)
    return True


# --------------------------------------------------------------------------- convergence

def convergence_runs(dirs):
    """(case, hhat values, refine, dt) of the usable runs of the convergence directories."""
    runs = []
    for d in dirs:
        for c in read_sweep(d):
            v = hhat_values(c.summary)
            if not c.usable or not any(math.isfinite(v[k]) for k in ("left", "right", "both")):
                print("convergence: skipped %s (status %s, no hhat)" % (c.path, c.status))
                continue
            runs.append((c, v, num(dig(c.summary, "grid", "refine")), num(dig(c.summary, "run", "dt"))))
    return runs


def print_convergence_table(runs):
    print("\nconvergence runs:")
    fmt = "%-28s %6s %7s %6s %5s %5s %10s %7s %9s %9s %9s  %s"
    print(fmt % ("run", "alpha", "H", "refine", "nx", "ny", "dt", "periods", "hhat_L", "hhat_R", "hhat", "status"))
    for c, v, refine, dt in sorted(runs, key=lambda r: (r[0].alpha, r[0].H, r[2], -r[3] if math.isfinite(r[3]) else 0)):
        print(fmt % (c.name[:28], fmt_g(c.alpha), "%.4f" % c.H, fmt_g(refine), fmt_g(num(dig(c.summary, "grid", "nx"))),
                     fmt_g(num(dig(c.summary, "grid", "ny"))), "%.3e" % dt, fmt_g(c.periods),
                     "%.5f" % v["left"], "%.5f" % v["right"], "%.5f" % v["both"], c.status))
    print()


def study(runs, xi, fixed_i, fixed_name):
    """The runs of one case forming a study in column xi: the largest set with the other parameter
    (column fixed_i) fixed, or all of them (the other parameter varying too) when no such set has
    two values of xi; none when all runs share one value of xi. Returns (runs sorted by xi,
    description of what is fixed)."""
    if len({r[xi] for r in runs if math.isfinite(r[xi])}) < 2:
        return [], ""
    groups = {}
    for r in runs:
        if math.isfinite(r[xi]):
            groups.setdefault(float("%.6g" % r[fixed_i]), []).append(r)
    fixed, best = max(groups.items(), key=lambda kv: (len({r[xi] for r in kv[1]}), -kv[0]))
    if len({r[xi] for r in best}) < 2:
        best, desc = [r for r in runs if math.isfinite(r[xi])], "%s varying" % fixed_name
    else:
        desc = "%s = %.3g" % (fixed_name, fixed)
    return sorted(best, key=lambda r: r[xi]), desc


def convergence_figure(runs, out):
    """hhat, hhat_left, hhat_right against grid.refine (left, at fixed dt) and run.dt (right, on a
    fixed grid), one colour per case."""
    groups = {}
    for r in runs:
        groups.setdefault((round(r[0].alpha, 3), round(r[0].H, 4)), []).append(r)
    styles = (("both", "-", "o", r"$\hat{h}$ (mean of both)"), ("left", "--", "s", r"$\hat{h}_\mathrm{left}$"),
              ("right", ":", "^", r"$\hat{h}_\mathrm{right}$"))
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), sharey=True, constrained_layout=True)
    for ax, xi, fixed_i, fixed_name, what in ((axes[0], 2, 3, "dt", "grid"), (axes[1], 3, 2, "refine", "time step")):
        plotted = 0
        for k, ((a, H), rs) in enumerate(sorted(groups.items())):
            colour = "C%d" % k
            sel, desc = study(rs, xi, fixed_i, fixed_name)
            if not sel:
                continue
            plotted += 1
            x = np.array([r[xi] for r in sel])
            for key, ls, marker, _ in styles:
                ax.plot(x, [r[1][key] for r in sel], color=colour, ls=ls, marker=marker, ms=6, lw=1.4)
            ax.plot([], [], color=colour, lw=2, label=r"$\alpha$ = %g$^\circ$, $H$ = %.4f (%s)" % (a, H, desc))
        if not plotted:
            ax.text(0.5, 0.5, "no %s study: every run has the same %s" % (what, "grid.refine" if xi == 2 else "dt"),
                    transform=ax.transAxes, ha="center", va="center", color="0.3")
            ax.set_xlim(*((0.5, 4.5) if xi == 2 else (1e-4, 1e-2)))
        for _, ls, m, lab in styles:
            ax.plot([], [], color="0.3", ls=ls, marker=m, label=lab)
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    axes[0].set_xlabel("grid refinement factor (grid.refine)")
    axes[0].set_title("against the grid (at fixed time step)")
    axes[1].set_xlabel("time step $dt$ (units of L/U)")
    axes[1].set_xscale("log")
    axes[1].set_title("against the time step (on a fixed grid)")
    axes[0].set_ylabel(r"$\hat{h}$ (period-mean flap height, units of L)")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("Convergence of the period-averaged flap heights (%d runs)" % len(runs))
    fig.savefig(out)
    plt.close(fig)
    return True


# --------------------------------------------------------------------------- tables

def result_row(c):
    v = hhat_values(c.summary)
    vn = hhat_values(c.summary, normalised=True)
    periodic = c.summary.get("periodic")
    return {"alpha_deg": c.alpha, "H": c.H, "status": c.status, "periods": c.periods,
            "periodic": periodic if isinstance(periodic, bool) else None,
            "hhat_left": v["left"], "hhat_right": v["right"], "hhat": v["both"],
            "hhat_left_normalised": vn["left"], "hhat_right_normalised": vn["right"],
            "hhat_left_std": v["left_std"], "hhat_right_std": v["right_std"],
            "reynolds": num(dig(c.summary, "parameters", "derived", "reynolds")),
            "period_T": c.T, "case": c.name}


def result_rows(cases):
    def key(r):
        return (r["alpha_deg"] if math.isfinite(r["alpha_deg"]) else math.inf,
                r["H"] if math.isfinite(r["H"]) else math.inf, r["case"])
    return sorted((result_row(c) for c in cases), key=key)


def cell(value, decimals=None):
    """A table cell: '' / '-' for missing values, fixed decimals (Markdown) or full precision (CSV)."""
    missing = "" if decimals is None else "-"
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return missing
    if isinstance(value, bool):
        return ("yes" if value else "no") if decimals is not None else str(value).lower()
    if isinstance(value, float):
        return "%.12g" % value if decimals is None else "%.*f" % (decimals, value)
    return str(value)


def write_results_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(TABLE_COLUMNS)
        for r in rows:
            w.writerow([cell(r[k]) for k in TABLE_COLUMNS])


def md_cell(key, value):
    if key in ("alpha_deg", "periods") and isinstance(value, float) and math.isfinite(value):
        return "%g" % value
    if key in ("status", "case"):
        return str(value).replace("|", "\\|")
    return cell(value, decimals=2 if key == "reynolds" else 4)


def write_results_md(rows, path, sweep_dir):
    lines = ["# Results of %s" % sweep_dir, "",
             "hhat values are means over the last periods when the summary has them (else the last period's);",
             "std: standard deviation over those periods. Lengths in units of L, T in units of L/U.", "",
             "| " + " | ".join(TABLE_COLUMNS) + " |",
             "|" + "|".join("---" if k in ("status", "case") else "---:" for k in TABLE_COLUMNS) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(md_cell(k, r[k]) for k in TABLE_COLUMNS) + " |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


# --------------------------------------------------------------------------- main

def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep_dir", help="directory with one subdirectory per case")
    p.add_argument("--out", help="figure directory (default <sweep_dir>/figures)")
    p.add_argument("--convergence", nargs="+", default=[], metavar="DIR",
                   help="directories of runs of one case on different grids / time steps")
    p.add_argument("--dpi", type=float, default=DPI, help="resolution of the PNG files (default %g)" % DPI)
    return p.parse_args(argv)


def attempt(written, path, make, *args):
    """Runs make(*args, path); records path when written; reports (but survives) unexpected errors."""
    try:
        if make(*args, path):
            written.append(path)
    except Exception as e:  # a figure must not stop the others
        print("skipped %s: error %s: %s" % (os.path.basename(path), type(e).__name__, e))
        plt.close("all")


def main(argv=None):
    a = parse_args(argv)
    if not a.dpi > 0:
        sys.exit("postprocess: error: --dpi must be positive (got %g)" % a.dpi)
    plt.rcParams["savefig.dpi"] = a.dpi  # every figure's fig.savefig uses it
    out = a.out or os.path.join(a.sweep_dir, "figures")
    cases = read_sweep_or_exit("postprocess", a.sweep_dir, exclude=[out])
    os.makedirs(out, exist_ok=True)
    print("%d case(s) in %s" % (len(cases), a.sweep_dir))
    for c in cases:
        if not c.usable:
            print("skipped %s for the figures: status %s" % (c.path, c.status))
        elif c.status != "completed":
            print("note: %s has status %s (used as is)" % (c.path, c.status))
    written = []
    for alpha, name in SNAPSHOT_FIGURES:
        print("%s:" % name)
        attempt(written, os.path.join(out, name), snapshot_figure, cases, alpha)
    for alpha, name in HBAR_FIGURES:
        attempt(written, os.path.join(out, name), hbar_figure, cases, alpha)
    attempt(written, os.path.join(out, "fig7_hhat_vs_H.png"), hhat_figure, cases, False)
    attempt(written, os.path.join(out, "fig7_hhat_normalised_vs_H.png"), hhat_figure, cases, True)
    if a.convergence:
        runs = convergence_runs(a.convergence)
        if runs:
            print_convergence_table(runs)
            attempt(written, os.path.join(out, "convergence.png"), convergence_figure, runs)
        else:
            print("skipped convergence.png: no usable runs in %s" % ", ".join(a.convergence))
    rows = result_rows(cases)
    for name, writer in (("results.csv", write_results_csv), ("results.md", write_results_md)):
        path = os.path.join(out, name)
        writer(rows, path, *([a.sweep_dir] if name.endswith(".md") else []))
        written.append(path)
    print("files written:")
    for path in written:
        print("  " + path)
    return 0


if __name__ == "__main__":
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("postprocess", main)
