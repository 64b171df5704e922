#!/usr/bin/env python3
"""Every bundled path-following scenario planned at N = 100, 1000 and 10000 stages with the
defaults (certified planning on): whether `tandem solve` certifies it (the dense check passes at
and between the gridpoints) and at what price. Not part of CI (the robot-and-table searches at
N = 10000 take minutes).

    cargo build --release -p tandem-cli
    python3 bench/certify_scenarios.py [--ns 100,1000,10000] [--tandem target/release/tandem]

Single-arm scenarios take `--gridpoints N`; the stages of a cooperative scenario (`[planner]
stages`) and of a robot-and-table one (`[planner] gridpoints`) are the file's, so they are
planned from a copy with N there (next to the original, so that its relative paths hold). Optimal-control scenarios are checked by simulation
and are left out."""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def kind(text):
    if re.search(r"^\[\[arm\]\]", text, re.M):
        return "coop"
    if re.search(r"^\[table\]", text, re.M):
        return "table"
    if re.search(r"^\[task\]|^\[base\]|^\[\[link\]\]", text, re.M):
        return "ocp"
    if re.search(r"^\[robot\]", text, re.M):
        return "arm"
    return None


def with_stages(text, key, n):
    """`text` with `key = n` in its [planner] section (added when missing)."""
    lines = text.splitlines()
    try:
        start = next(i for i, l in enumerate(lines) if l.strip() == "[planner]")
    except StopIteration:
        return text + "\n[planner]\n%s = %d\n" % (key, n)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    for i in range(start + 1, end):
        if re.match(r"\s*%s\s*=" % key, lines[i]):
            lines[i] = "%s = %d" % (key, n)
            break
    else:
        lines.insert(start + 1, "%s = %d" % (key, n))
    return "\n".join(lines) + "\n"


def solve(tandem, path, extra, timeout):
    out = tempfile.mkdtemp(prefix="tandem-certify-")
    cmd = [tandem, "solve", path, "--json", "--no-plots", "--out", out] + extra
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"status": "timeout"}
    try:
        return json.loads(p.stdout)
    except ValueError:
        return {"status": "error", "message": (p.stderr or p.stdout)[-300:]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ns", default="100,1000,10000")
    ap.add_argument("--tandem", default=os.path.join(ROOT, "target", "release", "tandem"))
    ap.add_argument("--timeout", type=int, default=1800)
    args = ap.parse_args()
    ns = [int(n) for n in args.ns.split(",")]
    scen = os.path.join(ROOT, "scenarios")
    print("| scenario | kind | N | status | certified | rounds | price | violation before | after |")
    print("|---|---|---:|---|---|---:|---:|---:|---:|")
    failed = 0
    for name in sorted(os.listdir(scen)):
        path = os.path.join(scen, name)
        if not name.endswith(".toml") or name.startswith("."):
            continue
        text = open(path).read()
        k = kind(text)
        if k not in ("arm", "table", "coop"):
            continue
        for n in ns:
            if k in ("coop", "table"):
                text_n = with_stages(text, "stages" if k == "coop" else "gridpoints", n)
                tmp = os.path.join(scen, ".certify_%d_%s" % (n, name))
                with open(tmp, "w") as f:
                    f.write(text_n)
                try:
                    d = solve(args.tandem, tmp, [], args.timeout)
                finally:
                    os.remove(tmp)
            else:
                d = solve(args.tandem, path, ["--gridpoints", str(n)], args.timeout)
            c = d.get("certification") or {}
            ok = bool(c.get("certified"))
            failed += not ok
            print("| %s | %s | %d | %s | %s | %s | %s | %s | %s |" % (
                name[:-5], k, n, d.get("status", "-"), "yes" if ok else "**no**", c.get("rounds", "-"),
                "%+.4f%%" % c["price_percent"] if "price_percent" in c else "-",
                "%.2e" % c["uncertified_violation"] if c.get("uncertified_violation") is not None else "-",
                "%.2e" % c["violation"] if "violation" in c else "-"), flush=True)
    print("\n%d runs not certified" % failed)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
