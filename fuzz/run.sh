#!/usr/bin/env bash
# Runs each fuzz target for a bounded time and prints corpus size, executions and crashes.
#
#   fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s; obj scene triangles gltf)
#
# The working corpus lives in fuzz/corpus/<target> (not committed), seeded from the committed
# fuzz/seeds/<target>; crash inputs land in fuzz/artifacts/<target>. Builds go to
# $CARGO_TARGET_DIR (default target/fuzz-build beside the checkout) so they do not fight the
# main build.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(obj scene triangles gltf)
tdir=${CARGO_TARGET_DIR:-$(cd .. && pwd)/target/fuzz-build}/fuzz
cargo +nightly fuzz build --target-dir "$tdir" >/dev/null
printf '%-10s %6s %12s %8s %8s %s\n' target secs executions corpus crashes 'exec/s'
status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t"
    log=$(mktemp)
    before=$(find "artifacts/$t" -type f | wc -l)
    # -rss_limit_mb: the scene budget is 4 GiB plus the framebuffer; inputs are kept small.
    cargo +nightly fuzz run --target-dir "$tdir" "$t" "corpus/$t" "seeds/$t" -- \
        -max_total_time="$secs" -timeout=10 -rss_limit_mb=3072 -max_len=4096 \
        -print_final_stats=1 >"$log" 2>&1 || status=1
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    corpus=$(find "corpus/$t" -type f | wc -l)
    after=$(find "artifacts/$t" -type f | wc -l)
    printf '%-10s %6s %12s %8s %8s %s\n' "$t" "$secs" "$execs" "$corpus" "$((after - before))" "$rate"
    if [ "$after" -gt "$before" ]; then
        grep -m1 -E 'panicked|ERROR: libFuzzer|SUMMARY' "$log" || true
        find "artifacts/$t" -type f -newer "$log" | sed 's/^/  crash input: fuzz\//'
    fi
    rm -f "$log"
done
exit $status
