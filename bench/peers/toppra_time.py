#!/usr/bin/env python3
"""Times toppra 0.6.10 and Tandem side by side on the bundled benchmark problems.

For each problem file in --problems and each N, in one run and interleaved (toppra, then Tandem,
for the same problem and N):

* toppra, in this process, exactly as the reference toppra results' `call` field records it (`crates/tandem-fixtures/data/topp/toppra/`):
  ``toppra.algorithm.TOPPRA(constraints, path, gridpoints, solver_wrapper='seidel',
  parametrizer='ParametrizeSpline').compute_parameterization(sd_start, sd_end, return_data=True)``
  with ``path = toppra.SplineInterpolator(ss_waypoints, waypoints)`` (scipy not-a-knot cubic),
  ``JointVelocityConstraint``, ``JointAccelerationConstraint`` (interpolation) and, for torque
  problems, ``JointTorqueConstraint`` (Pinocchio 4.1.0 RNEA, collocation, no dry friction). The
  path and the constraint objects are built once per problem; each repeat times two pieces:
    - ``init``: the ``TOPPRA(...)`` constructor. It builds the seidel solver wrapper, whose
      constructor evaluates the path on the grid and calls every constraint's
      ``compute_constraint_params`` (3 RNEA calls per gridpoint for torque, the interpolation
      rows for acceleration): this is toppra's equivalent of Tandem's row building;
    - ``solve``: ``compute_parameterization(sd_start, sd_end, return_data=True)``: backward pass
      (controllable sets) and forward pass. This is what toppra users time as "the solve" (toppra's
      own ``compute_trajectory`` log line times this call plus building the output spline, and
      excludes the constructor).
  ``total`` = init + solve of the same repeat. Each piece on two clocks: wall
  (time.perf_counter) and the thread's CPU time (time.thread_time).
* Tandem, as a subprocess: ``tandem solve <file> --method M --gridpoints N --repeat K --json``;
  its ``timing`` is the in-process time of building the constraint rows (path evaluation
  included) plus the solve, file loading excluded (wall clock). CPU time per RA solve: the
  CPU time (wait4(2)) of a ``--repeat K'`` process minus that of a ``--repeat 1`` process, over
  K' - 1 (see run_tandem_cpu); the peak RSS of a ``--repeat 1`` process, by GNU time.

Durations use the fixtures' formula T = sum 2 ds / (sd_i + sd_(i+1)) for both tools.
"""

import argparse
import datetime
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import warnings

from peers_common import ToppraProblem, dirty_files, fmt, portable, run_tandem, sh, versions

RA = "ra"


def parse_repeats(text):
    """'100:20,1000:20,10000:5' -> sorted [(100, 20), ...]: K for N <= key."""
    out = []
    for part in text.split(","):
        n, k = part.split(":")
        out.append((int(n), int(k)))
    return sorted(out)


def repeats_for(n, table):
    for limit, k in table:
        if n <= limit:
            return k
    return table[-1][1]


def _cpu_of_child(cmd):
    """Runs cmd; returns (exit code, user + system CPU seconds) of that child via wait4(2)."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, ru.ru_utime + ru.ru_stime


def peak_rss_mib(cmd):
    """Peak resident memory (MiB) of cmd, measured by GNU time (`/usr/bin/time -f %M`).

    Not wait4's ru_maxrss of a child of this process: Linux carries the forking process's
    high-water mark (this Python process, hundreds of MiB after toppra at large N) into the exec'd
    child's ru_maxrss. GNU time's own child is forked from a small process, so %M is the
    command's own peak."""
    gnu_time = "/usr/bin/time"
    if not os.path.exists(gnu_time):
        return None
    with tempfile.NamedTemporaryFile(mode="r", suffix=".rss") as f:
        rc = subprocess.run([gnu_time, "-f", "%M", "-o", f.name] + cmd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
        text = f.read().strip().splitlines()
    try:
        return int(text[-1]) / 1024.0 if rc == 0 else None
    except (IndexError, ValueError):
        return None


def run_tandem_cpu(binary, problem_file, n, wall_min_ms, pairs=3, target_ms=400.0):
    """CPU time per RA solve, robust to other processes' load: the CPU time of a process that
    solves K times minus that of one that solves once, divided by K - 1 (both load the files and
    print one result). K makes the K-solve process run about target_ms. Median over `pairs`
    estimates. Also the peak RSS of a one-solve process (loading, rows, solve, JSON output)."""
    k = int(min(20000, max(20, math.ceil(target_ms / max(wall_min_ms, 1e-3)))))
    base = [binary, "solve", problem_file, "--method", RA, "--gridpoints", str(n), "--certify", "off", "--json",
            "--repeat"]
    est = []
    for _ in range(pairs):
        rc1, cpu1 = _cpu_of_child(base + ["1"])
        rck, cpuk = _cpu_of_child(base + [str(k)])
        if rc1 != 0 or rck != 0:
            return {"status": "error", "message": "exit codes %d / %d" % (rc1, rck)}
        est.append((cpuk - cpu1) / (k - 1) * 1e3)
    return {"status": "ok", "cpu_ms_per_solve": statistics.median(est), "estimates_ms": est,
            "solves_per_process": k, "peak_rss_mib": peak_rss_mib(base + ["1"])}


def ratio(a, b):
    return None if a is None or b is None or b <= 0 else a / b


def _get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def build_rows(results):
    """One flat row per (problem, N): both clocks, both tools, ratios of medians."""
    rows = []
    for r in results:
        tp, td, tc = r["toppra"], r["tandem"]["ra"], r.get("tandem_cpu", {})
        tp_ok = tp.get("status") == "ok"
        td_ok = td.get("status") == "optimal"
        row = {"problem": r["problem"], "N": r["N"], "repeats": r["repeats"],
               "toppra_status": tp.get("status", "not run")}
        for clock in ("wall", "cpu"):
            for part in ("solve", "total"):
                for st in ("median", "min"):
                    row["toppra_%s_%s_ms_%s" % (clock, part, st)] = _get(tp, clock, part + "_ms", st) if tp_ok else None
        row["tandem_wall_ms_median"] = td["solve_ms"]["median"] if td_ok else None
        row["tandem_wall_ms_min"] = td["solve_ms"]["min"] if td_ok else None
        row["tandem_cpu_ms_per_solve"] = tc.get("cpu_ms_per_solve") if tc.get("status") == "ok" else None
        for part in ("solve", "total"):
            row["ratio_wall_toppra_%s_over_tandem" % part] = ratio(
                row["toppra_wall_%s_ms_median" % part], row["tandem_wall_ms_median"])
            row["ratio_cpu_toppra_%s_over_tandem" % part] = ratio(
                row["toppra_cpu_%s_ms_median" % part], row["tandem_cpu_ms_per_solve"])
        T_tp = tp.get("duration") if tp_ok else None
        T_td = td.get("duration") if td_ok else None
        row["duration_toppra_s"] = T_tp
        row["duration_tandem_s"] = T_td
        row["duration_rel_diff_tandem_minus_toppra"] = (
            None if T_tp is None or T_td is None else (T_td - T_tp) / T_tp)
        row["tandem_peak_rss_mib"] = tc.get("peak_rss_mib")
        rows.append(row)
    return rows


def _mm(a, b, spec):
    return "%s / %s" % (fmt(a, spec), fmt(b, spec))


def print_table(rows, out=sys.stdout):
    head = ("problem", "N", "toppra solve", "toppra total", "Tandem RA", "tot/T", "| cpu: toppra tot",
            "Tandem", "tot/T", "T toppra s", "T Tandem s", "rel diff")
    w = (18, 6, 17, 17, 15, 7, 17, 8, 7, 10, 10, 10)
    print("wall clock ms (median / min); cpu ms (toppra median; Tandem per solve)", file=out)
    print(" ".join(h.rjust(x) for h, x in zip(head, w)), file=out)
    for r in rows:
        cells = (
            r["problem"], str(r["N"]),
            _mm(r["toppra_wall_solve_ms_median"], r["toppra_wall_solve_ms_min"], ".2f"),
            _mm(r["toppra_wall_total_ms_median"], r["toppra_wall_total_ms_min"], ".2f"),
            _mm(r["tandem_wall_ms_median"], r["tandem_wall_ms_min"], ".3f"),
            fmt(r["ratio_wall_toppra_total_over_tandem"], ".1f"),
            fmt(r["toppra_cpu_total_ms_median"], ".2f"), fmt(r["tandem_cpu_ms_per_solve"], ".3f"),
            fmt(r["ratio_cpu_toppra_total_over_tandem"], ".1f"),
            fmt(r["duration_toppra_s"], ".6f"), fmt(r["duration_tandem_s"], ".6f"),
            fmt(r["duration_rel_diff_tandem_minus_toppra"], ".2e"),
        )
        print(" ".join(c.rjust(x) for c, x in zip(cells, w)), file=out)


GOALS = [
    # problem, N, min ratio toppra / Tandem, max Tandem ms
    ("a_panda_va", 1000, 50.0, 0.5),
    ("b2_panda_vat_tight", 1000, 20.0, 2.0),
]


def goal_lines(rows):
    def verdict(ok):
        return "-" if ok is None else ("met" if ok else "NOT met")

    lines = []
    for prob, n, min_ratio, max_ms in GOALS:
        r = next((r for r in rows if r["problem"] == prob and r["N"] == n), None)
        if r is None or r["tandem_wall_ms_median"] is None:
            lines.append("- %s, N = %d: not measured" % (prob, n))
            continue
        parts = []
        for clock, ms_key, ms_label in (("wall", "tandem_wall_ms_median", "median"),
                                        ("cpu", "tandem_cpu_ms_per_solve", "per solve")):
            ms = r[ms_key]
            rt = r["ratio_%s_toppra_total_over_tandem" % clock]
            rs = r["ratio_%s_toppra_solve_over_tandem" % clock]
            parts.append(
                "%s: Tandem %s ms %s (<= %g ms: %s); toppra total / Tandem = %s (>= %gx: %s), toppra solve "
                "alone / Tandem = %s (%s)" % (
                    "wall clock" if clock == "wall" else "CPU time", fmt(ms, ".4f"), ms_label, max_ms,
                    verdict(None if ms is None else ms <= max_ms), fmt(rt, ".1f"), min_ratio,
                    verdict(None if rt is None else rt >= min_ratio), fmt(rs, ".1f"),
                    verdict(None if rs is None else rs >= min_ratio)))
        lines.append("- **%s, N = %d**: %s." % (prob, n, "; ".join(parts)))
    return lines


def certified_lines(results):
    """The table of Tandem RA certified (tandem solve --certify on) against toppra's total."""
    L = ["## Tandem RA certified against toppra", "",
         "The tables above time the planners' own plans (`--certify off`; toppra has no other). Here Tandem "
         "plans with `--certify on`: the same solve, then the dense check of the trajectory and the repair "
         "rounds until every limit holds between the gridpoints too (docs/certified.md). **Tandem certified** = "
         "`timing.solve_ms_median` + `certification.time_ms` (the check and repair run once, after the K "
         "timed solves). toppra's plan is not checked between its gridpoints.", "",
         "| problem | N | certified | rounds | toppra total ms | Tandem certified ms | toppra total / Tandem certified "
         "| T toppra s | T certified s | price |",
         "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in results:
        tc = r.get("tandem_certified") or {}
        c = tc.get("certification")
        tp = r["toppra"]
        if tc.get("status") != "optimal" or c is None:
            L.append("| %s | %d | %s | - | - | - | - | - | - | - |" % (r["problem"], r["N"], tc.get("status", "not run")))
            continue
        ms = tc["solve_ms"]["median"] + c["time_ms"]
        tp_ms = _get(tp, "wall", "total_ms", "median") if tp.get("status") == "ok" else None
        L.append("| %s | %d | %s | %d | %s | %s | %s | %s | %s | %+.4f%% |" % (
            r["problem"], r["N"], "yes" if c["certified"] else "NO", c["rounds"], fmt(tp_ms, ".2f"), fmt(ms, ".3f"),
            fmt(ratio(tp_ms, ms), ".1f"), fmt(tp.get("duration"), ".6f"), fmt(c["duration"], ".6f"),
            c["price_percent"]))
    L.append("")
    return L


def markdown(meta, rows, results, copp):
    L = []
    L.append("# Tandem vs toppra (and copp): results of `bench/peers/run.sh`")
    L.append("")
    L.append("Generated by `bench/peers/toppra_time.py` on %s; do not edit by hand, rerun `bench/peers/run.sh`. "
             "What each number includes: `bench/peers/README.md`." % meta["date"])
    L.append("")
    L.append("## Machine")
    L.append("")
    L.append("```")
    L.append("$ nproc")
    L.append(meta["nproc"])
    L.append("$ lscpu | head")
    L.append(meta["lscpu_head"])
    L.append("$ uname; load average (1, 5, 15 min) before and after the toppra/Tandem part")
    L.append(meta["uname"])
    L.append("before: %s" % meta["loadavg_before"])
    L.append("after:  %s" % meta.get("loadavg_after", "-"))
    L.append("```")
    L.append("")
    L.append("Versions: %s. Tandem: `%s`, built in release from the %s." % (
        ", ".join("%s %s" % kv for kv in meta["versions"].items()), meta["tandem_binary"], meta["tandem_source"]))
    L.append("")
    L.append("The machine's 2 cores are shared with other sessions: wall-clock times of long repeats include time "
             "the process spent waiting for a core. The CPU-time table is the load-robust comparison.")
    L.append("")
    L.append("## toppra 0.6.10 (seidel) vs Tandem RA: wall clock, same run, interleaved")
    L.append("")
    L.append("ms, `median / min` over K repeats (%s; toppra gets one more, untimed, warm-up solve). "
             "**toppra solve** = `compute_parameterization(0, 0)`; **toppra total** = `TOPPRA(...)` constructor "
             "(path evaluation and constraint parameters, RNEA for torque) + `compute_parameterization`; "
             "**Tandem RA** = `tandem solve --repeat K` timing: constraint rows (path evaluation included) + RA "
             "solve, in-process. Ratios of medians. rel diff = (T Tandem - T toppra) / T toppra." % meta["repeats"])
    L.append("")
    L.append("| problem | N | toppra solve | toppra total | Tandem RA | toppra solve / Tandem | toppra total / Tandem | T toppra s | T Tandem s | rel diff | Tandem peak RSS MiB |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        ok = r["toppra_status"] == "ok"
        L.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["problem"], r["N"],
            _mm(r["toppra_wall_solve_ms_median"], r["toppra_wall_solve_ms_min"], ".2f") if ok else r["toppra_status"],
            _mm(r["toppra_wall_total_ms_median"], r["toppra_wall_total_ms_min"], ".2f") if ok else r["toppra_status"],
            _mm(r["tandem_wall_ms_median"], r["tandem_wall_ms_min"], ".4f"),
            fmt(r["ratio_wall_toppra_solve_over_tandem"], ".1f"), fmt(r["ratio_wall_toppra_total_over_tandem"], ".1f"),
            fmt(r["duration_toppra_s"], ".6f"), fmt(r["duration_tandem_s"], ".6f"),
            fmt(r["duration_rel_diff_tandem_minus_toppra"], ".2e"), fmt(r["tandem_peak_rss_mib"], ".1f")))
    L.append("")
    L.append("## The same in CPU time")
    L.append("")
    L.append("toppra: `time.thread_time()` around the same calls, `median / min` over the same repeats. Tandem: CPU "
             "time (user + system, wait4) of a `--repeat K'` process minus that of a `--repeat 1` process, over "
             "K' - 1 (K' chosen for about 0.4 s of solving; median of 3 such pairs): the steady-state CPU time of "
             "one rows + solve.")
    L.append("")
    L.append("| problem | N | toppra solve cpu ms | toppra total cpu ms | Tandem RA cpu ms | K' | toppra solve / Tandem | toppra total / Tandem | Tandem us per stage |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r, rec in zip(rows, results):
        ok = r["toppra_status"] == "ok"
        tc = r["tandem_cpu_ms_per_solve"]
        L.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
            r["problem"], r["N"],
            _mm(r["toppra_cpu_solve_ms_median"], r["toppra_cpu_solve_ms_min"], ".2f") if ok else r["toppra_status"],
            _mm(r["toppra_cpu_total_ms_median"], r["toppra_cpu_total_ms_min"], ".2f") if ok else r["toppra_status"],
            fmt(tc, ".4f"), rec.get("tandem_cpu", {}).get("solves_per_process", "-"),
            fmt(r["ratio_cpu_toppra_solve_over_tandem"], ".1f"), fmt(r["ratio_cpu_toppra_total_over_tandem"], ".1f"),
            fmt(None if tc is None else tc * 1e3 / r["N"], ".3f")))
    L.append("")
    L.append("## Speed goals against toppra")
    L.append("")
    L.extend(goal_lines(rows))
    L.append("")
    L.append("## toppra reproduces the fixtures")
    L.append("")
    L.append("| problem | N | T this run s | T fixture s | rel diff |")
    L.append("|---|---:|---:|---:|---:|")
    for r in results:
        fx = r.get("fixture_duration")
        tp = r["toppra"]
        if fx is not None and tp.get("status") == "ok":
            L.append("| %s | %d | %.12f | %.12f | %.1e |" % (r["problem"], r["N"], tp["duration"], fx, (tp["duration"] - fx) / fx))
    L.append("")
    L.extend(certified_lines(results))
    other = [(r["problem"], r["N"], m, r["tandem"][m]) for r in results for m in r["tandem"] if m != RA]
    unavailable = {(m, o.get("message")) for _, _, m, o in other if o.get("status") == "not available"}
    if other and all(o.get("status") == "not available" for _, _, _, o in other):
        L.append("## Tandem NI and DP")
        L.append("")
        L.append("Not available in this build, at every problem and N (up to %d): %s." % (
            max(n for _, n, _, _ in other), "; ".join("`%s`: \"%s\"" % mu for mu in sorted(unavailable))))
        L.append("")
    elif other:
        L.append("## Tandem NI and DP")
        L.append("")
        L.append("| problem | N | method | status | wall ms median / min | T s | rel diff to RA |")
        L.append("|---|---:|---|---|---:|---:|---:|")
        for prob, n, m, o in other:
            ra = next(r for r in results if r["problem"] == prob and r["N"] == n)["tandem"][RA]
            if o.get("status") == "optimal":
                rel = ratio(o["duration"] - ra["duration"], ra["duration"]) if ra.get("duration") else None
                L.append("| %s | %d | %s | optimal | %.4f / %.4f | %.6f | %s |" % (
                    prob, n, m, o["solve_ms"]["median"], o["solve_ms"]["min"], o["duration"], fmt(rel, ".2e")))
            else:
                msg = (o.get("message") or "").replace("|", "/").replace("\n", " ")[:160]
                L.append("| %s | %d | %s | %s: %s | - | - | - |" % (prob, n, m, o.get("status"), msg))
        L.append("")
    L.append("## copp 0.2.3 (TOPP2-RA) vs Tandem RA on a_panda_va, one process (criterion)")
    L.append("")
    if copp is None:
        L.append("Not run in this run (see the log of `bench/peers/run.sh`).")
    else:
        L.append("Criterion median per iteration, ms, wall clock and thread CPU time. **Tandem** = `solve_ra` (path "
                 "evaluation + rows + solve); **copp** = path evaluation with tandem-path + copy into copp's matrices + "
                 "`Robot` rows + `topp2_ra`; **solve** = the planners alone on prebuilt rows / robot. Durations by the "
                 "same formula; rel diff = (T copp - T Tandem) / T Tandem.")
        L.append("")
        L.append("| N | clock | Tandem ms | copp ms | copp / Tandem | Tandem solve ms | copp solve ms | copp / Tandem (solve) |")
        L.append("|---:|---|---:|---:|---:|---:|---:|---:|")
        for c in copp["results"]:
            for clock, sfx in (("wall", ""), ("cpu", "_cpu")):
                L.append("| %d | %s | %s | %s | %s | %s | %s | %s |" % (
                    c["N"], clock, fmt(c.get("tandem_rows_solve%s_ms_median" % sfx), ".4f"),
                    fmt(c.get("copp_sample_rows_solve%s_ms_median" % sfx), ".4f"),
                    fmt(c.get("ratio%s_copp_over_tandem_total" % sfx), ".2f"),
                    fmt(c.get("tandem_solve%s_ms_median" % sfx), ".4f"), fmt(c.get("copp_solve%s_ms_median" % sfx), ".4f"),
                    fmt(c.get("ratio%s_copp_over_tandem_solve" % sfx), ".2f")))
        L.append("")
        L.append("Agreement (same samples, same rows). *excess* = largest (value - limit) / |limit| over the velocity "
                 "rows and the acceleration rows at both ends of every stage (> 0: exceeded).")
        L.append("")
        L.append("| N | T Tandem s | T copp s | rel diff | (x copp - x Tandem) / max x, min .. max | excess Tandem vel / acc | excess copp vel / acc |")
        L.append("|---:|---:|---:|---:|---:|---:|---:|")
        for c in copp["results"]:
            et, ec = c.get("excess_tandem", {}), c.get("excess_copp", {})
            L.append("| %d | %.12f | %.12f | %.2e | %s .. %s | %s / %s | %s / %s |" % (
                c["N"], c["duration_tandem_s"], c["duration_copp_s"], c["duration_rel_diff_copp_minus_tandem"],
                fmt(c.get("x_copp_minus_tandem_over_max_x_min"), ".2e"),
                fmt(c.get("x_copp_minus_tandem_over_max_x_max"), ".2e"),
                fmt(et.get("velocity"), ".1e"), fmt(et.get("acceleration"), ".1e"),
                fmt(ec.get("velocity"), ".1e"), fmt(ec.get("acceleration"), ".1e")))
    L.append("")
    return "\n".join(L)


# ----------------------------------------------------------------------------------- main


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", ".."))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tandem", default=os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(root, "target")), "release", "tandem"))
    ap.add_argument("--problems", default=os.path.join(root, "bench", "problems"))
    ap.add_argument("--fixtures", default=os.path.join(root, "..", "shared", "fixtures", "topp", "toppra"),
                    help="toppra reference results, to check that this run reproduces them")
    ap.add_argument("--ns", default="100,1000,5000,10000,100000", help="stage counts for both tools")
    ap.add_argument("--toppra-max-n", type=int, default=100000, help="toppra runs only up to this N")
    ap.add_argument("--repeats", default="1000:20,10000:5,100000:3",
                    help="K for N <= key, e.g. '1000:20,10000:5,100000:3'")
    ap.add_argument("--methods", default="ra,ni,dp", help="Tandem methods (ni/dp are skipped when not built)")
    ap.add_argument("--other-methods-max-n", type=int, default=10000, help="ni/dp only up to this N")
    ap.add_argument("--timeout", type=int, default=600, help="per Tandem command, s")
    ap.add_argument("--source", default=None,
                    help="which Tandem sources the binary was built from (recorded); default: this work tree")
    ap.add_argument("--copp-results", default=None, help="copp bench results.json of this run, to include")
    ap.add_argument("--out-json", default=os.path.join(here, "results.json"))
    ap.add_argument("--out-md", default=os.path.join(here, "RESULTS.md"))
    args = ap.parse_args()

    warnings.simplefilter("ignore", DeprecationWarning)
    ns = [int(x) for x in args.ns.split(",")]
    rep_table = parse_repeats(args.repeats)
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    problem_files = sorted(
        os.path.join(args.problems, f) for f in os.listdir(args.problems) if f.endswith(".json"))
    if not os.path.exists(args.tandem):
        sys.exit("tandem binary not found at %s (build it with cargo build --release -p tandem-cli)" % args.tandem)

    dirty = dirty_files(root)
    meta = {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "nproc": sh("nproc"),
        "lscpu_head": sh("lscpu | head"),
        "uname": platform.platform(),
        "loadavg_before": " ".join("%.2f" % x for x in os.getloadavg()),
        "versions": versions(),
        "tandem_binary": args.tandem,
        "tandem_source": args.source or "work tree at %s%s" % (
            sh("git -C %s rev-parse HEAD" % root),
            " (uncommitted changes in: %s)" % ", ".join(dirty) if dirty else ""),
        "repeats": ", ".join("N <= %d: %d" % kv for kv in rep_table),
        "ns": ns,
        "toppra_max_n": args.toppra_max_n,
    }

    results = []
    for pf in problem_files:
        tp = ToppraProblem(pf)
        print("%s: %s" % (tp.name, ", ".join(tp.kinds)), flush=True)
        for n in ns:
            k = repeats_for(n, rep_table)
            rec = {"problem": tp.name, "problem_file": "bench/problems/" + os.path.basename(pf), "N": n, "repeats": k,
                   "constraints": tp.kinds}
            if n <= args.toppra_max_n:
                rec["toppra"] = tp.time(n, k)
            else:
                rec["toppra"] = {"status": "not run", "message": "N > --toppra-max-n"}
            fx = os.path.join(args.fixtures, "%s_%d.json" % (tp.name, n))
            if os.path.exists(fx):
                with open(fx) as f:
                    rec["fixture_duration"] = json.load(f).get("duration")
            rec["tandem"] = {}
            for m in methods:
                if m != RA and n > args.other_methods_max_n:
                    continue
                rec["tandem"][m] = run_tandem(args.tandem, pf, m, n, k, args.timeout)
            ra = rec["tandem"][RA]
            if ra.get("status") == "optimal":
                rec["tandem_cpu"] = run_tandem_cpu(args.tandem, pf, n, ra["solve_ms"]["min"])
            rec["tandem_certified"] = run_tandem(args.tandem, pf, RA, n, k, args.timeout, certify=True)
            results.append(rec)
            t = rec["toppra"]
            d = rec["tandem"][RA]
            print("  N=%-6d toppra %-6s wall solve %s total %s cpu total %s ms | tandem %s wall %s cpu %s ms "
                  "| T %s vs %s%s" % (
                n, t.get("status"), fmt(_get(t, "wall", "solve_ms", "median"), ".2f"),
                fmt(_get(t, "wall", "total_ms", "median"), ".2f"), fmt(_get(t, "cpu", "total_ms", "median"), ".2f"),
                d.get("status"), fmt(_get(d, "solve_ms", "median"), ".4f"),
                fmt(_get(rec, "tandem_cpu", "cpu_ms_per_solve"), ".4f"), fmt(t.get("duration"), ".6f"),
                fmt(d.get("duration"), ".6f"),
                "".join(" | %s: %s" % (m, rec["tandem"][m].get("status")) for m in rec["tandem"] if m != RA)),
                flush=True)
    meta["loadavg_after"] = " ".join("%.2f" % x for x in os.getloadavg())

    copp = None
    if args.copp_results and os.path.exists(args.copp_results):
        with open(args.copp_results) as f:
            copp = json.load(f)

    rows = build_rows(results)
    print()
    print_table(rows)
    print()
    print("\n".join(goal_lines(rows)))
    target = os.environ.get("CARGO_TARGET_DIR")
    meta, results, copp = (portable(x, root, target) for x in (meta, results, copp))
    with open(args.out_json, "w") as f:
        json.dump({"meta": meta, "table": rows, "runs": results, "copp": copp}, f, indent=1)
        f.write("\n")
    with open(args.out_md, "w") as f:
        f.write(markdown(meta, rows, results, copp))
    print("\nwrote %s and %s" % (args.out_json, args.out_md))


if __name__ == "__main__":
    main()
