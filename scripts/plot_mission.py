#!/usr/bin/env python3
"""Draw an ARMCHAIR mission from its LCM log as the paper's Figures 5 to 8 do.

    python scripts/plot_mission.py LOG [--scenario FILE] --out DIR [--steps 0,5,10]
                                   [--animate out.gif] [--mission ID] [--frames-per-step N]
                                   [--fps N] [--dpi N] [--gif-dpi N] [--no-links]

Writes DIR/mission_steps.png (one panel per chosen step, side by side) and
DIR/step_KK.png (each panel alone); with --animate, a GIF of the whole mission
(matplotlib's PillowWriter). A panel at step k shows the 7 x 7 m arena with its grid, the
obstacles, the targets by type (A triangles, B diamonds) and number (1-based; hollow once
captured, with who took them), the terminal F, the actual paths up to t_k as solid lines
(robots at every logged substep), the bodies at t_k, and the plan computed at k as dashed
lines: every robot's planned trajectory and the human's prediction (Algorithm 1). Thin
dotted grey lines are the communication links at t_k.

Reads the log with scripts/mission_log.py (generated Python LCM types, no PyTorch).
Set MPLBACKEND=Agg on a machine without a display (done here when unset).
"""

from __future__ import annotations

import os
import sys
from typing import List, Optional, Sequence

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import matplotlib  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

import mission_log as ml  # noqa: E402
from atomic_out import save_atomic  # noqa: E402  (synced, renamed; removed on failure)
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

ROBOT_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
                "tab:pink", "tab:olive", "tab:cyan")
HUMAN_COLOR = "black"
TARGET_STYLE = {0: dict(marker="^", color="#e6b800", label="target A"),
                1: dict(marker="D", color="#c2185b", label="target B")}
LETTERS = "abcdefghijklmnopqrstuvwxyz"



def parse_steps(text: Optional[str], last: int) -> List[int]:
    """'0,5,10' -> [0, 5, 10] clamped to 0..last (duplicates dropped); None -> four steps
    evenly spread over the mission. ValueError on anything but integers."""
    if text is None:
        return sorted({int(round(v)) for v in np.linspace(0, last, 4)}) if last > 0 else [0]
    out = []
    for w in text.split(","):
        w = w.strip()
        if not w.lstrip("-").isdigit():
            raise ValueError(f"--steps: not an integer: '{w}'")
        k = min(max(int(w), 0), last)
        if k not in out:
            out.append(k)
    return out


# ------------------------------------------------------------------------------ time


class Timeline:
    """Positions of every agent at any time of the mission (seconds since start)."""

    def __init__(self, mission: ml.Mission, world: ml.World):
        self.m = mission
        self.T = world.sample_period_s
        self.n = mission.n_robots
        st = mission.steps
        self.k_of = [s.k for s in st]
        self.t_inst = np.array([s.utime * 1e-6 for s in st])
        self.h_xy = np.array([s.human_xy for s in st])
        self.tracks = []
        for i in range(self.n):
            tr = mission.robot_track(i)
            self.tracks.append((np.array([p[0] * 1e-6 for p in tr]),
                                np.array([p[1] for p in tr]), np.array([p[2] for p in tr])))
        self.t_end = float(self.t_inst[-1]) if len(self.t_inst) else 0.0

    def human_at(self, t: float):
        # constant speed from cell centre to cell centre (docs/SYSTEM.md)
        return (float(np.interp(t, self.t_inst, self.h_xy[:, 0])),
                float(np.interp(t, self.t_inst, self.h_xy[:, 1])))

    def human_path(self, t: float):
        sel = self.t_inst <= t + 1e-9
        pts = list(map(tuple, self.h_xy[sel]))
        if len(pts) < len(self.h_xy) and (not pts or abs(self.t_inst[sel][-1] - t) > 1e-9):
            pts.append(self.human_at(t))
        return np.array(pts)

    def robot_at(self, i: int, t: float):
        ts, xs, ys = self.tracks[i]
        return (float(np.interp(t, ts, xs)), float(np.interp(t, ts, ys)))

    def robot_path(self, i: int, t: float):
        ts, xs, ys = self.tracks[i]
        sel = ts <= t + 1e-9
        pts = list(zip(xs[sel], ys[sel]))
        if sel.sum() < len(ts) and (not pts or abs(ts[sel][-1] - t) > 1e-9):
            pts.append(self.robot_at(i, t))
        return np.array(pts)

    def step_index_at(self, t: float) -> int:
        """Index into mission.steps of the latest instant at or before t."""
        return max(0, int(np.searchsorted(self.t_inst, t + 1e-9, side="right")) - 1)


# ------------------------------------------------------------------------------ drawing


def draw_arena(ax, world: ml.World):
    ax.set_xlim(0, ml.ARENA_M)
    ax.set_ylim(0, ml.ARENA_M)
    ax.set_aspect("equal")
    ax.set_xticks(range(8))
    ax.set_yticks(range(8))
    ax.tick_params(labelsize=7, length=2)
    ax.grid(True, color="#d0d0d0", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)
    for c, r in world.obstacles:
        ax.add_patch(Rectangle((c, r), 1, 1, facecolor="#555555", edgecolor="#333333",
                               zorder=1))
    fc, fr = world.terminal
    ax.add_patch(Rectangle((fc, fr), 1, 1, facecolor="#b9e4b0", edgecolor="#4c9a3f",
                           linewidth=1.0, zorder=1))
    # in the corner: the human ends its mission on the centre
    ax.text(fc + 0.9, fr + 0.1, "F", ha="right", va="bottom", fontsize=10,
            fontweight="bold", color="#2e6b25", zorder=8)


def draw_targets(ax, mission: ml.Mission, team):
    n = mission.n_robots
    for e, (typ, c, r) in enumerate(mission.targets):
        sty = TARGET_STYLE.get(typ, TARGET_STYLE[0])
        remaining = bool(team.target_remaining[e])
        x, y = c + 0.5, r + 0.5
        if remaining:
            ax.scatter([x], [y], marker=sty["marker"], s=90, c=sty["color"], edgecolors="k",
                       linewidths=0.6, zorder=3)
        else:
            ax.scatter([x], [y], marker=sty["marker"], s=90, facecolors="none",
                       edgecolors="#888888", linewidths=1.0, zorder=3)
        label = str(e + 1)
        if not remaining:
            by = team.target_captured_by[e]
            label += " (H)" if by == n else (f" (R{by + 1})" if by >= 0 else "")
        ax.text(c + 0.06, r + 0.94, label, ha="left", va="top", fontsize=7,
                color="k" if remaining else "#666666", zorder=8,
                bbox=dict(boxstyle="square,pad=0.05", facecolor="white", edgecolor="none",
                          alpha=0.7))


def draw_bodies(ax, world: ml.World, human_xy, robots_xy):
    hx, hy = world.human_size_x_m, world.human_size_y_m
    ax.add_patch(Rectangle((human_xy[0] - hx / 2, human_xy[1] - hy / 2), hx, hy,
                           facecolor="#444444", edgecolor="k", zorder=6))
    s = world.robot_size_m
    for i, (x, y) in enumerate(robots_xy):
        col = ROBOT_COLORS[i % len(ROBOT_COLORS)]
        ax.add_patch(Rectangle((x - s / 2, y - s / 2), s, s, facecolor=col, edgecolor="k",
                               alpha=0.85, zorder=6))
        ax.text(x, y, str(i + 1), ha="center", va="center", fontsize=7, color="white",
                fontweight="bold", zorder=7)


def draw_links(ax, world: ml.World, human_xy, robots_xy):
    pts = list(robots_xy) + [human_xy]
    for a in range(len(pts)):
        for b in range(a + 1, len(pts)):
            dx, dy = pts[b][0] - pts[a][0], pts[b][1] - pts[a][1]
            if ml.in_octagon(dx, dy, world.comm_radius_m):
                ax.plot([pts[a][0], pts[b][0]], [pts[a][1], pts[b][1]], ls=":", lw=0.8,
                        color="#999999", zorder=2)


def draw_plan(ax, plan, n_robots):
    if plan is None:
        return
    for i in range(min(n_robots, plan.n_robots)):
        col = ROBOT_COLORS[i % len(ROBOT_COLORS)]
        xs = [plan.robot_x[i][l][0] for l in range(plan.horizon + 1)]
        ys = [plan.robot_x[i][l][2] for l in range(plan.horizon + 1)]
        ax.plot(xs, ys, ls="--", lw=1.2, color=col, zorder=4)
        ax.scatter(xs[1:], ys[1:], s=5, color=col, zorder=4)
    if plan.n_pred > 0:
        px = [plan.human_pred_xy[l][0] for l in range(plan.n_pred)]
        py = [plan.human_pred_xy[l][1] for l in range(plan.n_pred)]
        ax.plot(px, py, ls="--", lw=1.2, color=HUMAN_COLOR, zorder=4)
        ax.scatter(px[1:], py[1:], s=5, color=HUMAN_COLOR, zorder=4)


def draw_state(ax, mission: ml.Mission, world: ml.World, tl: Timeline, t: float,
               plan_step: Optional[int], links: bool = True):
    """Everything at time t: arena, targets (as of the latest instant), solid paths,
    bodies, links and the plan of plan_step (dashed)."""
    draw_arena(ax, world)
    idx = tl.step_index_at(t)
    draw_targets(ax, mission, mission.steps[idx].team)
    hp = tl.human_path(t)
    if len(hp) > 1:
        ax.plot(hp[:, 0], hp[:, 1], ls="-", lw=1.6, color=HUMAN_COLOR, zorder=5)
    robots_now = []
    for i in range(tl.n):
        rp = tl.robot_path(i, t)
        col = ROBOT_COLORS[i % len(ROBOT_COLORS)]
        if len(rp) > 1:
            ax.plot(rp[:, 0], rp[:, 1], ls="-", lw=1.6, color=col, zorder=5)
        robots_now.append(tl.robot_at(i, t))
    if plan_step is not None:
        draw_plan(ax, mission.plan_for(plan_step), tl.n)
    h_now = tl.human_at(t)
    if links:
        draw_links(ax, world, h_now, robots_now)
    draw_bodies(ax, world, h_now, robots_now)


def legend_handles(n_robots: int):
    hs = [Line2D([], [], color=HUMAN_COLOR, lw=1.6, label="human")]
    hs += [Line2D([], [], color=ROBOT_COLORS[i % len(ROBOT_COLORS)], lw=1.6,
                  label=f"robot {i + 1}") for i in range(n_robots)]
    hs += [Line2D([], [], color="#555555", lw=1.2, ls="-", label="actual"),
           Line2D([], [], color="#555555", lw=1.2, ls="--", label="plan / prediction")]
    for typ in (0, 1):
        s = TARGET_STYLE[typ]
        hs.append(Line2D([], [], ls="", marker=s["marker"], markersize=7,
                         markerfacecolor=s["color"], markeredgecolor="k", label=s["label"]))
    hs.append(Line2D([], [], ls="", marker="^", markersize=7, markerfacecolor="none",
                     markeredgecolor="#888888", label="captured"))
    return hs


def panel_title(mission: ml.Mission, k: int, letter: Optional[str]) -> str:
    s = mission.step(k)
    t = s.utime * 1e-6 if s else float(k)
    head = f"{letter}) " if letter else ""
    return f"{head}k = {k}  (t = {t:g} s)"


def figure_steps(mission: ml.Mission, world: ml.World, steps: Sequence[int],
                 links: bool = True):
    """One panel per step in a row (wrapped at 4), a shared legend below."""
    tl = Timeline(mission, world)
    n = len(steps)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 3.3 * rows + 0.9),
                             squeeze=False)
    for p, k in enumerate(steps):
        ax = axes[p // cols][p % cols]
        s = mission.step(k)
        t = s.utime * 1e-6 if s else k * world.sample_period_s
        draw_state(ax, mission, world, tl, t, k, links)
        ax.set_title(panel_title(mission, k, LETTERS[p % 26]), fontsize=9)
    for p in range(n, rows * cols):
        axes[p // cols][p % cols].axis("off")
    hs = legend_handles(mission.n_robots)
    fig.legend(handles=hs, loc="lower center", ncol=min(len(hs), 3 * cols), fontsize=7,
               frameon=False)
    sm = mission.summary
    if sm is not None:
        fig.suptitle(f"{sm.scenario} / {sm.method} / seed {sm.seed}", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95 if sm is not None else 1))
    return fig


def figure_one(mission: ml.Mission, world: ml.World, k: int, links: bool = True):
    tl = Timeline(mission, world)
    fig, ax = plt.subplots(figsize=(4.6, 5.2))
    s = mission.step(k)
    t = s.utime * 1e-6 if s else k * world.sample_period_s
    draw_state(ax, mission, world, tl, t, k, links)
    ax.set_title(panel_title(mission, k, None), fontsize=10)
    fig.legend(handles=legend_handles(mission.n_robots), loc="lower center", ncol=4,
               fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def animate(mission: ml.Mission, world: ml.World, path: str, frames_per_step: int = 5,
            fps: int = 10, dpi: int = 80, links: bool = True) -> int:
    """A GIF of the whole mission; returns the number of frames."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    tl = Timeline(mission, world)
    T = world.sample_period_s
    n_steps = mission.last_step.k if mission.last_step else 0
    times = [f * T / frames_per_step for f in range(n_steps * frames_per_step + 1)]
    fig, ax = plt.subplots(figsize=(4.6, 5.2))
    fig.legend(handles=legend_handles(mission.n_robots), loc="lower center", ncol=4,
               fontsize=7, frameon=False)
    fig.subplots_adjust(bottom=0.17, top=0.93)

    def frame(f):
        ax.clear()
        t = times[f]
        idx = tl.step_index_at(t)
        k = mission.steps[idx].k
        draw_state(ax, mission, world, tl, t, k, links)
        ax.set_title(f"t = {t:4.1f} s   (plan of step {k})", fontsize=10)
        return []

    anim = FuncAnimation(fig, frame, frames=len(times), blit=False)
    save_atomic(path, lambda tmp: anim.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi))
    plt.close(fig)
    return len(times)


def record_live(path: str, url: Optional[str], timeout_s: float) -> int:
    """Subscribe to every channel and write what arrives to the event log at path until a
    MISSION_SUMMARY has arrived (and 0.5 s more, for stragglers) or timeout_s pass without
    one. Returns the number of events written; raises on a time-out."""
    import time
    import lcm
    lc = lcm.LCM(url) if url else lcm.LCM()
    out = lcm.EventLog(path, "w", overwrite=True)
    count = [0]
    done_at = [None]

    def handler(channel, data):
        if ml.is_self_test(channel):
            return
        out.write_event(int(time.time() * 1e6), channel, data)
        count[0] += 1
        if channel == "MISSION_SUMMARY" and done_at[0] is None:
            done_at[0] = time.monotonic()

    sub = lc.subscribe(".*", handler)
    sub.set_queue_capacity(1 << 20)
    print("plot_mission: --live: listening", file=sys.stderr, flush=True)
    start = time.monotonic()
    try:
        while True:
            now = time.monotonic()
            if done_at[0] is not None and now - done_at[0] > 0.5:
                break
            if done_at[0] is None and now - start > timeout_s:
                raise TimeoutError(f"no MISSION_SUMMARY within {timeout_s:g} s "
                                   f"({count[0]} events seen)")
            lc.handle_timeout(100)
    finally:
        lc.unsubscribe(sub)
        out.close()
    return count[0]


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description="Draw an ARMCHAIR mission log as the paper's "
                                             "Figures 5-8, and animate it.")
    ap.add_argument("log", nargs="?", help="LCM event log of the mission (omit with --live)")
    ap.add_argument("--live", action="store_true",
                    help="record the mission from LCM (e.g. played by lcm-logplayer) until its "
                         "MISSION_SUMMARY, then draw it; the recording is kept as "
                         "OUT/live.lcmlog")
    ap.add_argument("--lcm-url", default=None, help="--live: LCM provider (default: LCM's)")
    ap.add_argument("--live-timeout", type=float, default=120.0,
                    help="--live: give up after this many seconds without a summary (120)")
    ap.add_argument("--scenario", help="scenario file (default: the one the summary names)")
    ap.add_argument("--out", required=True, help="output folder for the PNG figures")
    ap.add_argument("--steps", help="comma-separated sampling steps, one panel each "
                                    "(default: four spread over the mission)")
    ap.add_argument("--animate", metavar="GIF", help="also write an animation (GIF)")
    ap.add_argument("--mission", type=int, help="mission_id (default: the last complete one)")
    ap.add_argument("--frames-per-step", type=int, default=5, help="animation frames per "
                                                                   "sampling period (5)")
    ap.add_argument("--fps", type=int, default=10, help="animation frame rate (10)")
    ap.add_argument("--dpi", type=int, default=150, help="PNG resolution (150)")
    ap.add_argument("--gif-dpi", type=int, default=100, help="animation resolution (100)")
    ap.add_argument("--no-links", action="store_true", help="do not draw the links")
    a = ap.parse_args(argv)
    if a.frames_per_step < 1 or a.fps < 1 or a.dpi < 10 or a.gif_dpi < 10:
        print("plot_mission: --frames-per-step, --fps >= 1, --dpi, --gif-dpi >= 10",
              file=sys.stderr)
        return 2
    if a.live == (a.log is not None):
        print("plot_mission: give a LOG file or --live (not both)", file=sys.stderr)
        return 2
    if a.live:
        os.makedirs(a.out, exist_ok=True)
        a.log = os.path.join(a.out, "live.lcmlog")
        try:
            n = record_live(a.log, a.lcm_url, a.live_timeout)
        except Exception as e:
            print(f"plot_mission: --live: {e}", file=sys.stderr)
            return 1
        print(f"plot_mission: recorded {n} events from LCM into {a.log}")
    try:
        mission = ml.load_mission(a.log, a.mission)
        world = ml.World.for_mission(mission, a.scenario)
        steps = parse_steps(a.steps, mission.last_step.k)
    except Exception as e:
        print(f"plot_mission: {e}", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    links = not a.no_links
    fig = figure_steps(mission, world, steps, links)
    main_png = os.path.join(a.out, "mission_steps.png")
    save_atomic(main_png, lambda tmp: fig.savefig(tmp, dpi=a.dpi))
    plt.close(fig)
    written = [main_png]
    for k in steps:
        fig = figure_one(mission, world, k, links)
        p = os.path.join(a.out, f"step_{k:02d}.png")
        save_atomic(p, lambda tmp, fig=fig: fig.savefig(tmp, dpi=a.dpi))
        plt.close(fig)
        written.append(p)
    if a.animate:
        d = os.path.dirname(os.path.abspath(a.animate))
        os.makedirs(d, exist_ok=True)
        nf = animate(mission, world, a.animate, a.frames_per_step, a.fps, a.gif_dpi, links)
        written.append(f"{a.animate} ({nf} frames)")
    for w in written:
        print(f"plot_mission: wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
