#!/usr/bin/env bash
# Side-by-side peer benchmark: illume against Mesa llvmpipe and the euc crate, pair by pair in one
# run, on the same OBJ files in the common scene at 1920x1080. See benches/peers/README.md.
#
#   benches/peers/run.sh [--quick] [--native] [--frames N] [--repeat R] [--out DIR]
#
#   --quick      5 frames instead of 11 and no 4.19M-triangle sphere (a couple of minutes)
#   --native     RUSTFLAGS="-C target-cpu=native" for illume AND the euc peer (default: no flags,
#                i.e. baseline x86-64 for both); PEERS_RUSTFLAGS="..." sets any other flags
#   --frames N   timed frames per run (after 2 warm-up frames in every renderer); odd N keeps
#                the three renderers' medians identical in definition
#   --repeat R   R runs of every renderer per row (default 1), interleaved (illume, llvmpipe, euc
#                at 1 thread, illume, llvmpipe at 2 threads, then again); a row's time is then the
#                median of the R runs' medians, which filters a run that a busy neighbour on the
#                host slowed down as a whole, and the tables add paired ratios (the median of the
#                R ratios of neighbouring runs)
#   --out DIR    results folder (default $PEERS_SCRATCH/results-YYYYmmdd-HHMMSS)
#
# Environment: PEERS_SRC (default ../shared/peers next to the repo), PEERS_MODELS (default
# ../shared/models), PEERS_SCRATCH (default /tmp/illume-peers: the copied peers, their venv, the
# generated meshes, every image), PEERS_TARGET_DIR (default ../target-peers: the euc peer's cargo
# target dir, and illume's when RUSTFLAGS are not empty so the repo's target/ is not rebuilt),
# PEERS_LLVMPIPE_LIGHT=original keeps llvmpipe's light at normalize(1,1,1) (default: the copy of
# render.py is patched to the common normalize(-1,1,1); timing is unaffected either way).
#
# Writes to the results folder: raw.jsonl (one line per renderer run, the renderer's own JSON
# under "result", the core-to-core round trip measured just before it as core_rtt_ns, see
# core_rtt.rs, and each CPU's FMA throughput measured just before it as fma_per_ns, see
# fma_rate.rs; with taskset and two CPUs, also per row and repeat a 1-thread illume run pinned
# to each CPU in turn, as renderer illume-alone, then two at once, one on each, as renderer
# illume-beside: the scaling's ceiling in the tables; and per row and repeat examples/alternate's
# in-process scaling, as renderer illume-alternate), table.md (the tables, machine load,
# versions), compare.txt (image metrics), images/ (the 32x64-sphere images of all three
# renderers).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
PEERS_SRC="${PEERS_SRC:-$REPO/../shared/peers}"
PEERS_MODELS="${PEERS_MODELS:-$REPO/../shared/models}"
SCRATCH="${PEERS_SCRATCH:-/tmp/illume-peers}"
TARGET_BASE="${PEERS_TARGET_DIR:-$REPO/../target-peers}"
FLAGS="${PEERS_RUSTFLAGS:-}"
QUICK=0
FRAMES=""
REPEAT=1
OUT=""

while (($#)); do
  case "$1" in
    --quick) QUICK=1 ;;
    --native) FLAGS="-C target-cpu=native" ;;
    --frames) FRAMES="${2:?--frames needs a number}"; shift ;;
    --repeat) REPEAT="${2:?--repeat needs a number}"; shift ;;
    --out) OUT="${2:?--out needs a folder}"; shift ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$FRAMES" ] || { [ $QUICK = 1 ] && FRAMES=5 || FRAMES=11; }
[[ "$FRAMES" =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: --frames must be a positive integer" >&2; exit 2; }
[[ "$REPEAT" =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: --repeat must be a positive integer" >&2; exit 2; }
[ -d "$PEERS_SRC/llvmpipe" ] && [ -d "$PEERS_SRC/euc" ] || {
  echo "run.sh: no peers at $PEERS_SRC (set PEERS_SRC)" >&2; exit 1; }

mkdir -p "$SCRATCH" "$TARGET_BASE"
SCRATCH="$(cd "$SCRATCH" && pwd)"
TARGET_BASE="$(cd "$TARGET_BASE" && pwd)"
OUT="${OUT:-$SCRATCH/results-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT/images" "$SCRATCH/img" "$SCRATCH/meshes"
OUT="$(cd "$OUT" && pwd)"
log() { echo "[peers] $*" >&2; }

# ---- 1. copy the peers (the shared folder may be read-only; .venv and .cache survive) ----
for p in llvmpipe euc; do
  mkdir -p "$SCRATCH/$p"
  cp -rf "$PEERS_SRC/$p/." "$SCRATCH/$p/"
  chmod -R u+w "$SCRATCH/$p"
done
RENDER_PY="$SCRATCH/llvmpipe/render.py"
LIGHT_ORIG='l = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)'
LIGHT_COMMON='l = np.array([-1.0, 1.0, 1.0]) / math.sqrt(3.0)'
if [ "${PEERS_LLVMPIPE_LIGHT:-common}" != original ]; then
  grep -qF "$LIGHT_ORIG" "$RENDER_PY" || {
    echo "run.sh: llvmpipe/render.py no longer has the line '$LIGHT_ORIG'; check its light" >&2; exit 1; }
  sed -i "s|l = np.array(\[1.0, 1.0, 1.0\]) / math.sqrt(3.0)|$LIGHT_COMMON|" "$RENDER_PY"
  grep -qF "$LIGHT_COMMON" "$RENDER_PY"
  LP_LIGHT="normalize(-1,1,1) (copy of render.py patched)"
else
  LP_LIGHT="normalize(1,1,1) (render.py as shipped)"
fi

# ---- 2. llvmpipe: Debian Mesa packages + venv with moderngl (idempotent) ----
log "llvmpipe setup"
(cd "$SCRATCH/llvmpipe" && bash setup.sh) >&2
PY="$SCRATCH/llvmpipe/.venv/bin/python"

# ---- 3. builds, with identical RUSTFLAGS for illume and the euc peer ----
unset CARGO_ENCODED_RUSTFLAGS
export RUSTFLAGS="$FLAGS"
if [ -z "$FLAGS" ]; then
  EUC_TARGET="$TARGET_BASE"
  ILLUME_TARGET="${CARGO_TARGET_DIR:-$REPO/target}"
else
  tag="flags-$(printf '%s' "$FLAGS" | md5sum | cut -c1-8)"
  EUC_TARGET="$TARGET_BASE/$tag"
  ILLUME_TARGET="$TARGET_BASE/$tag"
fi
log "building the euc peer (RUSTFLAGS='$FLAGS', target dir $EUC_TARGET)"
(cd "$SCRATCH/euc" && CARGO_TARGET_DIR="$EUC_TARGET" cargo build --release --locked) >&2
EUC="$EUC_TARGET/release/euc-peer"
log "building illume (RUSTFLAGS='$FLAGS', target dir $ILLUME_TARGET)"
(cd "$REPO" && CARGO_TARGET_DIR="$ILLUME_TARGET" cargo build --release --bin illume --example alternate) >&2
ILLUME="$ILLUME_TARGET/release/illume"
# 1- and 2-thread pools in turn in one process (examples/alternate.rs): the scaling with the
# host's drift between separate runs filtered out.
ALTERNATE="$ILLUME_TARGET/release/examples/alternate"
# The core-to-core round trip, recorded before every run: the vCPUs' placement of the moment.
RTT="$SCRATCH/core_rtt"
log "building the core-to-core probe ($HERE/core_rtt.rs)"
rustc -O --edition 2021 -o "$RTT" "$HERE/core_rtt.rs" >&2
# Each CPU's FMA throughput, recorded before every run: what a shared core offered at the time.
FMA="$SCRATCH/fma_rate"
log "building the FMA-throughput probe ($HERE/fma_rate.rs)"
rustc -O -C target-cpu=native --edition 2021 -o "$FMA" "$HERE/fma_rate.rs" >&2
# The CPUs this script may run on (not always 0..nproc-1 under a cpuset); none to probe
# without taskset.
CPUS=""
if command -v taskset > /dev/null; then
  CPUS="$("$PY" -c 'import os; print(*sorted(os.sched_getaffinity(0)))')"
else
  log "no taskset (util-linux): the FMA rates are not recorded"
fi
# core_rtt: the core-to-core round trip in ns, now
core_rtt() {
  "$RTT" | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["core_rtt_ns"])'
}
# fma_rates: a JSON list of the FMA lanes per ns of each CPU in $CPUS (null without taskset)
fma_rates() {
  [ -n "$CPUS" ] || { echo null; return; }
  local c rates=()
  for c in $CPUS; do
    rates+=("$(taskset -c "$c" "$FMA" | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["fma_per_ns"])')")
  done
  (IFS=,; echo "[${rates[*]}]")
}

# ---- 4. meshes: every renderer reads the same OBJ files ----
SPHERES=(32x64 256x512)
[ $QUICK = 1 ] || SPHERES+=(1024x2048)
log "generating spheres ${SPHERES[*]} (kept in $SCRATCH/meshes)"
(cd "$SCRATCH/llvmpipe" && "$PY" gen_sphere.py --out-dir "$SCRATCH/meshes" "${SPHERES[@]}") >&2
MESHES=(
  "sphere-32x64|$SCRATCH/meshes/sphere_32x64.obj"
  "sphere-256x512|$SCRATCH/meshes/sphere_256x512.obj"
  "bunny|$REPO/models/stanford-bunny/stanford-bunny.obj"
  "armadillo-150k|$PEERS_MODELS/armadillo/armadillo-150k.obj"
)
[ $QUICK = 1 ] || MESHES+=("sphere-1024x2048|$SCRATCH/meshes/sphere_1024x2048.obj")
for m in "${MESHES[@]}"; do
  [ -f "${m#*|}" ] || { echo "run.sh: missing mesh ${m#*|}" >&2; exit 1; }
done

# ---- 5. the runs: for each mesh x mode x threads, illume, llvmpipe, euc one after another ----
RAW="$OUT/raw.jsonl"
: > "$RAW"
W=1920; H=1080
START_UPTIME="$(uptime)"
log "start: $START_UPTIME"

# record RENDERER MESH MODE THREADS JSON_OR_EMPTY ERR RTT_NS FMA_RATES
record() {
  local load1; load1="$(cut -d' ' -f1 /proc/loadavg)"
  if [ -n "$5" ]; then
    printf '{"renderer":"%s","mesh":"%s","mode":"%s","threads":%s,"load1":%s,"core_rtt_ns":%s,"fma_per_ns":%s,"result":%s}\n' \
      "$1" "$2" "$3" "$4" "$load1" "$7" "$8" "$5" >> "$RAW"
  else
    printf '{"renderer":"%s","mesh":"%s","mode":"%s","threads":%s,"load1":%s,"core_rtt_ns":%s,"fma_per_ns":%s,"error":%s}\n' \
      "$1" "$2" "$3" "$4" "$load1" "$7" "$8" "$("$PY" -c 'import json,sys; print(json.dumps(sys.argv[1]))' "$6")" >> "$RAW"
  fi
}

# run RENDERER MESH MODE THREADS -- command...   (its last stdout line must be its JSON)
run() {
  local r="$1" m="$2" mode="$3" t="$4"; shift 5
  local so se rc=0 rtt fma
  rtt="$(core_rtt)"
  fma="$(fma_rates)"
  so="$(mktemp)"; se="$(mktemp)"
  "$@" > "$so" 2> "$se" || rc=$?
  report "$r" "$m" "$mode" "$t" "$rc" "$so" "$se" "$rtt" "$fma"
}

# report RENDERER MESH MODE THREADS RC STDOUT_FILE STDERR_FILE RTT_NS FMA_RATES: records and logs
# a finished run (its last stdout line must be its JSON), then deletes the two files
report() {
  local r="$1" m="$2" mode="$3" t="$4" rc="$5" so="$6" se="$7" rtt="$8" fma="$9"
  local line; line="$(tail -n 1 "$so")"
  if [ "$rc" = 0 ] && [ "${line:0:1}" = "{" ]; then
    record "$r" "$m" "$mode" "$t" "$line" "" "$rtt" "$fma"
    # A frame time in ms, or (illume-alternate) the in-process 1t/2t ratio.
    log "$(printf '%-17s %-7s %d thr  %-8s %s  (core round trip %s ns, FMA/ns per CPU %s)' "$m" "$mode" "$t" "$r" \
      "$("$PY" -c 'import json,sys; d=json.loads(sys.argv[1]); ms=d.get("median_frame_ms", d.get("ms_median")); print("%s ms" % ms if ms is not None else "%s x (1t/2t)" % d.get("median_ratio"))' "$line")" "$rtt" "$fma")"
  else
    record "$r" "$m" "$mode" "$t" "" "exit $rc: $(tail -n 3 "$se" | tr '\n' ' ')" "$rtt" "$fma"
    log "$m $mode $t $r FAILED (exit $rc): $(tail -n 3 "$se")"
  fi
  rm -f "$so" "$se"
}

# beside MESH MODE OBJ: a 1-thread illume run pinned to each of the first two CPUs in turn
# (renderer illume-alone), then two at once, one pinned to each (illume-beside, one line per
# CPU, CPU order). How much each CPU's frames slow down while the other works too (shared
# caches and memory, other guests on the host's cores) is what two independent threads get
# from the machine at that moment: summarize.py's ceiling for the 2-thread scaling.
beside() {
  local m="$1" mode="$2" obj="$3" c0 c1 c rtt fma rc0=0 rc1=0 pid so0 so1 se0 se1
  read -r c0 c1 _ <<< "$CPUS"
  local cmd=("$ILLUME" render "$obj" --size ${W}x${H} --shading "$mode" --threads 1
    --frames "$FRAMES" --stats --linear --crease 180)
  for c in "$c0" "$c1"; do
    run illume-alone "$m" "$mode" 1 -- taskset -c "$c" "${cmd[@]}" -o "$SCRATCH/img/alone.png"
  done
  # Both at once, the probes just before: run's own probes would start them apart.
  rtt="$(core_rtt)"
  fma="$(fma_rates)"
  so0="$(mktemp)"; so1="$(mktemp)"; se0="$(mktemp)"; se1="$(mktemp)"
  taskset -c "$c0" "${cmd[@]}" -o "$SCRATCH/img/beside0.png" > "$so0" 2> "$se0" & pid=$!
  taskset -c "$c1" "${cmd[@]}" -o "$SCRATCH/img/beside1.png" > "$so1" 2> "$se1" || rc1=$?
  wait "$pid" || rc0=$?
  report illume-beside "$m" "$mode" 1 "$rc0" "$so0" "$se0" "$rtt" "$fma"
  report illume-beside "$m" "$mode" 1 "$rc1" "$so1" "$se1" "$rtt" "$fma"
}

# Repeats outermost within a mesh x mode: run k of every renderer at 1 and at 2 threads lie
# next to each other in time, so the paired ratios (summarize.py) compare runs that saw the
# same state of a shared host.
for m in "${MESHES[@]}"; do
  name="${m%%|*}"; obj="${m#*|}"
  for mode in gouraud phong; do
    for rep in $(seq "$REPEAT"); do
      for t in 1 2; do
        img="$SCRATCH/img/${name}_${mode}_t${t}"
        # --crease 180: normals averaged over every face around a vertex, as the peers do.
        run illume "$name" "$mode" "$t" -- "$ILLUME" render "$obj" --size ${W}x${H} --shading "$mode" \
          --threads "$t" --frames "$FRAMES" --stats --linear --crease 180 -o "${img}_illume.png"
        # LP_NUM_THREADS=0: everything on the calling thread; =1: one raster thread + the
        # calling thread (vertex work, binning) = 2 threads
        run llvmpipe "$name" "$mode" "$t" -- env LP_NUM_THREADS=$((t - 1)) "$PY" "$RENDER_PY" \
          --obj "$obj" --mode "$mode" --width $W --height $H --frames "$FRAMES" --cull back \
          --out "${img}_llvmpipe.png"
        if [ "$t" = 1 ]; then   # euc 0.5.3 is single-threaded
          run euc "$name" "$mode" "$t" -- "$EUC" --obj "$obj" --width $W --height $H --mode "$mode" \
            --frames "$FRAMES" --out "${img}_euc.png"
        fi
      done
      if [ "$(wc -w <<< "$CPUS")" -ge 2 ]; then
        beside "$name" "$mode" "$obj"
      fi
      # The same scaling in one process: 5 rounds of $FRAMES frames on a 1-thread and then a
      # 2-thread pool, the depth discarded as the CLI does (renderer illume-alternate).
      run illume-alternate "$name" "$mode" 2 -- "$ALTERNATE" "$obj" "$mode" --rounds 5 \
        --frames "$FRAMES" --discard-depth --json
    done
  done
done
END_UPTIME="$(uptime)"
log "end: $END_UPTIME"

# ---- 6. image cross-check: the 32x64 sphere at 1 thread ----
CMP="$OUT/compare.txt"
: > "$CMP"
for mode in phong gouraud; do
  base="$SCRATCH/img/sphere-32x64_${mode}_t1"
  for r in illume llvmpipe euc; do
    [ -f "${base}_$r.png" ] && cp "${base}_$r.png" "$OUT/images/sphere-32x64_${mode}_$r.png"
  done
  for pair in "illume llvmpipe" "illume euc" "llvmpipe euc"; do
    set -- $pair
    a="${base}_$1.png"; b="${base}_$2.png"
    [ -f "$a" ] && [ -f "$b" ] || { echo "$mode $1 vs $2: image missing" >> "$CMP"; continue; }
    # as written (the three backgrounds differ), then with each image's background set to black
    echo "$mode $1 vs $2, as written: $("$ILLUME" compare "$a" "$b" 2>&1)" >> "$CMP"
    na="$SCRATCH/img/cmp_${mode}_$1_vs_$2_a.png"; nb="$SCRATCH/img/cmp_${mode}_$1_vs_$2_b.png"
    cov="$("$PY" "$HERE/summarize.py" unbackground "$a" "$b" "$na" "$nb")"
    echo "$mode $1 vs $2, background blacked ($cov): $("$ILLUME" compare "$na" "$nb" 2>&1)" >> "$CMP"
  done
done

# ---- 7. tables ----
{
  echo "illume peer benchmark, $(date -u +%Y-%m-%dT%H:%MZ), ${W}x${H}, $FRAMES timed frames after 2 warm-up, $REPEAT run(s) per renderer and row"
  echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
  echo "uptime at start: $START_UPTIME"
  echo "uptime at end:   $END_UPTIME"
  echo "RUSTFLAGS (illume and euc): '${FLAGS}'; $(rustc --version)"
  echo "illume: $(cd "$REPO" && git rev-parse --short HEAD 2>/dev/null)$(cd "$REPO" && [ -n "$(git status --porcelain --untracked-files=no 2>/dev/null)" ] && echo ' + uncommitted changes'), $ILLUME"
  echo "llvmpipe light: $LP_LIGHT"
} > "$OUT/header.txt"
"$PY" "$HERE/summarize.py" table "$RAW" --header "$OUT/header.txt" --compare "$CMP" | tee "$OUT/table.md"
log "results in $OUT"
