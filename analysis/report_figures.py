"""The report's figures, drawn with matplotlib (Agg) from the values report.py computed.

Each function writes one PNG and returns nothing; the data tables behind each figure are written
by report.py, not here.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Fig. 4's markers, trial 1 to 7, as the paper's caption lists them.
TRIAL_MARKERS = ["^", "s", "v", "o", ">", "D", "<"]
# Fig. 3c-r's colours: claw base rotation blue, back distance black, left tip red, right tip green.
SENSOR_SERIES = [("claw_rotation", "blue", "claw base rotation"), ("distance_back", "black", "back distance"),
                 ("distance_left", "red", "left tip distance"), ("distance_right", "green", "right tip distance")]


def fig4(path, measures, point_labels, x_label):
    """Mean performance of the best runs per trial at each budget point: one row of panels per reading
    of performance, one panel per regime in each. measures: list of (y label, [(title, [(trial label,
    trial number, means, ses)])]), means/ses one per point (nan allowed); a trial's marker is the
    paper's for its number (TRIAL_MARKERS), its colour its place in the list."""
    columns = max(len(regimes) for _, regimes in measures)
    fig, axes = plt.subplots(len(measures), columns, figsize=(7 * columns, 4.5 * len(measures)), squeeze=False)
    for row, (y_label, regimes) in zip(axes, measures):
        for ax in row[len(regimes):]:
            ax.axis("off")
        for ax, (title, trials) in zip(row, regimes):
            width = 0.8 / max(1, len(trials))
            for i, (label, number, means, ses) in enumerate(trials):
                xs = [p - 0.4 + width * (i + 0.5) for p in range(len(means))]
                ax.errorbar(xs, means, yerr=ses, fmt=TRIAL_MARKERS[(number - 1) % len(TRIAL_MARKERS)], markersize=4,
                            capsize=2, linewidth=0.8, label=label, markerfacecolor="none", color=f"C{i}")
            ax.set_title(title)
            ax.set_xticks(range(len(point_labels)))
            ax.set_xticklabels(point_labels, rotation=60, fontsize=7)
            ax.set_xlabel(x_label)
            ax.set_ylabel(y_label)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig3ab(path, title, curve, marks, time_unit):
    """Parent fitness over CPU time (a) and over cumulative mutations (b).
    curve: list of (cpu_time, mutations, fitness) in evaluation order; marks: list of
    (cpu_time, mutations, label)."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7))
    for ax, index, x_label in ((a, 0, f"CPU time ({time_unit})"), (b, 1, "cumulative mutations")):
        ax.step([c[index] for c in curve], [c[2] for c in curve], where="post", color="black", linewidth=1.6)
        for mark in marks:
            ax.axvline(mark[index], color="grey", linewidth=0.6)
            ax.text(mark[index], 2.02, mark[2], rotation=90, fontsize=6, va="bottom", ha="center")
        ax.set_xlabel(x_label)
        ax.set_ylabel("parent fitness")
        ax.set_ylim(0, 2.25)
        ax.grid(alpha=0.3)
    a.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def gait(path, panels):
    """One panel per controller: its footfall pattern (a bar where a foot is down, one row per foot)
    above the main body's forward position.
    panels: list of (title, times, [(foot label, [0|1 per time])], forward x per time)."""
    columns = 4
    rows = max(1, (len(panels) + columns - 1) // columns)
    fig = plt.figure(figsize=(3.2 * columns, 2.6 * rows))
    grid = fig.add_gridspec(rows, columns, hspace=0.45, wspace=0.35)
    for i, (title, times, feet, forward) in enumerate(panels):
        r, c = divmod(i, columns)
        cell = grid[r, c].subgridspec(2, 1, height_ratios=[3, 2], hspace=0.08)
        bars = fig.add_subplot(cell[0])
        line = fig.add_subplot(cell[1], sharex=bars)
        dt = (times[1] - times[0]) if len(times) > 1 else 0.005
        for f, (label, down) in enumerate(feet):
            spans, start = [], None
            for k, d in enumerate(down + [0]):
                if d and start is None:
                    start = k
                elif not d and start is not None:
                    spans.append((times[start], (k - start) * dt))
                    start = None
            bars.broken_barh(spans, (len(feet) - 1 - f + 0.1, 0.8), color="#2c3e50")
        bars.set_yticks([len(feet) - 1 - f + 0.5 for f in range(len(feet))])
        bars.set_yticklabels([label.replace("_", " ") for label, _ in feet], fontsize=5)
        bars.set_ylim(0, len(feet))
        bars.set_title(f"{chr(ord('c') + i) if i < 24 else i}: {title}", fontsize=8)
        bars.tick_params(labelsize=6, labelbottom=False)
        line.plot(times, forward, color="#c0392b", linewidth=0.8)
        line.set_ylabel("x (m)", fontsize=6)
        line.set_xlabel("time (s)", fontsize=7)
        line.tick_params(labelsize=6)
    fig.subplots_adjust(left=0.07, right=0.98, top=0.94, bottom=0.08)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig3_sensors(path, panels):
    """One panel per successful controller: the four sensor series over its evaluation.
    panels: list of (title, times, {sensor column: values})."""
    columns = 4
    rows = max(1, (len(panels) + columns - 1) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.3 * rows), squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= len(panels):
            ax.axis("off")
            continue
        title, times, series = panels[i]
        for column, colour, label in SENSOR_SERIES:
            ax.plot(times, series[column], color=colour, linewidth=0.8, label=label)
        ax.set_title(f"{chr(ord('c') + i) if i < 24 else i}: {title}", fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=6)
        ax.set_xlabel("time (s)", fontsize=7)
    axes.flat[0].legend(fontsize=5, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def comparison(path, panels, ylabels=None):
    """The variants' paired distributions, one panel per regime x trial: one column per variant, each
    run a point, a grey line joining the runs of one index across the variants, and in black each
    variant's median with its bootstrap interval.
    panels: list of (title, [(variant name, run indices, distances, median, low, high)]); low and
    high None where there is no interval, median None for no runs. ylabels: one y-axis label per
    panel (default: "final distance (m)" for each)."""
    columns = min(3, max(1, len(panels)))
    rows = (len(panels) + columns - 1) // columns
    arms_max = max((len(arms) for _, arms in panels), default=1)
    fig, axes = plt.subplots(rows, columns, figsize=(max(4.0, 1.3 * arms_max + 1.5) * columns, 4.2 * rows),
                             squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.axis("off")
    for ax, (title, arms), ylabel in zip(axes.flat, panels, ylabels or ["final distance (m)"] * len(panels)):
        by_index = {}
        for x, (_, indices, distances, _, _, _) in enumerate(arms):
            for i, d in zip(indices, distances):
                by_index.setdefault(i, []).append((x, d))
        for points in by_index.values():
            ax.plot([p[0] for p in points], [p[1] for p in points], color="grey", linewidth=0.6, alpha=0.6, zorder=1)
        for x, (_, indices, distances, median, low, high) in enumerate(arms):
            ax.scatter([x] * len(distances), distances, s=14, color=f"C{x}", zorder=2)
            if median is not None:
                ax.errorbar([x + 0.18], [median], yerr=None if low is None else [[median - low], [high - median]],
                            fmt="_", markersize=14, color="black", capsize=4, linewidth=1.2, zorder=3)
        ax.set_xticks(range(len(arms)))
        ax.set_xticklabels([a[0] for a in arms], rotation=30, fontsize=8)
        ax.set_xlim(-0.5, len(arms) - 0.5)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
