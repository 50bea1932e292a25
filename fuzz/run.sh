#!/usr/bin/env bash
# Runs built fuzz targets one after another, one libFuzzer process at a time, niced, and
# logs CPU seconds (user + system), executions and the crash, if any, of each. Rayon gets
# one thread (venation grows in parallel otherwise).
#
#   cargo +nightly fuzz build -a          (from the repository root; -a: overflow checks)
#   fuzz/run.sh SECONDS TARGET...         (SECONDS of wall-clock time each)
#   fuzz/run.sh --cpu SECONDS TARGET...   (until each has used SECONDS of CPU time: on a
#                                          shared machine a niced fuzzer gets less than
#                                          its wall-clock time)
#
# New inputs go to fuzz/corpus/TARGET (ignored by git), the seeds are read from
# fuzz/seeds/TARGET (hand-written ones) and the bundled examples' files of the target's
# type, copied into the corpus first; a crash lands in fuzz/artifacts/TARGET, logs in
# fuzz/logs/.
set -u
cpu=""
if [ "${1:-}" = --cpu ]; then
    cpu=1
    shift
fi
secs=$1
shift
cd "$(dirname "$0")/.."
bin="${CARGO_TARGET_DIR:-fuzz/target}/x86_64-unknown-linux-gnu/release"
mkdir -p fuzz/logs
# The examples' file type each target reads (none: its seeds are all hand-written).
example_type() {
    case $1 in
        read_contour) echo con ;;
        read_function | read_venation) echo func ;;
        read_hair_axis) echo hair ;;
        read_materials) echo mat ;;
        read_surface) echo s ;;
        read_view) echo v ;;
    esac
}
for t in "$@"; do
    mkdir -p "fuzz/corpus/$t" "fuzz/artifacts/$t"
    seeds=""
    [ -d "fuzz/seeds/$t" ] && seeds="fuzz/seeds/$t"
    ext=$(example_type "$t")
    if [ -n "$ext" ]; then
        find examples -name "*.$ext" | while read -r f; do
            rel=${f#examples/}
            cp "$f" "fuzz/corpus/$t/${rel//\//-}"
        done
    fi
    log="fuzz/logs/$t.log"
    # Under --cpu, no wall-clock limit: the loop below interrupts the fuzzer (SIGINT, so
    # that libFuzzer prints its final statistics) once it has used its CPU seconds.
    wall=$secs
    [ -n "$cpu" ] && wall=0
    /usr/bin/time -f "CPU_SECONDS %U %S WALL %e" -o "$log.time" \
        env RAYON_NUM_THREADS=1 nice -n 10 "$bin/$t" "fuzz/corpus/$t" $seeds \
        -max_total_time="$wall" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
        -malloc_limit_mb=2048 -max_len=8192 -artifact_prefix="fuzz/artifacts/$t/" \
        > "$log" 2>&1 &
    timer=$!
    if [ -n "$cpu" ]; then
        ticks=$(getconf CLK_TCK)
        while kill -0 "$timer" 2>/dev/null; do
            sleep 5
            fuzzer=$(pgrep -P "$timer" | head -1)
            [ -z "$fuzzer" ] && continue
            # utime + stime of the fuzzer, in clock ticks (fields 14 and 15).
            used=$(awk '{print $14 + $15}' "/proc/$fuzzer/stat" 2>/dev/null || echo 0)
            if [ "$used" -ge $((secs * ticks)) ]; then
                kill -INT "$fuzzer" 2>/dev/null
                break
            fi
        done
    fi
    wait "$timer"
    echo "== $t $(date +%H:%M:%S): $(tail -1 "$log.time") $(grep -E 'stat::number_of_executed_units' "$log")"
    grep -E "panicked at|ERROR: libFuzzer|SUMMARY" -A1 "$log" | head -4
done
