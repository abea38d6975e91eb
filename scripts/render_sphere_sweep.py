#!/usr/bin/env python3
"""Renders isect-sphere-sweep JSON (isect-sphere-sweep-1) as Markdown tables into a doc section.

usage: render_sphere_sweep.py --sweep SWEEP.json --doc docs/quadric.md --section NAME --command "…"
The doc must contain '<!-- BEGIN GENERATED NAME -->' and '<!-- END GENERATED NAME -->'.
"""
import argparse
import datetime
import json
import os
import platform
import sys

AXES = [
    ("distance", "origin distance from the surface (radii)",
     "Unit-scale spheres near the world origin, origins 10^e radii from the surface, aimed within 0.95 radii of the centre."),
    ("scale", "radius",
     "Radius 10^e (times 1…2), centre 4 radii from the world origin, origin 4 radii from the centre."),
    ("offset", "centre offset from the world origin",
     "Radius 1…2, centre 10^e (times 1…2) from the world origin, origin 4 radii from the centre."),
]


def fail(msg):
    print(f"render_sphere_sweep.py: {msg}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sweep", required=True)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--section", required=True)
    ap.add_argument("--command", required=True)
    a = ap.parse_args()
    try:
        sw = json.load(open(a.sweep))
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{a.sweep}: {e}")
    if sw.get("format") != "isect-sphere-sweep-1":
        fail(f"{a.sweep}: not an isect-sphere-sweep-1 report")
    rows = sw["rows"]
    kernels = sorted({r["kernel"] for r in rows})
    lines = [f"Generated {datetime.date.today().isoformat()} on `{platform.node() or 'this machine'}` "
             f"({platform.processor() or platform.machine()}) by `{a.command}`. Do not edit by hand.", "",
             f"Seed {sw['seed']}, {sw['rays']} cases per row, ISA {sw['isa']} (every ISA gives the same bits). "
             "Per variant: t error in ulps against the exact reference (p50 / p99 / max over cases both call a "
             "hit), then false misses / false hits per case."]
    for axis, label, what in AXES:
        lines += ["", f"#### Error versus {label}", "", what, "",
                  "| 10^e | " + " | ".join(f"`{k}` ulp p50 / p99 / max | `{k}` f.miss / f.hit" for k in kernels) + " |",
                  "|---:|" + "---:|---:|" * len(kernels)]
        exps = sorted({r["exponent"] for r in rows if r["axis"] == axis})
        for e in exps:
            cells = []
            for k in kernels:
                r = next((x for x in rows if x["axis"] == axis and x["exponent"] == e and x["kernel"] == k), None)
                if r is None:
                    cells += ["–", "–"]
                    continue
                n = max(r["rays"], 1)
                ulp = "–" if r["ulp_samples"] == 0 else f"{r['ulp_p50']} / {r['ulp_p99']} / {r['ulp_max']}"
                cells += [ulp, f"{r['false_misses'] / n:.1%} / {r['false_hits'] / n:.1%}"]
            lines.append(f"| {e} | " + " | ".join(cells) + " |")
    try:
        doc = open(a.doc).read()
    except OSError as e:
        fail(f"{a.doc}: {e}")
    begin, end = f"<!-- BEGIN GENERATED {a.section} -->", f"<!-- END GENERATED {a.section} -->"
    if begin not in doc or end not in doc:
        fail(f"{a.doc}: missing the generated-section markers for {a.section}")
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(a.doc + ".tmp", "w") as f:
        f.write(head + begin + "\n" + "\n".join(lines) + "\n" + end + tail)
    os.replace(a.doc + ".tmp", a.doc)


if __name__ == "__main__":
    main()
