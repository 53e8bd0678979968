# shellcheck shell=bash
# The build routes of the FMU platforms, sourced by scripts/build-fmus.sh and
# scripts/build-masters.sh (not run on its own). Each platform builds into its own cached
# CARGO_TARGET_DIR under target/ (target/release stays the native build's):
#
#   linux64        x86_64 Linux, glibc 2.17 baseline: cargo-zigbuild and zig from the pinned
#                  PyPI packages cargo-zigbuild and ziglang (python/requirements.txt, in .venv),
#                  rustup's toolchain;
#                  target/cross-linux64. Fallback: rustup's toolchain and the system linker,
#                  against this machine's glibc, in target/release.
#   win64          x86_64 Windows: Debian's rustc-web/cargo-web 1.96 with rust-web-src
#                  (-Zbuild-std, RUSTC_BOOTSTRAP=1) and MinGW-w64's gcc as linker;
#                  target/cross-debian.
#   aarch64-linux  64-bit ARM Linux, glibc 2.17 baseline: the same Debian compiler and
#                  -Zbuild-std, linked by cargo-zigbuild; target/cross-debian.
#
# The Debian toolchains come from scripts/install-cross.sh.

: "${repo:?set repo before sourcing scripts/platforms.sh}"

FMU_CRATES=(hydraulic-servo joint-space-controller stewart-platform stewart-controller)
CARGO_ZIGBUILD_VERSION=0.24.1
GLIBC_BASELINE=2.17
CARGO_ZIGBUILD="$repo/.venv/bin/cargo-zigbuild"
# Debian's rustc-web and cargo-web install /usr/bin/rustc and /usr/bin/cargo, which rustup's
# proxies (~/.cargo/bin) shadow on PATH: they are called by their full paths.
DEBIAN_RUSTC=/usr/bin/rustc
DEBIAN_CARGO=/usr/bin/cargo
BUILD_STD=(-Zbuild-std=std,panic_unwind)

platform_say() { echo "${PLATFORM_SCRIPT:-scripts/platforms.sh}: $*" >&2; }

# The Rust target triple of a platform folder name (cargo-zigbuild's glibc suffix included).
platform_triple() {
    case "$1" in
        linux64) echo "x86_64-unknown-linux-gnu" ;;
        win64) echo "x86_64-pc-windows-gnu" ;;
        aarch64-linux) echo "aarch64-unknown-linux-gnu" ;;
        *) platform_say "unknown platform $1"; return 1 ;;
    esac
}

# win64 and aarch64-linux share one folder: the same Debian compiler, so the host side (build
# scripts, and the packager's build-dependencies for the cross-built tests) is built once.
platform_target_dir() {
    case "$1" in
        linux64) echo "$repo/target/cross-linux64" ;;
        *) echo "$repo/target/cross-debian" ;;
    esac
}

# The folder that holds a platform's release artefacts after platform_cargo.
platform_out_dir() {
    echo "$(platform_target_dir "$1")/$(platform_triple "$1")/release"
}

# Zig and cargo-zigbuild: checks them, setting up .venv (scripts/venv.sh, which installs both
# from python/requirements.txt) first. Returns 1 with the reason on stderr.
zig_ready() {
    if [ "${SERVO_FMUS_NO_ZIG:-}" = 1 ]; then
        platform_say "SERVO_FMUS_NO_ZIG=1: not using zig"
        return 1
    fi
    if ! bash "$repo/scripts/venv.sh" >&2; then
        platform_say "the Python environment (with the pinned ziglang and cargo-zigbuild) could not be set up"
        return 1
    fi
    if ! "$repo/.venv/bin/python" -m ziglang version >/dev/null 2>&1; then
        platform_say "zig does not run from .venv (python -m ziglang version failed)"
        return 1
    fi
    local version
    version="$("$CARGO_ZIGBUILD" --version 2>/dev/null || true)"
    if [ "$version" != "cargo-zigbuild $CARGO_ZIGBUILD_VERSION" ]; then
        platform_say "$CARGO_ZIGBUILD is '${version:-missing}', not cargo-zigbuild $CARGO_ZIGBUILD_VERSION (python/requirements.txt pins it)"
        return 1
    fi
}

# The Debian cross toolchains (scripts/install-cross.sh) and a Debian rustc whose standard
# library sources are there.
cross_ready() {
    bash "$repo/scripts/install-cross.sh" || return 1
    if [ ! -x "$DEBIAN_RUSTC" ] || [ ! -f "$("$DEBIAN_RUSTC" --print sysroot)/lib/rustlib/src/rust/library/Cargo.lock" ]; then
        platform_say "$DEBIAN_RUSTC or its standard library sources (rust-web-src) are missing"
        return 1
    fi
}

# platform_cargo PLATFORM CARGO-SUBCOMMAND ARGS...: runs cargo for the platform's route
# (release, its target and target folder). linux64 always goes through zig here.
platform_cargo() {
    local platform="$1" sub="$2"
    shift 2
    local triple dir
    triple="$(platform_triple "$platform")" || return 1
    dir="$(platform_target_dir "$platform")"
    case "$platform" in
        linux64)
            env PATH="$repo/.venv/bin:$PATH" CARGO_TARGET_DIR="$dir" \
                "$CARGO_ZIGBUILD" "$sub" --release --target "$triple.$GLIBC_BASELINE" "$@"
            ;;
        win64)
            # --no-insert-timestamp: no link time in the PE header (reproducible DLLs);
            # strip: no COFF symbol table (a third of the DLL).
            env RUSTC_BOOTSTRAP=1 RUSTC="$DEBIAN_RUSTC" RUSTDOC=/usr/bin/rustdoc CARGO_TARGET_DIR="$dir" \
                CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
                CC_x86_64_pc_windows_gnu=x86_64-w64-mingw32-gcc AR_x86_64_pc_windows_gnu=x86_64-w64-mingw32-ar \
                CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS="-C link-arg=-Wl,--no-insert-timestamp -C strip=symbols" \
                "$DEBIAN_CARGO" "$sub" --release --target "$triple" "${BUILD_STD[@]}" "$@"
            ;;
        aarch64-linux)
            # cargo-zigbuild calls `cargo` and `rustc` from PATH: Debian's (1.96, matching the
            # standard library sources) first, then .venv for `python3 -m ziglang`.
            env PATH="$repo/.venv/bin:/usr/bin:$PATH" CARGO="$DEBIAN_CARGO" RUSTC_BOOTSTRAP=1 \
                RUSTC="$DEBIAN_RUSTC" RUSTDOC=/usr/bin/rustdoc CARGO_TARGET_DIR="$dir" \
                "$CARGO_ZIGBUILD" "$sub" --release --target "$triple.$GLIBC_BASELINE" "${BUILD_STD[@]}" "$@"
            ;;
    esac
}
