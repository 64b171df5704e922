#!/usr/bin/env bash
# Side-by-side speed comparison of Tandem with toppra 0.6.10 (Python) and copp 0.2.3 (Rust).
# Not part of CI. See bench/peers/README.md for what is measured.
#
#   bench/peers/run.sh          # everything: writes results.json, RESULTS.md, copp/results.json
#   bench/peers/run.sh soak --cases 1000 --seed S
#                               # the random soak against toppra instead (bench/peers/soak.py and its
#                               # arguments): writes soak_results.json and SOAK.md
#
# Environment:
#   PEERS_VENV        virtual environment (default bench/peers/.venv, gitignored)
#   CARGO_TARGET_DIR  where Tandem and the copp bench are built (default <repository>/target/peers)
#   PEERS_SOURCE      which Tandem sources to build and time:
#                       head (default): a `git archive` of the committed HEAD, unpacked into
#                                       $CARGO_TARGET_DIR/peers-src (numbers belong to a commit,
#                                       and half-edited files of a shared work tree cannot break
#                                       the build);
#                       tree:           this work tree as it is.
#   PEERS_NS          stage counts (default 100,1000,5000,10000,100000)
#   PEERS_REPEATS     repeats per N (default 1000:20,10000:5,100000:3 = K for N <= key)
#   PEERS_SKIP_COPP   set to 1 to skip the copp comparison
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${PEERS_VENV:-$here/.venv}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target/peers}"
python="${PYTHON:-python3}"

echo "== Python environment: $venv"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
# numpy and scipy (toppra) and the cmeel C++ libraries (pin) come in as their dependencies.
"$venv/bin/python" -m pip install --quiet "toppra==0.6.10" "pin==4.1.0"
"$venv/bin/python" -c "import toppra.solverwrapper.cy_seidel_solverwrapper, pinocchio; print('toppra (compiled seidel wrapper) and pinocchio', pinocchio.__version__, 'import fine')"

case "${PEERS_SOURCE:-head}" in
    head)
        commit="$(git -C "$root" rev-parse HEAD)"
        src="$CARGO_TARGET_DIR/peers-src"
        echo "== Tandem sources: git archive of HEAD $commit -> $src"
        rm -rf "$src"
        mkdir -p "$src"
        git -C "$root" archive "$commit" | tar -x -C "$src"
        source_desc="git archive of HEAD $commit"
        ;;
    tree)
        src="$root"
        source_desc="work tree at $(git -C "$root" rev-parse HEAD 2>/dev/null || echo '?') (uncommitted changes included)"
        ;;
    *)
        echo "PEERS_SOURCE must be head or tree" >&2
        exit 2
        ;;
esac

echo "== Building Tandem (release) into $CARGO_TARGET_DIR"
(cd "$src" && cargo build --release -p tandem-cli)
tandem="$CARGO_TARGET_DIR/release/tandem"

if [ "${1:-}" = "soak" ]; then
    shift
    echo "== Building the random URDF writer (tandem-model example random_urdf)"
    (cd "$src" && cargo build --release -p tandem-model --example random_urdf)
    echo "== Random soak: toppra vs Tandem RA"
    exec "$venv/bin/python" "$here/soak.py" --tandem "$tandem" \
        --random-urdf "$CARGO_TARGET_DIR/release/examples/random_urdf" --source "$source_desc" "$@"
fi

copp_results=""
if [ "${PEERS_SKIP_COPP:-0}" != "1" ]; then
    echo "== copp 0.2.3 vs Tandem ($src/bench/peers/copp)"
    if PEERS_COPP_RESULTS="$here/copp/results.json" "$src/bench/peers/copp/run.sh"; then
        # The bench records its paths as absolute ones; make them portable.
        "$venv/bin/python" "$here/peers_common.py" portable "$here/copp/results.json"
        copp_results="$here/copp/results.json"
    else
        echo "copp comparison FAILED; continuing without it" >&2
    fi
fi

echo "== toppra vs Tandem"
"$venv/bin/python" "$here/toppra_time.py" \
    --tandem "$tandem" \
    --source "$source_desc" \
    --problems "$src/bench/problems" \
    --ns "${PEERS_NS:-100,1000,5000,10000,100000}" \
    --repeats "${PEERS_REPEATS:-1000:20,10000:5,100000:3}" \
    ${copp_results:+--copp-results "$copp_results"} \
    --out-json "$here/results.json" \
    --out-md "$here/RESULTS.md"
