#!/usr/bin/env bash
# Frame times, browser (wasm, single thread) against native single thread, same scenes and sizes.
#   web/measure.sh URL [ROUNDS]     (the site served at URL, e.g. by python3 -m http.server)
# Needs the native CLI in ${CARGO_TARGET_DIR:-target}/release/illume and web/e2e/node_modules.
# Prints the median of 10 frames (after 2 warm-up frames) per scene and round: native frame_ms
# (clear + draw, the CLI's --stats), browser frame_ms (the same span) and browser render_ms
# (WebRenderer.render(): also scene set-up, framebuffer allocation and sRGB encoding).
set -euo pipefail
cd "$(dirname "$0")/.."
URL="${1:-http://127.0.0.1:8799/}"
ROUNDS="${2:-3}"
ILLUME="${CARGO_TARGET_DIR:-target}/release/illume"
SCENES="teapot:640x480:phong,stanford-bunny:1920x1080:flat,stanford-bunny:1920x1080:gouraud,stanford-bunny:1920x1080:phong"
obj() { case "$1" in teapot) echo models/teapot/teapot.obj ;; *) echo models/stanford-bunny/stanford-bunny.obj ;; esac; }
for round in $(seq "$ROUNDS"); do
  for s in ${SCENES//,/ }; do
    IFS=: read -r model size shading <<<"$s"
    "$ILLUME" render "$(obj "$model")" --size "$size" --shading "$shading" --threads 1 --frames 10 --stats \
      -o /tmp/illume-measure.png | sed "s/^/native round $round: /"
  done
  MEASURE=1 MEASURE_SCENES="$SCENES" node web/e2e/check.mjs "$URL" web/e2e/ref /tmp/illume-measure-shot.png \
    | grep '"browser"' | sed "s/^/browser round $round: /"
done
