#!/bin/sh
# The one command behind docs/benchmarks.md: builds gripkit, measures every figure with `gripkit bench`,
# and regenerates the page. From anywhere:
#   tools/bench/report/run_all.sh        (GRIPKIT=path/to/gripkit  OUT=dir  DURATION=s  PRIORITY=n)
# Without GRIPKIT it configures (once) and builds the gripkit target in build/h-bench (-j2).
# Writes OUT/{loop,tick,bus,plant}.json (default build/bench), docs/img/bench-{loop,pf}.png and docs/benchmarks.md.
# The loop benchmark runs four interleaved series of DURATION seconds each (ours, cyclictest, the bare
# thread, the A/A cyclictest control): about 4 x DURATION plus the lockstep recording.
set -eu
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=${OUT:-$ROOT/build/bench}
DURATION=${DURATION:-60}
PRIORITY=${PRIORITY:-80}
cd "$ROOT"
if [ -z "${GRIPKIT:-}" ]; then
  GRIPKIT=$ROOT/build/h-bench/tools/gripkit/gripkit
  export CCACHE_BASEDIR="$ROOT" CCACHE_NOHASHDIR=1
  if [ ! -f build/h-bench/build.ninja ]; then
    LAUNCH=""
    command -v ccache >/dev/null && LAUNCH="-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
    # shellcheck disable=SC2086
    cmake -S . -B build/h-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON $LAUNCH
  fi
  cmake --build build/h-bench --target gripkit -j2
fi
[ -x "$GRIPKIT" ] || { echo "run_all.sh: $GRIPKIT is not an executable" >&2; exit 2; }
mkdir -p "$OUT" "$ROOT/docs/img"
"$GRIPKIT" bench loop --period-us 1000 --duration-s "$DURATION" --priority "$PRIORITY" \
  --baseline --control --json "$OUT/loop.json" --png docs/img/bench-loop.png
"$GRIPKIT" bench tick --ticks 10000 --priority "$PRIORITY" --json "$OUT/tick.json" --png docs/img/bench-pf.png
"$GRIPKIT" bench bus --json "$OUT/bus.json"
"$GRIPKIT" bench plant --duration-s 10 --json "$OUT/plant.json"
python3 tools/bench/report/make_report.py "$OUT/loop.json" "$OUT/tick.json" "$OUT/bus.json" "$OUT/plant.json" \
  > "$OUT/benchmarks.md"
mv "$OUT/benchmarks.md" docs/benchmarks.md
echo "run_all.sh: wrote $OUT/{loop,tick,bus,plant}.json, docs/img/bench-{loop,pf}.png and docs/benchmarks.md"
