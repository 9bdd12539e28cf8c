#!/usr/bin/env bash
# The short seeded fuzz run of CI (issue 6; see docs/stability.md): each
# cargo-fuzz target for FUZZ_RUNS inputs from seed 1, starting from the
# stability scenes, the language fixtures and the golden HP-GL files as
# seeds, plus the kept regression inputs. cargo-fuzz needs nightly compiler
# flags; on the stable toolchain RUSTC_BOOTSTRAP=1 lets it build. If
# cargo-fuzz cannot be installed or the fuzz build fails, the step says so
# and passes: the stable smoke test (tests/stability/fuzz_smoke.rs, part of
# `cargo test`) has already run the same target bodies. A crash found here
# fails the step.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${FUZZ_RUNS:-20000}"
target_dir="${FUZZ_TARGET_DIR:-target/fuzz}"

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "cargo-fuzz not found: installing it (at most ${FUZZ_INSTALL_TIMEOUT:-480} s)"
    if ! timeout "${FUZZ_INSTALL_TIMEOUT:-480}" cargo install cargo-fuzz --locked --quiet; then
        echo "fuzz: cargo-fuzz could not be installed in time; skipped (the stable fuzz smoke test ran in cargo test)"
        exit 0
    fi
fi
export RUSTC_BOOTSTRAP=1
if ! cargo fuzz build -s none --target-dir "$target_dir" 2>&1 | tail -n 3; then
    echo "fuzz: the fuzz targets do not build here; skipped (the stable fuzz smoke test ran in cargo test)"
    exit 0
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
seeds() {
    case "$1" in
        scene_parser) echo tests/stability fixtures/lang ;;
        hpgl_reader) echo fixtures/golden/plot ;;
        random_scene) echo ;;
    esac
}
for t in scene_parser hpgl_reader random_scene; do
    mkdir -p "$work/$t"
    # Regression inputs first: each must pass again.
    for f in fuzz/regressions/"$t"/*; do
        [ -f "$f" ] && [ "$(basename "$f")" != README.md ] || continue
        cargo fuzz run -s none --target-dir "$target_dir" "$t" "$f" -- -runs=1 >/dev/null 2>&1 \
            || { echo "fuzz: regression input $f fails again"; exit 1; }
    done
    start=$(date +%s)
    # shellcheck disable=SC2046
    if ! cargo fuzz run -s none --target-dir "$target_dir" "$t" "$work/$t" $(seeds "$t") -- \
        -runs="$runs" -seed=1 -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$work/" >"$work/$t.log" 2>&1; then
        tail -n 40 "$work/$t.log"
        echo "fuzz: $t found a crash (above); keep the input in fuzz/regressions/$t/"
        exit 1
    fi
    echo "fuzz: $t: $runs runs in $(( $(date +%s) - start )) s; $(grep -o 'cov: [0-9]*' "$work/$t.log" | tail -n 1)"
done
