#!/usr/bin/env python3
"""Speed against error of raio's path integrator beside Mitsuba 3 and Blender Cycles (issue 27).

For each scene (those of benches/path_peers.py: cornell_point, cornell_area, suzanne_sky) every
configuration renders the same image at each of --sweep-spp, interleaved (the spp outer, the
renderers inner, so a slow spell of the machine falls on all of them), and its RMSE is taken
against its own long reference (--ref-spp; raio's rendered by raio with its default settings).
Then, per scene, the equal-error figure of the issue: the time each configuration needs to reach
the RMSE that Mitsuba's first configuration reaches at --target-spp, interpolated log-log between
the sweep's points (extrapolated from the last two, and marked so, when it is outside them).

Times: Mitsuba's and Cycles' as benches/path_peers.py takes them (the render call; Cycles minus
its 1-spp render); raio's is the render time its summary line reports (the render loop: its
scene loading and BVH build, a few milliseconds here, are outside it, as the peers' are).

    /work/venv-peers/bin/python benches/path_sweep.py --raio target/release/raio \\
        --work /tmp/pp_ee --reuse-refs --json docs/path_sweep.json --svg docs/path_sweep.svg
    /work/venv-peers/bin/python benches/path_sweep.py --plot-only --json docs/path_sweep.json --svg docs/path_sweep.svg

Setup as in benches/path_peers.py (the venv with mitsuba and bpy==5.0.1, libllvm19).
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

COLOURS = {"raio": "#1a9850", "mitsuba": "#2166ac", "cycles": "#d6604d"}
DASHES = ["", "6,3", "2,3", "8,3,2,3"]


def raio_render(args, scene, spp, width, out, extra, env, seed):
    """raio's render of `scene`; returns (render seconds from its summary line, wall seconds)."""
    cmd = [args.raio, "render", scene, "--width", str(width), "--height", str(width), "--spp", str(spp),
           "--threads", str(args.threads), "--seed", str(seed), "--integrator", "path", "--filter", "box",
           "-o", out, "--environment", env or "0"] + extra
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"raio failed: {' '.join(cmd)}\n{proc.stderr[-3000:]}")
    found = re.search(r"([0-9.]+) s on \d+ threads", proc.stderr)
    render_s = float(found.group(1)) if found else wall
    print(f"  raio     {' '.join(extra) or 'default':24s} {os.path.basename(scene):22s} {spp:6d} spp render {render_s:8.2f} s", flush=True)
    return render_s, wall, " ".join(cmd)


def configurations(args):
    """(key, renderer, label, settings) of every configuration swept."""
    out = []
    for item in args.raio_configs.split(","):
        name, _, extra = item.partition("=")
        out.append((f"raio_{name}", "raio", f"raio path, {name}", extra.split()))
    for variant, sampler in pp.mitsuba_configs(args):
        out.append((f"mitsuba_{variant}_{sampler}", "mitsuba", f"Mitsuba {variant}, {sampler}", (variant, sampler)))
    out.append(("cycles", "cycles", "Cycles", None))
    return out


def reference(args, runner, name, scene, env, key, renderer, settings, d):
    """The long reference of one configuration's renderer (shared by a renderer's configurations:
    raio's by its default settings, Mitsuba's by its first configuration)."""
    path = os.path.join(d, f"{name}_{key}_{args.ref_spp}.exr")
    side = path + ".json"
    if args.reuse_refs and os.path.exists(path) and os.path.exists(side):
        print(f"  reusing {path}")
        return path
    if renderer == "raio":
        render_s, _, cmd = raio_render(args, scene, args.ref_spp, args.width, path, settings, env, seed=4)
        meta = {"render_s": render_s, "command": cmd}
    else:
        variant, sampler = settings if settings else (None, None)
        meta = runner.render(renderer, scene, args.ref_spp, args.width, path, variant=variant, sampler=sampler, seed=4, env=env)
    with open(side, "w") as f:
        json.dump(meta, f)
    return path


def sweep_scene(args, runner, name, d):
    scene = pp.scene_path(name, runner.work)
    env = pp.env_for(runner, name)
    configs = configurations(args)
    refs = {}
    for key, renderer, _, settings in configs:
        if renderer not in refs:
            refs[renderer] = pp.read_image(reference(args, runner, name, scene, env, key, renderer, settings, d))
    points = {key: [] for key, *_ in configs}
    for spp in args.sweep_spp:
        for key, renderer, _, settings in configs:
            out = os.path.join(d, f"{name}_{key}_{spp}.exr")
            if renderer == "raio":
                seconds, _, _ = raio_render(args, scene, spp, args.width, out, settings, env, seed=3)
            else:
                variant, sampler = settings if settings else (None, None)
                res = runner.render(renderer, scene, spp, args.width, out, variant=variant, sampler=sampler, seed=3, env=env, warmup=True)
                seconds = res.get("trace_s", res["render_s"])
            error = pp.rmse(pp.read_image(out), refs[renderer])
            points[key].append({"spp": spp, "time_s": seconds, "rmse": error})
            print(f"  -> {name} {key} {spp} spp: RMSE {error:.5f} in {seconds:.2f} s", flush=True)
    return {"configs": [{"key": k, "renderer": r, "label": l} for k, r, l, _ in configs], "points": points}


def time_to_reach(points, target):
    """Seconds a sweep needs to reach RMSE `target`, log-log between its points; (seconds,
    extrapolated?)."""
    pts = sorted((p["time_s"], p["rmse"]) for p in points if p["time_s"] > 0 and p["rmse"] > 0)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e1 <= target <= e0 and e0 != e1:
            f = math.log(e0 / target) / math.log(e0 / e1)
            return math.exp(math.log(t0) + f * math.log(t1 / t0)), False
    if len(pts) < 2:
        return None, True
    (t0, e0), (t1, e1) = (pts[-2], pts[-1]) if target < pts[-1][1] else (pts[0], pts[1])
    if e0 == e1:
        return None, True
    slope = math.log(t1 / t0) / math.log(e1 / e0)
    return math.exp(math.log(t1) + slope * math.log(target / e1)), True


def equal_error(args, result):
    """Per scene: the target (Mitsuba's first configuration at --target-spp) and each
    configuration's time to reach it, with its ratio to each peer's."""
    table = {}
    for name, rec in result["scenes"].items():
        configs = rec["configs"]
        first_mitsuba = next(c["key"] for c in configs if c["renderer"] == "mitsuba")
        at = [p for p in rec["points"][first_mitsuba] if p["spp"] == args.target_spp]
        if not at:
            continue
        target = at[0]["rmse"]
        times = {c["key"]: time_to_reach(rec["points"][c["key"]], target) for c in configs}
        table[name] = {"target_rmse": target, "target_config": first_mitsuba, "times": {k: {"seconds": s, "extrapolated": x} for k, (s, x) in times.items()}}
    return table


def print_tables(result):
    for name, rec in result["scenes"].items():
        print(f"\n{name}: RMSE against each renderer's own {result['settings']['ref_spp']}-spp reference")
        print(f"  {'configuration':36s} " + " ".join(f"{p['spp']:>14d}" for p in next(iter(rec['points'].values()))))
        for c in rec["configs"]:
            cells = " ".join(f"{p['rmse']:.4f}/{p['time_s']:6.2f}s" for p in rec["points"][c["key"]])
            print(f"  {c['label']:36s} {cells}")
        ee = result["equal_error"].get(name)
        if not ee:
            continue
        print(f"  equal error: RMSE {ee['target_rmse']:.5f} ({ee['target_config']} at {result['settings']['target_spp']} spp); seconds to reach it:")
        for c in rec["configs"]:
            t = ee["times"][c["key"]]
            mark = " (extrapolated)" if t["extrapolated"] else ""
            print(f"    {c['label']:36s} {t['seconds']:8.2f} s{mark}" if t["seconds"] else f"    {c['label']:36s}        -")


def svg_panel(rec, ee, x0, y0, w, h, title):
    """One log-log panel (RMSE against seconds) as SVG elements."""
    pts = [p for c in rec["configs"] for p in rec["points"][c["key"]] if p["time_s"] > 0 and p["rmse"] > 0]
    tx = [math.log10(p["time_s"]) for p in pts]
    ty = [math.log10(p["rmse"]) for p in pts]
    lx0, lx1 = math.floor(min(tx) * 2) / 2, math.ceil(max(tx) * 2) / 2
    ly0, ly1 = math.floor(min(ty) * 2) / 2, math.ceil(max(ty) * 2) / 2
    px = lambda v: x0 + 60 + (math.log10(v) - lx0) / (lx1 - lx0) * (w - 80)
    py = lambda v: y0 + h - 40 - (math.log10(v) - ly0) / (ly1 - ly0) * (h - 70)
    out = [f'<text x="{x0 + w / 2}" y="{y0 + 18}" text-anchor="middle" font-size="15">{title}</text>',
           f'<rect x="{x0 + 60}" y="{y0 + 30}" width="{w - 80}" height="{h - 70}" fill="none" stroke="#444"/>']
    for k in range(int(lx0 * 2), int(lx1 * 2) + 1):
        v = 10 ** (k / 2)
        out.append(f'<line x1="{px(v):.1f}" y1="{y0 + 30}" x2="{px(v):.1f}" y2="{y0 + h - 40}" stroke="#ddd"/>')
        out.append(f'<text x="{px(v):.1f}" y="{y0 + h - 24}" text-anchor="middle" font-size="11">{v:.3g}</text>')
    for k in range(int(ly0 * 2), int(ly1 * 2) + 1):
        v = 10 ** (k / 2)
        out.append(f'<line x1="{x0 + 60}" y1="{py(v):.1f}" x2="{x0 + w - 20}" y2="{py(v):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{x0 + 55}" y="{py(v) + 4:.1f}" text-anchor="end" font-size="11">{v:.3g}</text>')
    out.append(f'<text x="{x0 + w / 2}" y="{y0 + h - 6}" text-anchor="middle" font-size="12">render time (s), 2 threads</text>')
    out.append(f'<text x="{x0 + 14}" y="{y0 + h / 2}" text-anchor="middle" font-size="12" transform="rotate(-90 {x0 + 14} {y0 + h / 2})">RMSE</text>')
    if ee:
        out.append(f'<line x1="{x0 + 60}" y1="{py(ee["target_rmse"]):.1f}" x2="{x0 + w - 20}" y2="{py(ee["target_rmse"]):.1f}" stroke="#888" stroke-dasharray="3,3"/>')
    seen = {}
    legend_y = y0 + 46
    for c in rec["configs"]:
        n = seen.get(c["renderer"], 0)
        seen[c["renderer"]] = n + 1
        colour, dash = COLOURS[c["renderer"]], DASHES[n % len(DASHES)]
        line = " ".join(f"{px(p['time_s']):.1f},{py(p['rmse']):.1f}" for p in rec["points"][c["key"]] if p["time_s"] > 0 and p["rmse"] > 0)
        out.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>')
        for p in rec["points"][c["key"]]:
            if p["time_s"] > 0 and p["rmse"] > 0:
                out.append(f'<circle cx="{px(p["time_s"]):.1f}" cy="{py(p["rmse"]):.1f}" r="3" fill="{colour}"><title>{c["label"]}: {p["spp"]} spp, {p["time_s"]:.2f} s, RMSE {p["rmse"]:.4f}</title></circle>')
        out.append(f'<line x1="{x0 + w - 200}" y1="{legend_y}" x2="{x0 + w - 175}" y2="{legend_y}" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>')
        out.append(f'<text x="{x0 + w - 170}" y="{legend_y + 4}" font-size="11">{c["label"]}</text>')
        legend_y += 15
    return out


def write_svg(result, path):
    names = list(result["scenes"])
    w, h = 520, 400
    s = result["settings"]
    body = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w * len(names)}" height="{h + 30}" font-family="sans-serif">',
            f'<rect width="100%" height="100%" fill="white"/>',
            f'<text x="10" y="20" font-size="16">Path tracing, time against error: {s["width"]}x{s["width"]}, spp {", ".join(map(str, s["sweep_spp"]))}; dashed grey: Mitsuba\'s RMSE at {s["target_spp"]} spp</text>']
    for i, name in enumerate(names):
        body += svg_panel(result["scenes"][name], result["equal_error"].get(name), i * w, 30, w, h, name)
    body.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(body) + "\n")
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="+", default=["cornell_point", "cornell_area", "suzanne_sky"])
    ap.add_argument("--width", type=int, default=128, help="image width = height (default 128)")
    ap.add_argument("--sweep-spp", type=lambda s: [int(v) for v in s.split(",")], default=[16, 32, 64, 128, 256, 512])
    ap.add_argument("--target-spp", type=int, default=256, help="the spp of Mitsuba's render whose RMSE is the equal-error target")
    ap.add_argument("--ref-spp", type=int, default=8192)
    ap.add_argument("--reuse-refs", action="store_true", help="reuse the references already in --work")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--raio", default="target/release/raio")
    ap.add_argument("--raio-configs", default="sobol=,independent=--sampler independent", help="NAME=EXTRA ARGS,... (the first renders raio's reference)")
    ap.add_argument("--mi-configs", default="llvm_ad_rgb:independent,llvm_ad_rgb:multijitter", help="Mitsuba VARIANT:SAMPLER,... (the first renders Mitsuba's reference and sets the target)")
    ap.add_argument("--work", default="/tmp/path_sweep", help="working folder (kept: the references can be reused)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--svg", default=None)
    ap.add_argument("--plot-only", action="store_true", help="draw --svg from --json, render nothing")
    # What path_peers' Runner reads.
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--mi-sampler", default="independent")
    ap.add_argument("--chunk", type=int, default=256)
    ap.add_argument("--bounces", type=int, default=64)
    ap.add_argument("--cycles-lighting-mode", default="COMPAT")
    ap.add_argument("--cycles-two-sided-emission", action="store_true")
    args = ap.parse_args()
    if args.plot_only:
        with open(args.json) as f:
            result = json.load(f)
        print_tables(result)
        write_svg(result, args.svg)
        return
    d = os.path.join(args.work, "equal_error")
    os.makedirs(d, exist_ok=True)
    runner = pp.Runner(args, args.work)
    result = {"machine": pp.machine_info(args), "command": " ".join(sys.argv[1:]),
              "settings": {"width": args.width, "sweep_spp": args.sweep_spp, "target_spp": args.target_spp, "ref_spp": args.ref_spp, "threads": args.threads},
              "scenes": {}}
    for name in args.scenes:
        result["scenes"][name] = sweep_scene(args, runner, name, d)
        result["equal_error"] = equal_error(args, result)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(result, f, indent=1)
    print_tables(result)
    if args.svg:
        write_svg(result, args.svg)


import path_peers as pp  # noqa: E402  (after sys.path is set)

if __name__ == "__main__":
    main()
