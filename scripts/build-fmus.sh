#!/usr/bin/env bash
# Builds the FMU libraries in release and packages dist/HydraulicServo.fmu,
# dist/JointSpaceController.fmu, dist/StewartPlatform.fmu and dist/StewartController.fmu,
# then the SSP 1.0 archives of the Fig. 8 loop and the Stewart showcase with these FMUs:
# dist/Fig8.ssp and dist/StewartShowcase.ssp (`cosim export-ssp` of scenarios/fig8.toml and
# scenarios/stewart_showcase.toml; byte-identical for the same FMUs and scenarios).
#
# usage: scripts/build-fmus.sh [--all-platforms] [--native] [--strict] [--out DIR]
#
#   (default)        binaries/linux64 only, linked by zig against glibc 2.17 (cargo-zigbuild
#                    and ziglang, pinned PyPI packages that scripts/venv.sh installs into
#                    .venv). When they cannot be installed it says so and falls back to the
#                    native build.
#   --all-platforms  also binaries/win64 (x86_64 Windows) and binaries/aarch64-linux (64-bit
#                    ARM Linux, glibc 2.17), with the Debian cross toolchains that
#                    scripts/install-cross.sh installs (apt-get, root). Without them it says
#                    so and the FMUs hold linux64 only.
#   --native         linux64 with rustup's toolchain and the system linker (this machine's
#                    glibc), into target/release, as before the glibc baseline.
#   --strict         a missing toolchain is an error instead of a fallback (CI).
#   --out DIR        where the .fmu files go (default dist).
#
# Writes target/fmu-platforms/<name of DIR>.txt, one line per platform in the archives with
# the route that built it (the tests read it), and <name of DIR>.recipe, the packager's
# NAME=DIR inputs (a plain `package-fmus` repeats dist/ from dist.recipe). The archives are
# byte-identical for the same sources and toolchains.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$PWD"
PLATFORM_SCRIPT=scripts/build-fmus.sh
# shellcheck source=scripts/platforms.sh
source scripts/platforms.sh

all=0 native=0 strict=0 out=dist
while [ $# -gt 0 ]; do
    case "$1" in
        --all-platforms) all=1 ;;
        --native) native=1 ;;
        --strict) strict=1 ;;
        --out) out="${2:?--out needs a folder}"; shift ;;
        -h|--help) sed -n '2,/^set -e/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "scripts/build-fmus.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
    shift
done

# This machine's glibc version (getconf; no pipe that SIGPIPE could fail under pipefail).
host_glibc() { getconf GNU_LIBC_VERSION 2>/dev/null | sed 's/^glibc //' || echo unknown; }

fallback() {
    if [ "$strict" = 1 ]; then
        platform_say "ERROR (--strict): $*"
        exit 1
    fi
    platform_say "WARNING: $*"
}

# The shipped SSP archives: the system of each scenario with the FMUs just written to $out.
write_ssps() {
    for pair in fig8.toml:Fig8 stewart_showcase.toml:StewartShowcase; do
        cargo run --quiet --release -p cosim -- export-ssp "scenarios/${pair%%:*}" \
            --out "$out/${pair##*:}.ssp" --fmu-dir "$out"
    done
}

platforms=()   # --platform NAME=DIR arguments of the packager
manifest=()

# On a Mac: the Mac's own binaries (binaries/darwin64 on Intel, binaries/aarch64-darwin on
# Apple silicon), built natively by rustup's toolchain; linux64 and win64 come from a Linux
# build (see README, "Platforms").
if [ "$(uname -s)" = Darwin ]; then
    case "$(uname -m)" in arm64|aarch64) host=aarch64-darwin ;; *) host=darwin64 ;; esac
    for crate in "${FMU_CRATES[@]}"; do
        cargo rustc --quiet --release -p "$crate" --crate-type cdylib --features export
    done
    cargo run --quiet --release -p servo-fmus --bin package-fmus -- --out "$out" --platform "$host=$repo/target/release"
    mkdir -p target/fmu-platforms
    echo "$host native macOS" > "target/fmu-platforms/$(basename "$out").txt"
    echo "$host=$repo/target/release" > "target/fmu-platforms/$(basename "$out").recipe"
    echo "scripts/build-fmus.sh: binaries: $host (built on this Mac; the other platforms need a Linux build machine)"
    write_ssps
    exit 0
fi

# linux64
route=native
if [ "$native" = 0 ]; then
    if zig_ready; then
        route=zig
    else
        fallback "zig/cargo-zigbuild unavailable: building linux64 natively; the libraries then need this machine's glibc ($(host_glibc)), not 2.17"
    fi
fi
for crate in "${FMU_CRATES[@]}"; do
    if [ "$route" = zig ]; then
        platform_cargo linux64 rustc --quiet -p "$crate" --crate-type cdylib --features export
    else
        cargo rustc --quiet --release -p "$crate" --crate-type cdylib --features export
    fi
done
if [ "$route" = zig ]; then
    platforms+=(--platform "linux64=$(platform_out_dir linux64)")
    manifest+=("linux64 zig glibc-$GLIBC_BASELINE")
else
    platforms+=(--platform "linux64=$repo/target/release")
    manifest+=("linux64 native glibc-$(host_glibc)")
fi

# win64 and aarch64-linux
if [ "$all" = 1 ]; then
    if ! cross_ready; then
        fallback "the cross toolchains are not installed (scripts/install-cross.sh): the FMUs hold linux64 only"
    elif [ "$route" != zig ] && ! zig_ready; then
        fallback "aarch64-linux needs zig: the FMUs hold linux64 and win64 only"
        cross=(win64)
    else
        cross=(win64 aarch64-linux)
    fi
    for platform in "${cross[@]+"${cross[@]}"}"; do
        for crate in "${FMU_CRATES[@]}"; do
            platform_cargo "$platform" rustc --quiet -p "$crate" --crate-type cdylib --features export
        done
        platforms+=(--platform "$platform=$(platform_out_dir "$platform")")
        case "$platform" in
            win64) manifest+=("win64 mingw-w64 x86_64-pc-windows-gnu") ;;
            aarch64-linux) manifest+=("aarch64-linux zig glibc-$GLIBC_BASELINE") ;;
        esac
    done
fi

cargo run --quiet --release -p servo-fmus --bin package-fmus -- --out "$out" "${platforms[@]}"
name="$(basename "$out")"
mkdir -p target/fmu-platforms
printf '%s\n' "${manifest[@]}" > "target/fmu-platforms/$name.txt"
# The packager's inputs, NAME=DIR a line: a plain `package-fmus` repeats dist/ from them.
printf '%s\n' "${platforms[@]}" | grep -v '^--platform$' > "target/fmu-platforms/$name.recipe"
if [ "${#manifest[@]}" -eq 1 ] && [ "$all" = 0 ]; then
    echo "scripts/build-fmus.sh: binaries: ${manifest[0]} (scripts/build-fmus.sh --all-platforms adds win64 and aarch64-linux)"
else
    echo "scripts/build-fmus.sh: binaries: $(IFS=,; echo "${manifest[*]}" | sed 's/,/, /g')"
fi
write_ssps
