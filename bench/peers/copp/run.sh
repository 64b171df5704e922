#!/usr/bin/env bash
# Tandem RA vs copp 0.2.3 topp2_ra on bench/problems/a_panda_va.json (criterion, one process).
# Writes $PEERS_COPP_RESULTS (default bench/peers/copp/results.json). Not part of CI.
#   PEERS_COPP_N=100,1000,10000   stage counts
#   CARGO_TARGET_DIR              default <repository>/target/peers
#   extra arguments go to criterion (e.g. --quick)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target/peers}"
export CRITERION_HOME="${CRITERION_HOME:-$CARGO_TARGET_DIR/criterion-peers-copp}"
cd "$here"
cargo bench --bench copp_vs_tandem -- "$@"
