#!/usr/bin/env python3
"""Tables and image preparation for benches/peers/run.sh.

  summarize.py table RAW.jsonl [--header FILE] [--compare FILE]
      Markdown tables from run.sh's raw.jsonl: one row per mesh x mode x threads with the
      median frame time of illume, llvmpipe and euc and illume / the faster peer; then the
      1 -> 2 thread scaling. A renderer run more than once for a row (run.sh --repeat) gets the
      median of its runs' medians (of the lower two of an even count: a real run's figure).
      The scaling table also splits illume's 2-thread runs by the core-to-core round trip
      measured before each (run.sh's core_rtt probe): vCPUs close (< 250 ns) or far apart,
      and gives illume's paired scaling over the repeats whose CPUs were even: every CPU's FMA
      throughput (run.sh's fma_rate probe, before each run) within 10 % of the fastest's.
      The scaling table's ceiling: in repeat k, each CPU's 1-thread time alone (run.sh's
      illume-alone, pinned) over its time while a second 1-thread run works on the other CPU
      (illume-beside), summed — the throughput two independent threads got from the machine
      relative to one alone, 2.00 when they do not slow each other — and illume's paired
      scaling over that ceiling, per repeat. And the scaling measured in one process
      (run.sh's illume-alternate: examples/alternate, 1- and 2-thread pools in turn), the
      median over the repeats of each run's median ratio, and the median over the rounds
      whose core probes (alternate's, around each round) read two full cores.
      With repeats, both tables add *paired* ratios: run k of illume against run k of the
      faster peer (and illume's run k at 1 thread against its run k at 2), which run.sh makes
      neighbours in time, the median of those R ratios — a shared host's slow and fast phases
      then hit both sides of each ratio instead of either median alone.
      Standard library only.
  summarize.py unbackground A.png B.png OUT_A.png OUT_B.png
      Sets each image's background (every pixel equal to its corner pixel) to black, so
      `illume compare` measures the shading and not the three renderers' different clear
      colours; prints the covered-pixel counts and how many pixels only one image covers.
      Needs numpy and Pillow (the llvmpipe peer's venv has both).
"""
import argparse
import json
import sys

RENDERERS = ("illume", "llvmpipe", "euc")


def run_ms(rec):
    r = rec.get("result")
    if r is None:
        return None
    return r.get("median_frame_ms", r.get("ms_median"))


def median(xs):
    """The middle value (the lower middle one of an even count: a real run's figure)."""
    return sorted(xs)[(len(xs) - 1) // 2]


def frame_ms(recs):
    """Median of the runs' median frame times (None if any run failed)."""
    ms = [run_ms(r) for r in recs]
    if not ms or any(m is None for m in ms):
        return None
    return median(ms)


def paired(num, dens):
    """Median over k of num[k]'s time / the least of dens' k-th times: the ratios of runs made
    next to each other (None unless every list has the same number of successful runs, > 1)."""
    if len(num) < 2 or any(len(x) != len(num) for x in dens):
        return None
    top, *rest = [[run_ms(r) for r in x] for x in [num] + dens]
    if None in top or any(None in x for x in rest):
        return None
    return median([t / min(x[k] for x in rest) for k, t in enumerate(top)])


# A core-to-core round trip below this means the two vCPUs were placed close (one L3).
CLOSE_NS = 250.0


def rtts(recs):
    """The core-to-core round trips (ns) measured before these runs, where recorded."""
    return [r["core_rtt_ns"] for r in recs if r.get("core_rtt_ns") is not None]


# CPUs count as even when the slowest one's FMA throughput is at least this share of the
# fastest's (fma_rate.rs): no CPU's core noticeably taken by another guest's thread.
EVEN = 0.9


def fma_rates(rec):
    """The per-CPU FMA throughputs measured before this run, or None."""
    r = rec.get("fma_per_ns")
    return r if r and all(isinstance(x, (int, float)) and x > 0 for x in r) else None


def even(rec):
    r = fma_rates(rec)
    return r is not None and min(r) >= EVEN * max(r)


def failed(recs):
    return any("error" in r for r in recs)


def triangles(recs):
    for rec in recs:
        r = rec.get("result") or {}
        n = r.get("triangles_in", r.get("triangles"))
        if n is not None:
            return n
    return None


def fmt(x):
    if x is None:
        return "—"
    return "%.1f" % x if x >= 10 else "%.2f" % x


def table(args):
    rows, order, loads = {}, [], []
    with open(args.raw) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            d = json.loads(line)
            k = (d["mesh"], d["mode"], d["threads"])
            if k not in rows:
                rows[k] = {}
                order.append(k)
            rows[k].setdefault(d["renderer"], []).append(d)
            loads.append(d.get("load1", 0.0))
    out = []
    if args.header:
        out += ["```"] + open(args.header).read().rstrip("\n").splitlines() + ["```", ""]
    out.append("| mesh | triangles | mode | threads | illume ms | llvmpipe ms | euc ms "
               "| illume / faster peer | paired | load (1 min) | others' CPU ms/frame "
               "| core round trip ns (illume runs) | FMA lanes/ns per CPU (illume runs) |")
    out.append("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|")
    tri_note = []
    for k in order:
        mesh, mode, t = k
        recs = rows[k]
        ms = {r: frame_ms(recs[r]) if r in recs else None for r in RENDERERS}
        tris = {r: triangles(recs[r]) for r in recs if triangles(recs[r]) is not None}
        if len(set(tris.values())) > 1:
            tri_note.append("%s: triangle counts differ %s" % (mesh, tris))
        ntri = tris.get("illume", next(iter(tris.values()), None))
        cells = []
        for r in RENDERERS:
            if r == "euc" and t != 1:
                cells.append("n/a (1 thread only)")
            elif r in recs and failed(recs[r]):
                cells.append("error")
            else:
                cells.append(fmt(ms[r]))
        peers = [(ms[r], r) for r in ("llvmpipe", "euc") if ms[r] is not None]
        if ms["illume"] is not None and peers:
            best, who = min(peers)
            ratio = "%.2f× (%s)" % (ms["illume"] / best, who)
        else:
            ratio = "—"
        dens = [recs[r] for r in ("llvmpipe", "euc") if r in recs]
        pr = paired(recs.get("illume", []), dens) if dens else None
        pair = "—" if pr is None else "%.2f×" % pr
        load = max(d.get("load1", 0.0) for r in RENDERERS for d in recs.get(r, []))
        lp = [(d.get("result") or {}).get("foreign_cpu_ms_per_frame") for d in recs.get("llvmpipe", [])]
        lp = [x for x in lp if x is not None]
        foreign = max(lp) if lp else None
        trips = " / ".join("%.0f" % x for x in rtts(recs.get("illume", []))) or "—"
        rates = [fma_rates(d) for d in recs.get("illume", [])]
        fma = " · ".join("/".join("%.0f" % x for x in r) for r in rates if r) or "—"
        out.append("| %s | %s | %s | %d | %s | %s | %s | %s | %s | %.2f | %s | %s | %s |" % (
            mesh, "{:,}".format(ntri) if ntri is not None else "—", mode, t,
            cells[0], cells[1], cells[2], ratio, pair, load,
            "—" if foreign is None else "%.0f" % foreign, trips, fma))
    out.append("")
    runs = max(len(recs.get(r, [])) for recs in rows.values() for r in RENDERERS)
    if runs > 1:
        out.append("Each time is the median of %d runs' median frame times (the runs interleaved: "
                   "illume, llvmpipe, euc at 1 thread, illume, llvmpipe at 2, again); others' CPU is the largest of the "
                   "llvmpipe runs'. Paired: the median of the %d ratios of illume's run k to "
                   "the faster peer's run k (run next to it)." % (runs, runs))
    out.append("Others' CPU: CPU time other processes used per llvmpipe frame (render.py's "
               "`foreign_cpu_ms_per_frame`, from /proc/stat); about one frame time means a whole "
               "core was taken by other work.")
    out.append("Ratio < 1: illume is faster; the issue's target is ≤ 0.50× at every row. "
               "llvmpipe at 2 threads = LP_NUM_THREADS=1 (one raster thread + the calling thread).")
    for n in tri_note:
        out.append("Note: " + n)
    if loads and max(loads) > 1.0:
        out.append("**Noisy:** the 1-minute load average reached %.2f during the run (others were "
                   "working on this %s); treat differences under ~30 %% as noise." % (
                       max(loads), "machine"))
    out.append("")
    out.append("Scaling, 1 → 2 threads (frame time at 1 thread / at 2 threads; 2.00 is perfect):")
    out.append("")
    out.append("| mesh | mode | illume | illume, paired | illume, in one process "
               "| in one process, two full cores | in one process: 2t idle / work | llvmpipe "
               "| illume, vCPUs close | illume, vCPUs far | illume, paired, CPUs even "
               "| ceiling: two 1-thread runs at once | illume, paired / ceiling |")
    out.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    seen = set()
    for mesh, mode, _ in order:
        if (mesh, mode) in seen:
            continue
        seen.add((mesh, mode))
        cells = []
        for r in ("illume", "llvmpipe"):
            a = rows.get((mesh, mode, 1), {}).get(r)
            b = rows.get((mesh, mode, 2), {}).get(r)
            x, y = (frame_ms(a) if a else None), (frame_ms(b) if b else None)
            cells.append("%.2f×" % (x / y) if x and y else "—")
            if r == "illume":
                # Run k at 1 thread over run k at 2 threads (neighbours in time).
                pr = paired(a or [], [b or []])
                cells.append("—" if pr is None else "%.2f×" % pr)
                # examples/alternate: the median over the repeats of each run's median ratio.
                runs = [d.get("result") or {}
                        for d in rows.get((mesh, mode, 2), {}).get("illume-alternate", [])]
                alt = [x["median_ratio"] for x in runs if x.get("median_ratio") is not None]
                cells.append("%.2f× (%d)" % (median(alt), len(alt)) if alt else "—")
                # Its rounds, all repeats pooled, whose core probes before and after both
                # read two full cores.
                full, total = [], 0
                for x in runs:
                    probes = zip(x.get("ratios", []), x.get("core_probe_before", []),
                                 x.get("core_probe_after", []))
                    for q, p0, p1 in probes:
                        total += 1
                        if None not in (q, p0, p1) and min(p0, p1) >= x.get("two_cores", 1.9):
                            full.append(q)
                cells.append("%.2f× (%d of %d rounds)" % (median(full), len(full), total)
                             if full else "— (0 of %d rounds)" % total)
                # Where the rest went, over the same rounds pooled: the 2-thread pool's time
                # waiting in its phases, and its workers' time over the 1-thread pool's.
                idle = [v for x in runs for v in x.get("idle_2t", []) if v is not None]
                work = [v for x in runs for v in x.get("work_2t_over_1t", []) if v is not None]
                cells.append("%.0f %% / %.2f" % (100 * median(idle), median(work))
                             if idle and work else "—")
        # illume's 2-thread runs by the placement measured just before each.
        one = rows.get((mesh, mode, 1), {}).get("illume") or []
        two = rows.get((mesh, mode, 2), {}).get("illume") or []
        x = frame_ms(one) if one else None
        for close in (True, False):
            part = [d for d in two if d.get("core_rtt_ns") is not None
                    and (d["core_rtt_ns"] < CLOSE_NS) == close]
            y = frame_ms(part) if part else None
            cells.append("%.2f× (%d of %d runs)" % (x / y, len(part), len(two)) if x and y else
                         "— (0 of %d runs)" % len(two))
        # Paired scaling over the repeats k whose 1- and 2-thread runs both had even CPUs.
        ks = [k for k in range(min(len(one), len(two))) if even(one[k]) and even(two[k])]
        pr = paired([one[k] for k in ks], [[two[k] for k in ks]]) if len(ks) > 1 else None
        cells.append("%.2f× (%d of %d pairs)" % (pr, len(ks), len(two)) if pr else
                     "— (%d of %d pairs)" % (len(ks), len(two)))
        # Ceiling: in repeat k, each CPU's time alone over its time beside the other, summed.
        alone = rows.get((mesh, mode, 1), {}).get("illume-alone") or []
        pair = rows.get((mesh, mode, 1), {}).get("illume-beside") or []
        ceil, eff = [], []
        for k in range(min(len(one), len(two), len(alone) // 2, len(pair) // 2)):
            t1, t2 = run_ms(one[k]), run_ms(two[k])
            a0, a1 = run_ms(alone[2 * k]), run_ms(alone[2 * k + 1])
            b0, b1 = run_ms(pair[2 * k]), run_ms(pair[2 * k + 1])
            if None in (t1, t2, a0, a1, b0, b1):
                continue
            ceil.append(a0 / b0 + a1 / b1)
            eff.append((t1 / t2) / ceil[-1])
        cells.append("%.2f× (%d)" % (median(ceil), len(ceil)) if ceil else "—")
        cells.append("%.0f %%" % (100 * median(eff)) if eff else "—")
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |"
                   % (mesh, mode, *cells))
    out.append("")
    out.append("In one process: examples/alternate after each repeat's runs, a 1-thread and a "
               "2-thread pool rendering the mesh in turn, 5 rounds of the same frame count, the "
               "depth discarded as the CLI does; each run's median of its rounds' 1t/2t ratios, "
               "then the median over the runs (their count in brackets). Rounds a few frames "
               "apart see a shared host in mostly the same state; separate runs do not. "
               "Two full cores: the rounds (all repeats pooled) whose core probes just before "
               "and just after both read ≥ 1.90 — register-only chains on one thread, then on "
               "both threads at once, 2 · t(1) / t(2) — the median of their ratios; a probe near "
               "1.0–1.3 means the host ran the two vCPUs on one physical core at the time. "
               "2t idle / work (all rounds pooled, medians): the share of the 2-thread pool's "
               "time in its parallel phases that a worker spent waiting for the other, and the "
               "workers' time in those phases at 2 threads over the same at 1 thread — above "
               "1.00 the same work ran slower on each of the two threads (shared caches or "
               "memory, or a core shared with other work), which no scheduling wins back; "
               "roughly, scaling ≈ 2 · (1 − idle) / work.")
    out.append("Core round trip: two threads handing a cache line back and forth (core_rtt.rs), "
               "measured before every run. On a VM the vCPUs' placement changes now and then; "
               "close (< %.0f ns) they share a cache, far apart every line one thread writes "
               "and the other reads costs the longer trip." % CLOSE_NS)
    out.append("FMA lanes/ns: each CPU's f32 FMA throughput (fma_rate.rs, pinned to it) measured "
               "before every run; a vCPU is a hardware thread, and another guest's thread on the "
               "same core takes a share of its pipes. Even: the slowest CPU within %.0f %% of the "
               "fastest before both runs of the pair; a throughput-bound 1 → 2 thread scaling "
               "cannot exceed (sum of the rates) / (the rate of the 1-thread run's CPU)."
               % (100 * (1 - EVEN)))
    out.append("Ceiling: after each repeat's 2-thread runs, a 1-thread illume run pinned to "
               "each CPU alone, then two at once, one pinned to each; each CPU's time alone over "
               "its time beside the other, summed (the median over the repeats, their count in "
               "brackets). It is 2.00× when two threads do not slow each other; shared memory "
               "bandwidth, shared caches and other guests on the host's cores lower it. Not a "
               "strict bound: the two runs hold two meshes and framebuffers, a 2-thread run one. "
               "Paired / ceiling: per repeat, the paired scaling over the ceiling, the median.")
    if args.compare:
        out += ["", "Image cross-check (sphere 32×64, 1 thread; `illume compare`):", "", "```"]
        out += open(args.compare).read().rstrip("\n").splitlines() + ["```"]
    print("\n".join(out))


def unbackground(args):
    import numpy as np
    from PIL import Image

    masks, imgs = [], []
    for src, dst in ((args.a, args.out_a), (args.b, args.out_b)):
        img = np.array(Image.open(src).convert("RGB"))
        bg = (img == img[0, 0]).all(axis=-1)
        img[bg] = 0
        Image.fromarray(img, "RGB").save(dst)
        masks.append(~bg)
        imgs.append(img.astype(np.int16))
    both = masks[0] & masks[1]
    d = np.abs(imgs[0] - imgs[1]).max(axis=-1)[both]
    print("covered A %d px, B %d px, only one covers %d px; of the %d both cover, %d differ, "
          "max 8-bit difference %d" % (masks[0].sum(), masks[1].sum(), (masks[0] != masks[1]).sum(),
                                       both.sum(), (d > 0).sum(), d.max() if d.size else 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table")
    t.add_argument("raw")
    t.add_argument("--header")
    t.add_argument("--compare")
    u = sub.add_parser("unbackground")
    for a in ("a", "b", "out_a", "out_b"):
        u.add_argument(a)
    args = ap.parse_args()
    {"table": table, "unbackground": unbackground}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
