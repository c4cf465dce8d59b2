#!/usr/bin/env bash
# Coverage-guided fuzzing of pathcuts' parsers and loaders (cargo-fuzz, libFuzzer).
#
#   fuzz/run.sh [SECONDS_PER_TARGET] [TARGET ...]
#
# Seeds the corpora (fuzz/seed-corpora.sh), builds every target, then runs
# each TARGET (default: all of scene_toml mitsuba_xml obj ply solve_json) for
# SECONDS_PER_TARGET seconds (default 60), one at a time in one process, and
# prints per target the executions run, the time, the executions per second
# and whether it crashed (the crashing input is then in fuzz/artifacts/TARGET/;
# reproduce it with `cargo fuzz run TARGET fuzz/artifacts/TARGET/crash-...`
# under the same environment). Logs: fuzz/artifacts/TARGET/run.log.
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`). libFuzzer needs nightly
# compiler flags: on the stable toolchain this script sets RUSTC_BOOTSTRAP=1.
# RUSTFLAGS gets `-C target-cpu=x86-64-v3` (as in .cargo/config.toml, which
# cargo-fuzz's own RUSTFLAGS would otherwise override; inari needs AVX/FMA):
# cargo-fuzz appends the RUSTFLAGS it finds to its own.
# SANITIZER=address|none (default none: the parsers are safe Rust, and
# without AddressSanitizer libFuzzer runs about twice as many inputs).
# Debug assertions and overflow checks are on (cargo-fuzz's default).
# FUZZ_ARGS: extra libFuzzer flags (e.g. FUZZ_ARGS="-max_len=65536").
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
secs=${1:-60}
shift || true
targets=("$@")
if (( ${#targets[@]} == 0 )); then
    targets=(scene_toml mitsuba_xml obj ply solve_json)
fi
sanitizer=${SANITIZER:-none}
export RUSTC_BOOTSTRAP=1
export RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=x86-64-v3"

"$here/seed-corpora.sh"
cd "$here"
cargo fuzz build -s "$sanitizer"

summary=()
status=0
for t in "${targets[@]}"; do
    mkdir -p "artifacts/$t"
    log=artifacts/$t/run.log
    echo "run.sh: fuzzing $t for ${secs}s (log: fuzz/$log)"
    set +e
    # shellcheck disable=SC2086
    cargo fuzz run -s "$sanitizer" "$t" -- -max_total_time="$secs" \
        -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 ${FUZZ_ARGS:-} > "$log" 2>&1
    rc=$?
    set -e
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    if [[ -z $execs ]]; then
        execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
    fi
    took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
    [[ -z $took ]] && took=$secs
    rate=$(( ${execs:-0} / (took > 0 ? took : 1) ))
    if (( rc == 0 )); then
        result="no crash"
    else
        status=1
        artifact=$(grep -oE 'artifacts/[^ ]*(crash|oom|timeout|leak)-[0-9a-f]+' "$log" | tail -1)
        result="CRASH (exit $rc) ${artifact:-see fuzz/$log}"
    fi
    line=$(printf '%-12s %12s execs %6ss %8s/s  %s' "$t" "${execs:-?}" "$took" "$rate" "$result")
    echo "$line"
    summary+=("$line")
done

echo
echo "run.sh: summary (${secs}s per target, sanitizer $sanitizer)"
printf '%s\n' "${summary[@]}"
exit $status
