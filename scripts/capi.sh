#!/usr/bin/env bash
# The C ABI, in one command: builds crates/neurotrack-capi (release) and installs into PREFIX
# (default: target/capi) the header include/neurotrack.h, lib/libneurotrack.so (soname
# libneurotrack.so.0), lib/libneurotrack.a and lib/pkgconfig/neurotrack.pc. Then
#   PKG_CONFIG_PATH=PREFIX/lib/pkgconfig cc prog.c $(pkg-config --cflags --libs neurotrack)
# links against the shared library (LD_LIBRARY_PATH=PREFIX/lib to run it from there), and
# and `cc prog.c $(pkg-config --cflags neurotrack) -Wl,--gc-sections PREFIX/lib/libneurotrack.a
# -lpthread -ldl -lm` statically (see examples/c/README.md).
#
# `scripts/capi.sh --header` regenerates the committed header with cbindgen (cargo install
# cbindgen --locked) instead; .ci/capi.sh checks that it is current.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ${1:-} == --header ]]; then
  cbindgen --config crates/neurotrack-capi/cbindgen.toml --crate neurotrack-capi \
    --output crates/neurotrack-capi/include/neurotrack.h
  echo "wrote crates/neurotrack-capi/include/neurotrack.h"
  exit 0
fi
prefix=${1:-$PWD/target/capi}
mkdir -p "$prefix"
prefix=$(cd "$prefix" && pwd)
cargo build --release -q -p neurotrack-capi
lib=${CARGO_TARGET_DIR:-target}/release
mkdir -p "$prefix/include" "$prefix/lib/pkgconfig"
install -m 644 crates/neurotrack-capi/include/neurotrack.h "$prefix/include/neurotrack.h"
install -m 755 "$lib/libneurotrack_capi.so" "$prefix/lib/libneurotrack.so.0"
ln -sf libneurotrack.so.0 "$prefix/lib/libneurotrack.so"
install -m 644 "$lib/libneurotrack_capi.a" "$prefix/lib/libneurotrack.a"
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
cat > "$prefix/lib/pkgconfig/neurotrack.pc" <<PC
prefix=$prefix
includedir=\${prefix}/include
libdir=\${prefix}/lib

Name: neurotrack
Description: Robust trajectory tracking of unicycle robots: the C ABI
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -lneurotrack
Libs.private: -lpthread -ldl -lm
PC
echo "installed neurotrack $version into $prefix (include/neurotrack.h, lib/libneurotrack.so, lib/libneurotrack.a, lib/pkgconfig/neurotrack.pc)"
