#!/usr/bin/env python3
"""Renders isect fuzz / bench JSON as Markdown tables into a doc, between generated markers.

usage: render_tables.py --fuzz FUZZ.json [--bench BENCH.json] [--leaks LEAKS.json] --doc docs/box.md --command "…"
The doc must contain the lines '<!-- BEGIN GENERATED -->' and '<!-- END GENERATED -->'.
"""
import argparse
import datetime
import json
import platform
import sys


def fail(msg):
    print(f"render_tables.py: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{path}: {e}")


def rate(x):
    return "–" if x is None else f"{x:.2%}" if x < 0.01 else f"{x:.1%}"


def fuzz_tables(fz):
    cells = fz["cells"]
    by = {}
    for c in cells:
        by.setdefault((c["kernel"], c["dist"]), []).append(c)
    out = ["### Accuracy against the exact reference", "",
           f"Seed {fz['seed']}, {fz['rays']} cases per (variant, distribution). Rates are per case "
           "(per cell for grid.dda); ulp figures are |t − t_exact| over cases both call a hit. "
           "`ISAs identical` compares every bit of every result with the scalar width.", "",
           "| variant | distribution | false hits | false misses | ulp p50 | ulp p99 | ulp max | ISAs identical | Embree ≠ (ref. sides with kernel / Embree) | contract |",
           "|---|---|---:|---:|---:|---:|---:|---|---|---|"]
    for (k, d), cs in sorted(by.items()):
        c = cs[0]
        n = max(c["rays"], 1)
        isas = ",".join(sorted(x["isa"] for x in cs))
        ident = all(x["isa_identical"] for x in cs)
        held = all(x["contract"] == "held" for x in cs)
        em = c["embree_mismatches"]
        sided = c["embree_sided"]
        out.append(f"| `{k}` | {d} | {rate(c['false_hits'] / n)} | {rate(c['false_misses'] / n)} | "
                   f"{c['ulp_p50']} | {c['ulp_p99']} | {c['ulp_max']} | {'yes' if ident else 'NO'} ({isas}) | "
                   f"{em} ({sided['reference_with_kernel']} / {sided['reference_with_embree']}) | "
                   f"{'held' if held else 'BROKEN'} |")
    return out


def med(x):
    return None if x is None else x["median"]


def grate(x):
    return "–" if x is None else f"{x / 1e9:.2f} G/s" if x >= 1e8 else f"{x / 1e6:.1f} M/s"


def ratio(x):
    if isinstance(x, dict):
        x = x.get("median")
    return "–" if x is None else f"{x:.2f}×"


def bench_tables(bn):
    out = ["### Throughput", "",
           "Medians over repetitions on one core; ratios are medians of per-repetition ratios measured "
           "side by side in the same run. `plain` is the compiler-vectorized SoA slab loop "
           "(`-O3 -march=native`), `Embree` the one-box user-geometry scene through rtcIntersect16.", "",
           "| variant | ISA | rays | query | kernel | plain | kernel / plain | Embree | kernel / Embree | of bandwidth |",
           "|---|---|---:|---|---:|---:|---:|---:|---:|---:|"]
    for r in bn["rows"]:
        bw = r.get("bandwidth_fraction")
        out.append(f"| `{r['variant']}` | {r['isa']} | {r['rays']} | {r['query']} | {grate(med(r['kernel_rays_per_s']))} | "
                   f"{grate(med(r['plain_rays_per_s']))} | {ratio(r['ratio_plain'])} | "
                   f"{grate(med(r.get('embree_rays_per_s')))} | {ratio(r.get('ratio_embree'))} | "
                   f"{'–' if bw is None else f'{bw:.0%}'} |")
    for s in bn.get("skipped", []):
        out.append(f"\nSkipped: `{s['variant']}` {s['isa']}: {s['reason']}")
    return out


def leak_tables(lk):
    by = {}
    for c in lk["cells"]:
        by.setdefault((c["kernel"], c["mesh"]), []).append(c)
    out = ["### Leaks on closed meshes", "",
           f"Seed {lk['seed']}, {lk['rays_per_mesh']} rays per mesh from an inside point, aimed in turn at "
           "interior points of faces, at points on shared edges and exactly at vertices (`isect leaks`). "
           "A leak is a ray that hits nothing. Counts are the largest over the ISAs run.", "",
           "| variant | mesh | rays | leaks | per million | face | edge | vertex | ISAs |",
           "|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for (k, m), cs in sorted(by.items()):
        worst = max(cs, key=lambda x: x["leaks"])
        n = max(worst["rays"], 1)
        t = worst["by_target"]
        isas = ",".join(sorted(x["isa"] for x in cs))
        same = len({x["leaks"] for x in cs}) == 1
        out.append(f"| `{k}` | {m} | {worst['rays']} | {worst['leaks']} | {worst['leaks'] * 1e6 / n:.0f} | "
                   f"{t['face']['leaks']} | {t['edge']['leaks']} | {t['vertex']['leaks']} | "
                   f"{isas}{'' if same else ' (differ)'} |")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fuzz", required=True)
    ap.add_argument("--bench")
    ap.add_argument("--leaks")
    ap.add_argument("--doc", required=True)
    ap.add_argument("--command", required=True)
    a = ap.parse_args()
    lines = [f"Generated {datetime.date.today().isoformat()} on `{platform.node() or 'this machine'}` "
             f"({platform.processor() or platform.machine()}) by `{a.command}`. Do not edit by hand.", ""]
    lines += fuzz_tables(load(a.fuzz))
    if a.leaks:
        lines += [""] + leak_tables(load(a.leaks))
    if a.bench:
        lines += [""] + bench_tables(load(a.bench))
    try:
        doc = open(a.doc).read()
    except OSError as e:
        fail(f"{a.doc}: {e}")
    begin, end = "<!-- BEGIN GENERATED -->", "<!-- END GENERATED -->"
    if begin not in doc or end not in doc:
        fail(f"{a.doc}: missing the generated-section markers")
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(a.doc + ".tmp", "w") as f:
        f.write(head + begin + "\n" + "\n".join(lines) + "\n" + end + tail)
    import os
    os.replace(a.doc + ".tmp", a.doc)


if __name__ == "__main__":
    main()
