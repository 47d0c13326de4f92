#!/usr/bin/env bash
# The public Rust API of the library crates, as committed snapshots in docs/public-api/<crate>.txt.
#
#   scripts/public-api.sh          regenerate each snapshot and fail (exit 1) if one differs
#   scripts/public-api.sh --write  regenerate and overwrite the snapshots (commit the change)
#
# A snapshot is the list of public items (modules, structs, enums, traits, functions, constants,
# type aliases) by the path a caller writes, one a line, sorted, as stable rustdoc lists them
# on each crate's "all items" page (target/doc/<crate>/all.html, built by `cargo doc --no-deps`).
# A diff shows what a change adds to or removes from what other programs can call. Fields,
# methods and trait impls are not listed: `cargo public-api` (crates.io, needs nightly) lists
# them too and is the finer tool when it is installed.
#
# A step of .ci/run, so that no public item is added or removed without the list saying so.
# Budget: 1 minute; it takes about 10 s after .ci/doc.sh (one
# `cargo doc --no-deps` of three crates).
set -euo pipefail
cd "$(dirname "$0")/.."

CRATES=(neurotrack neurotrack-core neurotrack-design)
write=0
case "${1:-}" in
    --write) write=1 ;;
    "") ;;
    *) echo "usage: $0 [--write]" >&2; exit 2 ;;
esac

args=()
for crate in "${CRATES[@]}"; do args+=(-p "$crate"); done
cargo doc --no-deps "${args[@]}" >/dev/null

status=0
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for crate in "${CRATES[@]}"; do
    lib=${crate//-/_}
    snap="docs/public-api/$crate.txt"
    python3 - "${CARGO_TARGET_DIR:-target}/doc/$lib/all.html" "$lib" > "$tmp" <<'PY'
import re, sys
html, lib = sys.argv[1], sys.argv[2]
text = open(html, encoding="utf-8").read()
rows = []
for href, _ in re.findall(r'<li><a href="([^"]+)">([^<]+)</a></li>', text):
    parts = href[:-len(".html")].split("/")
    kind, name = parts[-1].split(".", 1)
    rows.append(f"{kind} {'::'.join([lib] + parts[:-1] + [name])}")
index = open(html.replace("all.html", "index.html"), encoding="utf-8").read()
for m in re.findall(r'class="mod" href="([a-z_]+)/index\.html"', index):
    rows.append(f"mod {lib}::{m}")
print("\n".join(sorted(set(rows))))
PY
    echo "$crate: $(wc -l < "$tmp") public items"
    if [ "$write" = 1 ]; then
        cp "$tmp" "$snap"
    elif ! diff -u "$snap" "$tmp"; then
        echo "$snap differs from the crate's public API (rerun with --write and commit)" >&2
        status=1
    fi
done
exit "$status"
