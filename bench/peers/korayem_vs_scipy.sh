#!/usr/bin/env bash
# Tandem against scipy's solve_bvp on Korayem et al.'s optimal-control problem, back to back in
# one run: the Rust benchmark first, then the scipy sweeps (korayem_scipy.py), then the ratios
# scipy / Tandem of the sweep times (wall clock, medians).
#
#   bench/peers/korayem_vs_scipy.sh
#
# Settings (environment):
#   RUST_CMD           the Rust side, run as is (default below)
#   RUST_ID_RIGID      substring of the criterion benchmark id timed against the rigid sweep
#   RUST_ID_FLEXIBLE   the same for the flexible sweep
#   RUST_S_RIGID, RUST_S_FLEXIBLE
#                      Tandem's sweep times (s) when RUST_CMD is not a criterion bench
#   RIGID_WEIGHTS, FLEXIBLE_WEIGHTS
#                      the weights each scipy sweep solves; must be those of the Rust side
#   SCIPY_REPEAT       scipy sweeps timed per model (default 3; median and min)
#   PEERS_PYTHON       python with numpy, scipy, sympy (default: bench/peers/.venv if it has
#                      them, else python3)
set -euo pipefail

# ---- The Rust side: one command. ----
RUST_CMD=${RUST_CMD:-"cargo bench -p tandem-ocp --bench korayem -- --noplot"}

RUST_ID_RIGID=${RUST_ID_RIGID:-rigid}
RUST_ID_FLEXIBLE=${RUST_ID_FLEXIBLE:-flexible}
RIGID_WEIGHTS=${RIGID_WEIGHTS:-0.1,1,10,100}
FLEXIBLE_WEIGHTS=${FLEXIBLE_WEIGHTS:-0.1,1,10,100}
SCIPY_REPEAT=${SCIPY_REPEAT:-3}

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root"
if [[ -z "${PEERS_PYTHON:-}" ]]; then
    PEERS_PYTHON=python3
    venv=${PEERS_VENV:-$here/.venv}/bin/python
    if [[ -x "$venv" ]] && "$venv" -c "import numpy, scipy, sympy" 2>/dev/null; then
        PEERS_PYTHON=$venv
    fi
fi
target=${CARGO_TARGET_DIR:-$root/target}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
touch "$work/stamp"

echo "== machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
echo "== commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- crates || echo ' (crates edited)')"
echo "== Rust: $RUST_CMD"
rust_ok=1
bash -c "$RUST_CMD" || rust_ok=0

# Single-threaded numpy: the comparison is one core against one core's worth of Python.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
for model in rigid flexible; do
    weights=$RIGID_WEIGHTS
    [[ $model == flexible ]] && weights=$FLEXIBLE_WEIGHTS
    echo "== scipy ($PEERS_PYTHON): $model, w = $weights, $SCIPY_REPEAT sweeps"
    "$PEERS_PYTHON" "$here/korayem_scipy.py" "--$model" --weights "$weights" \
        --repeat "$SCIPY_REPEAT" --json >"$work/$model.json"
done
echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg)"

RUST_OK=$rust_ok WORK=$work TARGET=$target RUST_ID_RIGID=$RUST_ID_RIGID \
    RUST_ID_FLEXIBLE=$RUST_ID_FLEXIBLE "$PEERS_PYTHON" - <<'EOF'
import json, os
from pathlib import Path

work, target = Path(os.environ["WORK"]), Path(os.environ["TARGET"])
stamp = (work / "stamp").stat().st_mtime
# Criterion's results of this run: <target>/criterion/<id>/new/{benchmark,estimates}.json.
rust = {}
for est in (target / "criterion").glob("**/new/estimates.json"):
    if est.stat().st_mtime < stamp:
        continue
    bench = json.loads((est.parent / "benchmark.json").read_text())
    rust[bench["full_id"]] = json.loads(est.read_text())["median"]["point_estimate"] * 1e-9
if rust:
    print("Tandem (criterion medians of this run):")
    for k, v in sorted(rust.items()):
        print(f"  {k}: {v * 1e3:.3f} ms")
elif os.environ["RUST_OK"] == "1":
    print("Tandem: no criterion results written by this run")
else:
    print("Tandem: the Rust command failed")
print("scipy solve_bvp (wall clock per sweep; CPU time of the process):")
for model in ("rigid", "flexible"):
    s = json.loads((work / f"{model}.json").read_text())
    cases = ", ".join(
        f"w={c['weight']:g}: cost {c['cost']:.4f} peak {c['peak_joint_speed']:.4f} "
        f"{c['nodes']} nodes{'' if c['converged'] else ' NOT CONVERGED'}"
        for c in s["cases"]
    )
    print(
        f"  {model}: median {s['sweep_s_median']:.3f} s, min {s['sweep_s_min']:.3f} s, "
        f"CPU median {s['sweep_cpu_s_median']:.3f} s (model derivation {s['derivation_s']:.1f} s, "
        f"not timed)\n    {cases}"
    )
    key = os.environ[f"RUST_ID_{model.upper()}"]
    given = os.environ.get(f"RUST_S_{model.upper()}")
    matches = [k for k in rust if key in k]
    if given:
        t_rust, label = float(given), f"RUST_S_{model.upper()}"
    elif len(matches) == 1:
        t_rust, label = rust[matches[0]], matches[0]
    else:
        print(f"    ratio: no single Tandem benchmark id contains '{key}' ({len(matches)} do);"
              f" set RUST_ID_{model.upper()} or RUST_S_{model.upper()}")
        continue
    print(f"    ratio scipy / Tandem ({label}, {t_rust * 1e3:.3f} ms): "
          f"{s['sweep_s_median'] / t_rust:.1f}x")
EOF
