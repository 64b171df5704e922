#!/usr/bin/env bash
# Measures `tandem batch` on 100 scenarios with one thread and with all cores.
# The scenarios are variants of the bundled single-arm ones (limit scales and numbers of
# stages vary), written to a temporary folder; results and plots are written too.
# Usage: bash crates/tandem-cli/benches/batch_speedup.sh   (from the checkout)
set -euo pipefail
cd "$(dirname "$0")/../../.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-target}"
cargo build --release -q -p tandem-cli
bin="$CARGO_TARGET_DIR/release/tandem"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
robots="$(pwd)/robots"
k=0
for round in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do
  for s in panda_quickstart ur5_torque panda_torque_speed panda_cartesian_line planner_comparison; do
    n=$((200 + 40 * round))
    sed -e "s#\.\./robots#$robots#" \
        -e "s/^gridpoints = .*/gridpoints = $n/" \
        "scenarios/$s.toml" > "$dir/case_$(printf %03d $k)_$s.toml"
    k=$((k + 1))
  done
done
echo "scenarios: $k in $dir; cores: $(nproc); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
run() {
  /usr/bin/time -f "%e %U %S" "$@" 2>&1 >/dev/null | tail -1
}
read -r w1 u1 s1 < <(run env RAYON_NUM_THREADS=1 "$bin" batch "$dir" --out "$dir/out1" --quiet)
read -r wn un sn < <(run "$bin" batch "$dir" --out "$dir/outn" --quiet)
echo "one thread: $w1 s wall ($u1 s user + $s1 s system)"
echo "all cores:  $wn s wall ($un s user + $sn s system)"
echo "speed-up (wall): $(python3 -c "print(f'{$w1 / $wn:.2f}')"); load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "(the speed-up is only meaningful on an otherwise idle machine: compare the load averages)"
