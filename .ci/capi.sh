#!/usr/bin/env bash
# The C ABI (crates/neurotrack-capi): the committed header is what cbindgen makes of the crate
# now (else: run `bash scripts/capi.sh --header`), `scripts/capi.sh` installs the header, the
# .so, the .a and the .pc file, and the C and C++ examples build with cc and c++ through
# pkg-config, against the shared and the static library, and run (each fails when its
# controller does not track); the C plugin examples/c/plugin.c runs in `compare`. Budget: 5 minutes on 2 cores, most of it installing cbindgen
# (pinned, --locked) into a temporary root; the library is the tests step's release build.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if ! command -v pkg-config >/dev/null; then
  apt-get update -qq && apt-get install -y -qq pkg-config >/dev/null
fi

CARGO_TARGET_DIR="$tmp/cbindgen-target" cargo install -q cbindgen --version 0.29.4 --locked --root "$tmp/cbindgen"
"$tmp/cbindgen/bin/cbindgen" -q --config crates/neurotrack-capi/cbindgen.toml --crate neurotrack-capi \
  --output "$tmp/neurotrack.h"
if ! diff -u crates/neurotrack-capi/include/neurotrack.h "$tmp/neurotrack.h"; then
  echo "crates/neurotrack-capi/include/neurotrack.h is stale: run bash scripts/capi.sh --header" >&2
  exit 1
fi

bash scripts/capi.sh "$tmp/prefix"
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
flags="-Wall -Wextra -Werror"
# Shared: through pkg-config, run with the library's folder on LD_LIBRARY_PATH.
cc -std=c11 $flags examples/c/track.c -o "$tmp/track" $(pkg-config --cflags --libs neurotrack) -lm
c++ -std=c++17 $flags examples/cpp/neurotrack_controller.cpp -o "$tmp/ctl" $(pkg-config --cflags --libs neurotrack)
LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/track"
LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/ctl"
# Static: the archive and its system libraries (no libneurotrack.so needed at run time), with
# --gc-sections: the archive holds code the program never calls (Clarabel's f32 LAPACK calls,
# which only a full link of every section would need).
cc -std=c11 $flags examples/c/track.c -o "$tmp/track-static" $(pkg-config --cflags neurotrack) \
  -Wl,--gc-sections "$tmp/prefix/lib/libneurotrack.a" -lpthread -ldl -lm
"$tmp/track-static" >/dev/null
if ldd "$tmp/track-static" | grep -q neurotrack; then
  echo "the static build links libneurotrack.so" >&2
  exit 1
fi
# The other direction: the C plugin examples/c/plugin.c in `run` and `compare` of the CLI.
cc -std=c11 $flags -shared -fPIC -Icrates/neurotrack-capi/include examples/c/plugin.c -o "$tmp/plugin.so" -lm
cli=${CARGO_TARGET_DIR:-target}/release/neurotrack
cargo build --release -q -p neurotrack-cli
"$cli" compare --preset paper --controllers kanayama --plugin "$tmp/plugin.so" --duration 10 --out "$tmp/cmp"
grep -q '"c-kanayama"' "$tmp/cmp/metrics.json"

# The golden traces (crates/neurotrack/tests/golden/traces.json) from C: every trace's poses
# (a `neurotrack run`) through the C program examples/c/golden.c give the kit's loop digest, and
# the built-in c30 wrapped as a plugin (examples/c/plugin_builtin.c) gives paper / c30's run.
cc -std=c11 $flags examples/c/golden.c -o "$tmp/golden" $(pkg-config --cflags --libs neurotrack)
c++ -std=c++17 $flags -x c++ examples/c/golden.c -x none -o "$tmp/golden-cpp" $(pkg-config --cflags --libs neurotrack)
python3 - crates/neurotrack/tests/golden/traces.json >"$tmp/cases" <<'PY'
import json, sys
for t in json.load(open(sys.argv[1]))["traces"]:
    print(t["scenario"], t["controller"], repr(t["dt"]), repr(t["steps"] * t["dt"]), t["loop_digest"], t["series_digest"])
PY
digest_csv() {
  python3 - "$1" <<'PY'
import csv, struct, sys
rows = list(csv.DictReader(open(sys.argv[1])))
h = 0xCBF29CE484222325
for r in rows:
    for c in ("t", "x", "y", "theta", "theta_d", "v", "omega"):
        for b in struct.pack("<d", float(r[c])):
            h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
print(f"{h:016x}")
PY
}
n=0
while read -r scn ctl dt dur loopd seriesd; do
  "$cli" run --preset "$scn" --controller "$ctl" --duration "$dur" --out "$tmp/g-$scn-$ctl" >/dev/null 2>&1
  [ "$(digest_csv "$tmp/g-$scn-$ctl/timeseries.csv")" = "$seriesd" ] ||
    { echo "golden: $scn / $ctl: the CLI's run differs from the kit" >&2; exit 1; }
  for prog in golden golden-cpp; do
    got=$(LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/$prog" "$scn" "$ctl" "$dt" "$tmp/g-$scn-$ctl/timeseries.csv")
    [ "${got%% *}" = "$loopd" ] ||
      { echo "golden: $scn / $ctl: $prog gives ${got%% *}, the kit $loopd" >&2; exit 1; }
  done
  n=$((n + 1))
done <"$tmp/cases"
cc -std=c11 $flags -shared -fPIC -Icrates/neurotrack-capi/include examples/c/plugin_builtin.c \
  -o "$tmp/plugin_c30.so" $(pkg-config --cflags --libs neurotrack)
LD_LIBRARY_PATH="$tmp/prefix/lib" "$cli" run --preset paper --plugin "$tmp/plugin_c30.so" \
  --duration 2.0 --out "$tmp/wrapped" >/dev/null
want=$(awk '$1 == "paper" && $2 == "c30" {print $6}' "$tmp/cases")
[ "$(digest_csv "$tmp/wrapped/timeseries.csv")" = "$want" ] ||
  { echo "golden: c30 wrapped as a plugin differs from the built-in's run" >&2; exit 1; }
echo "golden traces: $n loops from C and from C++ and the plugin-wrapped c30 reproduce the kit bit for bit"
echo "C ABI: header current; C and C++ examples built and run (shared and static); the C plugin runs in compare"
