#!/usr/bin/env python3
"""Draws the plots of an isect speed-accuracy report (isect-report-1 JSON) as PNG and SVG.

usage: render_report.py REPORT.json PLOTDIR
Per group (primitive type): frontier-NAME (cost versus each error measure, the Pareto frontier
drawn) when the report has timings, and extremes-NAME (error versus origin distance and scale).
`isect report` runs this script (it is compiled into the binary); it can also be run by hand on a
report.json to redraw the plots. Exit 2 on a bad report, 1 when a plot cannot be written.
"""
import json
import os
import sys

MEASURES = [
    ("false_miss_rate", "false misses (worst dist.)", True),
    ("false_hit_rate", "false hits (worst dist.)", True),
    ("ulp_p99", "t error p99, ulps (worst dist.)", False),
    ("ulp_max", "t error max, ulps (worst dist.)", False),
    ("embree_disagreement", "disagreement with Embree", True),
    ("leak_rate", "leaks (closed meshes)", True),
    ("self_hit_plain", "self-hits, no offset", True),
    ("extremes_false_miss_rate", "false misses, extremes", True),
    ("extremes_ulp_p99", "t error p99, extremes (ulps)", False),
]


def fail(msg, code=2):
    print(f"render_report.py: {msg}", file=sys.stderr)
    sys.exit(code)


def short(kernel):
    return kernel.split(".", 1)[1] if "." in kernel else kernel


def save(fig, plotdir, name):
    for ext in ("png", "svg"):
        path = os.path.join(plotdir, f"{name}.{ext}")
        try:
            fig.savefig(path, dpi=110, metadata={"Date": None} if ext == "svg" else None)
        except OSError as e:
            fail(f"{path}: {e}", 1)


def frontier_plot(plt, g, plotdir):
    pts = [p for p in g["points"] if p["cost"] is not None]
    shown = [m for m in MEASURES if any(p["measures"].get(m[0]) is not None for p in pts)]
    if not pts or not shown:
        return
    cols = 3
    rows = (len(shown) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    for ax, (key, label, frac) in zip(axes.flat, shown):
        xs = [p["cost"] for p in pts if p["measures"].get(key) is not None]
        ys = [p["measures"][key] * (100.0 if frac else 1.0) for p in pts if p["measures"].get(key) is not None]
        names = [short(p["kernel"]) for p in pts if p["measures"].get(key) is not None]
        ax.scatter(xs, ys, s=22, color="tab:blue", zorder=3)
        for x, y, n in zip(xs, ys, names):
            ax.annotate(n, (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
        fr = g["frontier"].get(key, [])
        if fr:
            fx = [p["cost"] for p in fr]
            fy = [p["value"] * (100.0 if frac else 1.0) for p in fr]
            ax.step(fx, fy, where="post", color="tab:red", linewidth=1.2, zorder=2, label="frontier")
        ax.set_xlabel("cost (× the fastest)")
        ax.set_ylabel(label + (" (%)" if frac else ""), fontsize=8)
        ax.set_yscale("symlog", linthresh=1e-4 if frac else 1.0)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(shown):]:
        ax.axis("off")
    fig.suptitle(f"{g['name']} ({g['family']} family), {g['isa']}: cost versus error; red: Pareto frontier")
    fig.tight_layout()
    save(fig, plotdir, f"frontier-{g['name']}")
    plt.close(fig)


def extremes_plot(plt, g, plotdir):
    rows = g["extremes"]
    kernels = []
    for r in rows:
        if r["kernel"] not in kernels:
            kernels.append(r["kernel"])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), squeeze=False)
    for col, axis in enumerate(("distance", "scale")):
        for k in kernels:
            rs = sorted((r for r in rows if r["kernel"] == k and r["axis"] == axis), key=lambda r: r["exponent"])
            if not rs:
                continue
            e = [r["exponent"] for r in rs]
            axes[0][col].plot(e, [r["ulp_p99"] if r["ulp_samples"] else float("nan") for r in rs], marker="o",
                              markersize=3, label=short(k))
            axes[1][col].plot(e, [100.0 * r["false_miss_rate"] for r in rs], marker="o", markersize=3, label=short(k))
        axes[0][col].set_ylabel("t error p99 (ulps)")
        axes[0][col].set_yscale("symlog", linthresh=1.0)
        axes[0][col].set_ylim(bottom=0)
        axes[1][col].set_ylabel("false misses (%)")
        axes[1][col].set_yscale("symlog", linthresh=1e-2)
        axes[1][col].set_ylim(bottom=0)
        for row in range(2):
            axes[row][col].set_xlabel(f"{axis}: 10^e, e =")
            axes[row][col].grid(True, alpha=0.3)
        axes[0][col].legend(fontsize=7)
    fig.suptitle(f"{g['name']} ({g['family']} family), {g['extremes_isa']}: error versus origin distance and scale")
    fig.tight_layout()
    save(fig, plotdir, f"extremes-{g['name']}")
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        fail("usage: render_report.py REPORT.json PLOTDIR")
    path, plotdir = sys.argv[1], sys.argv[2]
    try:
        with open(path) as f:
            rep = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{path}: {e}")
    if not isinstance(rep, dict) or rep.get("format") != "isect-report-1":
        fail(f"{path}: not an isect-report-1 report")
    try:
        import matplotlib
        matplotlib.use("Agg")
        matplotlib.rcParams["svg.hashsalt"] = "isect"
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not installed (Debian: apt-get install python3-matplotlib)", 1)
    try:
        os.makedirs(plotdir, exist_ok=True)
    except OSError as e:
        fail(f"{plotdir}: {e}", 1)
    jobs = []
    for g in rep["groups"]:
        if any(p["cost"] is not None for p in g["points"]):
            jobs.append((frontier_plot, g))
        if g["extremes"]:
            jobs.append((extremes_plot, g))
    # The plots are independent: one process per core draws every n-th of them (fork after the
    # import, so matplotlib loads once). The exit status is the worst of the workers'.
    workers = max(1, min(len(jobs), len(os.sched_getaffinity(0))))
    children = []
    for w in range(1, workers):
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                for draw, g in jobs[w::workers]:
                    draw(plt, g, plotdir)
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else 1
            except BaseException as e:  # any failure in a worker fails the run, with its message
                print(f"render_report.py: {e}", file=sys.stderr)
                code = 1
            sys.stderr.flush()
            os._exit(code)
        children.append(pid)
    code = 0
    try:
        for draw, g in jobs[0::workers]:
            draw(plt, g, plotdir)
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else 1
    for pid in children:
        _, status = os.waitpid(pid, 0)
        code = max(code, os.waitstatus_to_exitcode(status) if os.WIFEXITED(status) else 1)
    sys.exit(code)


if __name__ == "__main__":
    main()
