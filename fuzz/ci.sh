#!/usr/bin/env bash
# The short seeded fuzz run of CI (issue 6; see docs/stability.md): the kept
# regression inputs, then each cargo-fuzz target for FUZZ_RUNS inputs from
# seed 1 (at most FUZZ_SECONDS each), starting from the stability scenes
# (not those of open bugs), the language fixtures and the golden HP-GL files
# as seeds. cargo-fuzz
# needs nightly compiler flags; on the stable toolchain RUSTC_BOOTSTRAP=1
# lets it build. Installing cargo-fuzz (when missing) and building the
# targets get FUZZ_BUILD_SECONDS together; past that, or if either fails,
# the step says so and passes: the stable smoke test
# (tests/stability/fuzz_smoke.rs, part of `cargo test`) has already run the
# same target bodies. A crash found here fails the step.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${FUZZ_RUNS:-20000}"
seconds="${FUZZ_SECONDS:-45}"
target_dir="${FUZZ_TARGET_DIR:-target/fuzz}"
deadline=$(( $(date +%s) + ${FUZZ_BUILD_SECONDS:-360} ))
left() { echo $(( deadline - $(date +%s) > 1 ? deadline - $(date +%s) : 1 )); }
skip() {
    echo "fuzz: $1; skipped (the stable fuzz smoke test ran the same bodies in cargo test)"
    exit 0
}

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "cargo-fuzz not found: installing it"
    timeout "$(left)" cargo install cargo-fuzz --locked --quiet || skip "cargo-fuzz could not be installed in time"
fi
export RUSTC_BOOTSTRAP=1
start=$(date +%s)
timeout "$(left)" cargo fuzz build -s none --target-dir "$target_dir" >/dev/null 2>&1 \
    || skip "the fuzz targets did not build in time"
echo "fuzz: targets built in $(( $(date +%s) - start )) s"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fuzz() {
    cargo fuzz run -s none --target-dir "$target_dir" "$@"
}
for t in scene_parser hpgl_reader random_scene; do
    mkdir -p "$work/$t"
    # Seeds: copied files, not folders (libFuzzer reads folders recursively).
    case "$t" in
        scene_parser) cp tests/stability/*.scene fixtures/lang/*.scene "$work/$t/" ;;
        hpgl_reader) cp fixtures/golden/plot/*.hpgl "$work/$t/" 2>/dev/null || true ;;
    esac
    for f in fuzz/regressions/"$t"/*; do
        [ -f "$f" ] && [ "$(basename "$f")" != README.md ] || continue
        fuzz "$t" "$f" >"$work/$t.regression.log" 2>&1 \
            || { tail -n 30 "$work/$t.regression.log"; echo "fuzz: regression input $f fails again"; exit 1; }
    done
    start=$(date +%s)
    if ! fuzz "$t" "$work/$t" -- -runs="$runs" -max_total_time="$seconds" -seed=1 \
        -max_len=4096 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$work/" >"$work/$t.log" 2>&1; then
        grep -v '^ *[0-9]*: \|^ *at ' "$work/$t.log" | tail -n 60
        mkdir -p fuzz/artifacts/"$t"
        cp "$work"/crash-* "$work"/timeout-* "$work"/oom-* fuzz/artifacts/"$t"/ 2>/dev/null || true
        echo "fuzz: $t found a crash (above), input kept in fuzz/artifacts/$t/: reduce it with cargo fuzz tmin, keep it in fuzz/regressions/$t/"
        exit 1
    fi
    done_runs=$(grep -oE '^Done [0-9]+ runs' "$work/$t.log" | grep -oE '[0-9]+' || true)
    echo "fuzz: $t: ${done_runs:-?} runs in $(( $(date +%s) - start )) s, $(grep -o 'cov: [0-9]*' "$work/$t.log" | tail -n 1)"
done
