#!/usr/bin/env bash
# Builds the browser page into web/site/ (serve that folder with any static server):
#   cargo (wasm32, feature `web`, no rayon/clap) → wasm-bindgen --target web → wasm-opt -O3
#   (npm binaryen@132 from web/e2e/node_modules, if installed; never Debian's binaryen 108,
#   which corrupts wasm-bindgen's externref table) → the page files and the bunny.
# Prints the .wasm size, raw and gzip -9.
#
# Environment: CARGO_TARGET_DIR (default target), SIMD=0 to build without
# -C target-feature=+simd128 (default on: the `wide` lanes become wasm SIMD; built into its own
# target dir, so the normal build is not redone),
# NO_WASM_OPT=1 to skip wasm-opt, SITE=dir to build elsewhere (default web/site).
set -euo pipefail
cd "$(dirname "$0")/.."

WBG_VER=0.2.130
SITE="${SITE:-web/site}"
TARGET_DIR="${CARGO_TARGET_DIR:-target}"
if [ "${SIMD:-1}" = 1 ]; then
  TARGET_DIR="$TARGET_DIR/simd128"
  export RUSTFLAGS="${RUSTFLAGS:-} -C target-feature=+simd128"
fi

if ! wasm-bindgen --version 2>/dev/null | grep -qx "wasm-bindgen $WBG_VER"; then
  echo "build.sh: wasm-bindgen $WBG_VER is needed (cargo install wasm-bindgen-cli --version $WBG_VER)" >&2
  exit 1
fi

# `cargo rustc --crate-type cdylib` makes the .wasm without declaring the library a cdylib in
# Cargo.toml (which would link a native cdylib on every native build as well).
CARGO_TARGET_DIR="$TARGET_DIR" cargo rustc --release --target wasm32-unknown-unknown \
  --no-default-features --features web --lib --crate-type cdylib
WASM="$TARGET_DIR/wasm32-unknown-unknown/release/illume.wasm"

rm -rf "$SITE"
mkdir -p "$SITE/pkg" "$SITE/models"
wasm-bindgen --target web --no-typescript --out-dir "$SITE/pkg" --out-name illume "$WASM"
OUT="$SITE/pkg/illume_bg.wasm"
bindgen_bytes=$(stat -c %s "$OUT")

WASM_OPT=web/e2e/node_modules/.bin/wasm-opt
if [ "${NO_WASM_OPT:-0}" != 1 ] && [ -x "$WASM_OPT" ]; then
  "$WASM_OPT" -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types --enable-multivalue \
    $([ "${SIMD:-1}" = 1 ] && echo --enable-simd) "$OUT" -o "$OUT.opt"
  mv "$OUT.opt" "$OUT"
  opt="wasm-opt -O3 (binaryen $("$WASM_OPT" --version | grep -o '[0-9]\+' | head -1))"
else
  opt="no wasm-opt"
fi

cp web/index.html web/style.css web/main.js "$SITE/"
cp models/stanford-bunny/stanford-bunny.obj "$SITE/models/"

raw=$(stat -c %s "$OUT")
gz=$(gzip -9 -c "$OUT" | wc -c)
echo "build.sh: $SITE ready; illume_bg.wasm $raw bytes ($opt; $bindgen_bytes after wasm-bindgen), gzip -9 $gz bytes$([ "${SIMD:-1}" = 1 ] && echo ', simd128')"
