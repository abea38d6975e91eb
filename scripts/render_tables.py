#!/usr/bin/env python3
"""Renders isect fuzz / bench / crossover JSON as Markdown tables into a doc, between generated markers.

usage: render_tables.py [--fuzz FUZZ.json] [--bench BENCH.json] [--leaks LEAKS.json]
                        [--crossover CROSSOVER.json] [--gbench GB.json] [--obligations OBL.json]
                        [--section NAME] --doc docs/box.md --command "…"
At least one input is needed. The doc must contain the lines '<!-- BEGIN GENERATED -->' and
'<!-- END GENERATED -->', or with --section NAME '<!-- BEGIN GENERATED NAME -->' and
'<!-- END GENERATED NAME -->' (several generated sections can then share one doc).
With --crossover (and a triangle-family --bench) a summary of the triangle targets comes first; a
--bench with sphere rows gets a summary of the sphere targets.
"""
import argparse
import datetime
import json
import platform
import re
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


BASELINES = {
    "plain_slab_rays": "the compiler-vectorized SoA slab loop (`-O3 -march=native`)",
    "plain_moller_rays": "the compiler-vectorized textbook Möller–Trumbore loop (`-O3 -march=native`, one division)",
    "plain_moller_quad_rays": "the same Möller–Trumbore loop on both halves of the quad",
    "plain_sphere_rays": ("the compiler-vectorized textbook quadratic loop (the formula of `sphere.naive`, "
                          "`-O3 -march=native`; closest-all: t and normal, no uv)"),
    "plain_disk_rays": ("the compiler-vectorized textbook ray–disk loop (plane t, then the radius test; "
                        "`-O3 -march=native`; closest-all: t and normal, no uv)"),
    "plain_plane_rays": ("the compiler-vectorized textbook ray–plane loop (t = (offset − n·o)/(n·d); "
                         "`-O3 -march=native`; closest-all: t and normal, no uv)"),
}


def bench_tables(bn):
    rows = bn["rows"]
    baselines = sorted({r.get("baseline", "plain_slab_rays") for r in rows})
    triangle = any(b != "plain_slab_rays" for b in baselines)
    if not triangle:
        what = ("`plain` is the compiler-vectorized SoA slab loop (`-O3 -march=native`), `Embree` the one-box "
                "user-geometry scene through rtcIntersect16 (" + ", ".join(sorted({f"{r['embree_path']} path" for r in rows
                if r.get("embree_path")})) + "; docs/performance.md).")
    else:
        what = ("`plain` is the loop of the variant's family: " +
                "; ".join(f"`{b}`: {BASELINES.get(b, b)}" for b in baselines) + ". `Embree` is the one-primitive "
                "scene of the variant's type (" + ", ".join(sorted({f"{r['embree_path']} path" for r in rows
                                                                     if r.get("embree_path")})) +
                "), rtcIntersect16 for closest hits, rtcOccluded16 for `any`. `closest` asks for "
                + (bn["options"].get("closest_fields", "t") if "options" in bn else "t") +
                ", `closest-all` for t, id, normal and uv.")
    out = ["### Throughput", "",
           "Medians over repetitions on one core; ratios are medians of per-repetition ratios measured "
           "side by side in the same run. " + what, "",
           "| variant | ISA | rays | query | kernel | plain | kernel / plain | Embree | kernel / Embree | of bandwidth |",
           "|---|---|---:|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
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


def crossover_tables(cx):
    o = cx["options"]
    out = ["### Brute force or BVH: the crossover", "",
           f"{o['rays']} rays of the box workload against M triangles in the unit box "
           "(`perf::crossover_triangles`, seed " + str(o["seed"]) + "). Brute force is the variant's registry "
           "entry point (every ray against every triangle, closest hit with t and id); Embree is its BVH over "
           f"the same triangles ({o.get('embree_path', 'direct')} path, native triangles, RTC_SCENE_FLAG_NONE, "
           "rtcIntersect16, build time not counted). Both are timed side by side; `brute / Embree` is the "
           "median of the per-repetition ratios. `agree` is the share of rays on which both report the same "
           "hit or miss and the same triangle.", "",
           "| variant | ISA | M | brute force | Embree | brute / Embree | hit | agree |",
           "|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in cx["rows"]:
        ag = r.get("agreement")
        out.append(f"| `{r['variant']}` | {r['isa']} | {r['m']} | {grate(med(r['brute_rays_per_s']))} | "
                   f"{grate(med(r.get('embree_rays_per_s')))} | {ratio(r.get('ratio_brute_embree'))} | "
                   f"{r['brute_hit_fraction']:.1%} | {'–' if ag is None else f'{ag:.2%}'} |")
    out += ["", "| variant | ISA | Embree faster from M = | ratio 1 near M ≈ |", "|---|---|---:|---:|"]
    for c in cx["crossovers"]:
        fm, est = c.get("first_m"), c.get("estimate")
        out.append(f"| `{c['variant']}` | {c['isa']} | {'none measured' if fm is None else fm} | "
                   f"{'–' if est is None else f'{est:.0f}'} |")
    return out


def triangle_summary(bn, cx):
    """The triangle targets of docs/performance.md, read off the two runs."""
    rows = [r for r in (bn or {}).get("rows", []) if r.get("baseline", "plain_slab_rays") != "plain_slab_rays"]

    def find(variant, isa, rays, query):
        for r in rows:
            if (r["variant"], r["isa"], r["rays"], r["query"]) == (variant, isa, rays, query):
                return r
        return None

    out = ["### Triangle targets", "",
           "Read off the tables below. The watertight / Möller cost is the median of the per-repetition "
           "ratios of the two kernels timed side by side (`ratio_reference`; in runs without it, the ratio of "
           "their paired ratios to the plain loop); occlusion / closest-all pairs the kernel's two queries "
           "directly (`ratio_closest_all`).", "",
           "| what | ISA | rays | measured | target |", "|---|---|---:|---:|---|"]
    isas = sorted({r["isa"] for r in rows}, key=lambda i: ["scalar", "sse4", "avx2", "avx512"].index(i)
                  if i in ["scalar", "sse4", "avx2", "avx512"] else 9)
    sizes = sorted({r["rays"] for r in rows})
    for isa in isas:
        for n in sizes:
            m = find("triangle.moller", isa, n, "closest")
            w = find("triangle.watertight", isa, n, "closest")
            if m:
                out.append(f"| `triangle.moller` closest / plain loop | {isa} | {n} | {ratio(m['ratio_plain'])} | ≥ 1.0× |")
            if w and w.get("ratio_reference") is not None:
                cost = 1.0 / med(w["ratio_reference"])
                out.append(f"| `triangle.watertight` cost / `triangle.moller` cost | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
            elif m and w:
                cost = med(m["ratio_plain"]) / med(w["ratio_plain"])
                out.append(f"| `triangle.watertight` cost / `triangle.moller` cost | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
    best = isas[-1] if isas else None
    if best and sizes:
        n = sizes[0]
        for r in rows:
            if r["isa"] == best and r["rays"] == n and r["query"] == "closest" and r.get("ratio_embree") is not None:
                # The target is on a one-triangle scene; quads (against Embree's one-quad scene) are shown.
                held = r["variant"].startswith("triangle.")
                out.append(f"| `{r['variant']}` closest / Embree ({r.get('embree_path')}) | {best} | {n} | "
                           f"{ratio(r['ratio_embree'])} | {'≥ 30×' if held else 'reported'} |")
        for r in rows:
            if r["isa"] == best and r["rays"] == n and r["query"] == "any" and r.get("ratio_closest_all"):
                out.append(f"| `{r['variant']}` occlusion / closest with all fields | {best} | {n} | "
                           f"{ratio(r['ratio_closest_all'])} | > 1× |")
    for c in (cx or {}).get("crossovers", []):
        est = c.get("estimate")
        out.append(f"| `{c['variant']}` brute force = Embree BVH at M ≈ | {c['isa']} | {cx['options']['rays']} | "
                   f"{'–' if est is None else f'{est:.0f}'} (first M measured: {c.get('first_m')}) | reported |")
    return out


def shape_cost_summary(bn):
    """Per quadric shape: the stable variant's cost over the fast one's (sphere: naive), read off a
    bench run as the ratio of their paired ratios to the shape's plain loop."""
    rows = [r for r in bn.get("rows", []) if r.get("query") == "closest"]
    by = {(r["variant"], r["isa"], r["rays"]): r for r in rows}
    shapes = []
    for r in rows:
        shape = r["variant"].split(".")[0]
        if f"{shape}.stable" == r["variant"] and shape not in shapes:
            shapes.append(shape)
    out = []
    order = ["scalar", "sse4", "avx2", "avx512"]
    for shape in shapes:
        fast = "sphere.naive" if shape == "sphere" else f"{shape}.fast"
        keys = sorted({(r["isa"], r["rays"]) for r in rows if r["variant"] == f"{shape}.stable"},
                      key=lambda k: (order.index(k[0]) if k[0] in order else 9, k[1]))
        for isa, n in keys:
            st, fa = by.get((f"{shape}.stable", isa, n)), by.get((fast, isa, n))
            if st and st.get("baseline") != "plain_sphere_rays" and st.get("ratio_reference") is not None:
                cost = 1.0 / med(st["ratio_reference"])
                out.append(f"| `{shape}.stable` cost / `{fast}` cost (side by side) | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
            elif st and fa and st.get("baseline") != "plain_sphere_rays":
                if st.get("ratio_plain") is not None and fa.get("ratio_plain") is not None:
                    cost, how = med(fa["ratio_plain"]) / med(st["ratio_plain"]), "paired"
                else:
                    cost, how = med(fa["kernel_rays_per_s"]) / med(st["kernel_rays_per_s"]), "medians"
                out.append(f"| `{shape}.stable` cost / `{fast}` cost ({how}) | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
    if not out:
        return []
    return ["### Stable versus fast, per shape", "",
            "The cost ratio of each shape's stable variant to its fast one (closest query): *side by side*, the "
            "median of the per-repetition ratios of the two kernels timed in one group (`ratio_reference`); *paired*, the ratio of "
            "their paired ratios to the shape's plain loop (the plain loop cancels); *medians*, for shapes without a "
            "plain loop, the ratio of the two kernels' median rates in the same run. Spheres are in the targets "
            "above.", "",
            "| what | ISA | rays | measured | target |", "|---|---|---:|---:|---|"] + out


def gbench_block_tables(gb):
    """One ray × M primitives from a Google Benchmark JSON run (isect_benchmarks, aggregates): the
    median rate per block kernel and its paired ratio to the plain loop."""
    med_rows = {}
    for b in gb.get("benchmarks", []):
        if b.get("aggregate_name", "median") != "median":
            continue
        name = b.get("run_name", b["name"])
        med_rows[name] = b
    out = ["### One ray × M primitives", "",
           "`isect_benchmarks` (Google Benchmark, medians over repetitions): the registry's block kernels "
           "(`sphere_block_function`, SIMD across spheres, one ray broadcast) against the plain compiler-vectorized "
           "loop with the same output (`perf::plain_sphere_block`: t per sphere and hit bits), on `perf::sphere_row` "
           "(M spheres along the ray, every other one hit). Rates are spheres tested per second; `kernel / plain` is "
           "the median ratio measured side by side in the same process.", "",
           "| kernel | ISA | spheres | spheres/s | kernel / plain |", "|---|---|---:|---:|---:|"]
    found = False
    for name, b in med_rows.items():
        m = re.match(r"BM_(SphereBlock<([^,]+),([^>]+)>|PlainSphereBlock)/spheres:(\d+)", name)
        if not m:
            continue
        found = True
        rate = b.get("items_per_second")
        if m.group(1) == "PlainSphereBlock":
            out.append(f"| plain loop | – | {m.group(4)} | {grate(rate)} | 1× |")
        else:
            x = b.get("x_plain")
            out.append(f"| `{m.group(2)}` | {m.group(3)} | {m.group(4)} | {grate(rate)} | "
                       f"{'–' if x is None else f'{x:.2f}×'} |")
    if not found:
        return []
    shapes = ["", "The other shapes (`shape_block_function`, the same SIMD-across-primitives form) on a row like "
              "`perf::sphere_row` of disks, planes, capped cylinders or ellipsoids (benchmarks/main.cpp `shape_row`, "
              "every other one hit); they have no plain loop to pair with. Rates are primitives tested per second; "
              "`stable / fast` is the fast variant's median rate over the stable one's (the cost of stability).", "",
              "| kernel | ISA | primitives | primitives/s | stable / fast |", "|---|---|---:|---:|---:|"]
    rates = {}
    for name, b in med_rows.items():
        m = re.match(r"BM_ShapeBlock<([^,]+),([^>]+)>/([a-z]+):(\d+)", name)
        if m:
            rates[(m.group(1), m.group(2), m.group(3), int(m.group(4)))] = b.get("items_per_second")
    for (variant, isa, unit, n), rate in rates.items():
        cost = "–"
        if variant.endswith(".stable"):
            fast = rates.get((variant[: -len(".stable")] + ".fast", isa, unit, n))
            if fast and rate:
                cost = f"{fast / rate:.2f}×"
        shapes.append(f"| `{variant}` | {isa} | {n} {unit} | {grate(rate)} | {cost} |")
    return out + (shapes if rates else [])


def sphere_summary(bn):
    """The sphere targets of docs/quadric.md, read off a sphere bench run."""
    rows = [r for r in bn.get("rows", []) if r.get("baseline") == "plain_sphere_rays"]
    if not rows:
        return []

    def find(variant, isa, rays, query):
        for r in rows:
            if (r["variant"], r["isa"], r["rays"], r["query"]) == (variant, isa, rays, query):
                return r
        return None

    out = ["### Sphere targets", "",
           "Read off the table below. The stable / naive cost is the median of the per-repetition ratios of "
           "the two kernels timed side by side (`ratio_reference`; in runs without it, the ratio of their "
           "paired ratios to the plain loop).", "",
           "| what | ISA | rays | measured | target |", "|---|---|---:|---:|---|"]
    order = ["scalar", "sse4", "avx2", "avx512"]
    isas = sorted({r["isa"] for r in rows}, key=lambda i: order.index(i) if i in order else 9)
    sizes = sorted({r["rays"] for r in rows})
    for isa in isas:
        for n in sizes:
            st = find("sphere.stable", isa, n, "closest")
            nv = find("sphere.naive", isa, n, "closest")
            if st:
                out.append(f"| `sphere.stable` closest / plain naive loop | {isa} | {n} | {ratio(st['ratio_plain'])} | ≥ 0.8× |")
            if st and st.get("ratio_reference") is not None:
                cost = 1.0 / med(st["ratio_reference"])
                out.append(f"| `sphere.stable` cost / `sphere.naive` cost | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
            elif st and nv:
                cost = med(nv["ratio_plain"]) / med(st["ratio_plain"])
                out.append(f"| `sphere.stable` cost / `sphere.naive` cost | {isa} | {n} | {cost:.2f}× | ≤ 1.5× |")
    if isas and sizes:
        best, n = isas[-1], sizes[0]
        for r in rows:
            if r["isa"] == best and r["rays"] == n and r["query"] == "closest" and r.get("ratio_embree") is not None:
                out.append(f"| `{r['variant']}` closest / Embree ({r.get('embree_path')}) | {best} | {n} | "
                           f"{ratio(r['ratio_embree'])} | ≥ 30× |")
    return out


OBLIGATION_TEXT = {
    "plain": "the textbook loop of `isect bench`",
    "in double precision": "+ the same formula computed in double (t rounded to float)",
    "invalid rays miss": "+ a ray with a NaN/inf component or tnear > tfar misses",
    "invalid status": "+ and is reported invalid (status −1)",
    "t_exit": "+ t_exit written",
    "id": "+ the primitive id and sub-index written",
    "id and sub": "+ the id and the root's sub-index (entering / exiting) written",
    "finite coefficients": "+ subnormal directions read as zeros; d·d below 2^-126 or a non-finite a, b, c′, Δ misses",
    "zero directions": "+ no 0·∞ = NaN for zero direction components (1/d clamped to ±2^64)",
    "subnormal directions": "+ direction components below 2^-126 read as zeros",
}


def obligation_tables(ob):
    out = []
    for v in ob["options"]["variants"]:
        fields = next((k["fields"] for k in ob["kernels"] if k.get("ladder", k["variant"]) == v), "?")
        others = sorted({k["variant"] for k in ob["kernels"] if k.get("ladder") == v and k["variant"] != v})
        embree = {e["rays"]: e for e in ob.get("embree", []) if e["variant"] == v}
        out += [f"### What `{v}`'s promises cost a plain loop", "",
                f"Each row adds one promise of `{v}`'s contract to the compiler-vectorized loop of its family "
                "(`perf/baseline.h`, plain C++, `-O3 -march=native`) and is timed paired with the textbook loop; "
                f"`{v}`" + "".join(f" and `{o}`" for o in others) +
                f" (closest with {fields}: what the last level writes) are paired with the textbook loop "
                "and, separately, with the loop that keeps every promise (\"same contract\"). Medians of "
                "per-repetition ratios."
                + (" Embree's `rtcIntersect16` on the one-primitive scene and the same rays is paired with the "
                   "textbook loop too; a row's × Embree is its ratio to the textbook loop over Embree's."
                   if embree else ""), "",
                "| rays | loop | rate | / textbook loop | / same contract | × Embree |",
                "|---:|---|---:|---:|---:|---:|"]
        for n in ob["options"]["batches"]:
            e = embree.get(n)
            base = med(e["ratio_plain"]) if e and e.get("ratio_plain") else None

            def x_embree(r):
                r = med(r)
                return "–" if base is None or r is None else f"{r / base:.2f}×"
            for l in ob["levels"]:
                if l["rays"] == n and l["variant"] == v:
                    out.append(f"| {n} | {OBLIGATION_TEXT.get(l['obligation'], l['obligation'])} | "
                               f"{grate(med(l['rays_per_s']))} | {ratio(l['ratio_plain'])} | – | "
                               f"{x_embree(l['ratio_plain'])} |")
            if e:
                out.append(f"| {n} | Embree `rtcIntersect16` (one-primitive scene) | {grate(med(e['rays_per_s']))} | "
                           f"{ratio(e['ratio_plain'])} | – | " + ("1.00×" if base else e["status"]) + " |")
            for k in ob["kernels"]:
                if k["rays"] == n and k.get("ladder", k["variant"]) == v:
                    out.append(f"| {n} | `{k['variant']}` {k['isa']} | {grate(med(k['rays_per_s']))} | "
                               f"{ratio(k['ratio_plain'])} | {ratio(k['ratio_same_contract'])} | "
                               f"{x_embree(k['ratio_plain'])} |")
        out.append("")
    return out[:-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fuzz")
    ap.add_argument("--bench")
    ap.add_argument("--leaks")
    ap.add_argument("--crossover")
    ap.add_argument("--gbench", help="Google Benchmark JSON of the block kernels (isect_benchmarks)")
    ap.add_argument("--obligations", help="JSON of isect bench --obligations")
    ap.add_argument("--section", help="name of the generated section (markers '<!-- BEGIN GENERATED NAME -->')")
    ap.add_argument("--doc", required=True)
    ap.add_argument("--command", required=True)
    a = ap.parse_args()
    if not (a.fuzz or a.bench or a.leaks or a.crossover or a.gbench or a.obligations):
        fail("nothing to render: give --fuzz, --bench, --leaks, --crossover, --gbench or --obligations")
    lines = [f"Generated {datetime.date.today().isoformat()} on `{platform.node() or 'this machine'}` "
             f"({platform.processor() or platform.machine()}) by `{a.command}`. Do not edit by hand.", ""]
    parts = []
    bench = load(a.bench) if a.bench else None
    cross = load(a.crossover) if a.crossover else None
    if cross:
        parts.append(triangle_summary(bench, cross))
    if bench and sphere_summary(bench):
        parts.append(sphere_summary(bench))
    if bench and shape_cost_summary(bench):
        parts.append(shape_cost_summary(bench))
    if a.fuzz:
        parts.append(fuzz_tables(load(a.fuzz)))
    if a.leaks:
        parts.append(leak_tables(load(a.leaks)))
    if bench:
        parts.append(bench_tables(bench))
    if cross:
        parts.append(crossover_tables(cross))
    if a.gbench:
        blocks = gbench_block_tables(load(a.gbench))
        if not blocks:
            fail(f"{a.gbench}: no sphere block benchmarks in it")
        parts.append(blocks)
    if a.obligations:
        parts.append(obligation_tables(load(a.obligations)))
    for k, p in enumerate(parts):
        lines += ([""] if k else []) + p
    try:
        doc = open(a.doc).read()
    except OSError as e:
        fail(f"{a.doc}: {e}")
    name = f" {a.section}" if a.section else ""
    begin, end = f"<!-- BEGIN GENERATED{name} -->", f"<!-- END GENERATED{name} -->"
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
