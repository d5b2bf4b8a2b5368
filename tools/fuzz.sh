#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang, ASan + UBSan) and runs them.
#
#   tools/fuzz.sh                   every target in test/fuzz/, 60 s each
#   tools/fuzz.sh tff_parser 600    one target for 10 minutes
#   tools/fuzz.sh all 300           every target, 5 minutes each
#
# Each run starts from the seeds in test/fuzz/corpus/<name>/ and keeps what it finds in
# build/fuzz/corpus/<name>/ (the working corpus, reused by the next run). Crashes, leaks and
# timeouts are written to build/fuzz/artifacts/<name>/, each run's output to
# build/fuzz/logs/<name>.log; the script then fails. FUZZ_PARALLEL targets run at a time (default
# one per core). Extra libFuzzer flags can be given in FUZZ_FLAGS (e.g. FUZZ_FLAGS="-jobs=2").
# Without clang++ and its libFuzzer runtime (tools/setup.sh installs clang, libclang-rt-14-dev)
# the script fails with a message; with FUZZ_OPTIONAL=1 (tools/test.sh) it skips with it.
set -euo pipefail
cd "$(dirname "$0")/.."

target="${1:-all}"
seconds="${2:-60}"

targets=()
for f in test/fuzz/fuzz_*.cpp; do
  name="$(basename "$f" .cpp)"
  targets+=("${name#fuzz_}")
done
if [ "$target" != "all" ]; then
  found=0
  for t in "${targets[@]}"; do [ "$t" = "$target" ] && found=1; done
  if [ "$found" -ne 1 ]; then
    echo "fuzz: no target '$target' (have: ${targets[*]})" >&2
    exit 2
  fi
  targets=("$target")
fi

# clang++ with a libFuzzer runtime?
probe_dir="$(mktemp -d)"
trap 'rm -rf "$probe_dir"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' > "$probe_dir/probe.cpp"
if ! command -v clang++ >/dev/null 2>&1 ||
   ! clang++ -fsanitize=fuzzer,address "$probe_dir/probe.cpp" -o "$probe_dir/probe" >/dev/null 2>&1; then
  msg="fuzz: clang++ with libFuzzer is not installed (tools/setup.sh installs clang and libclang-rt-14-dev)"
  if [ "${FUZZ_OPTIONAL:-0}" = "1" ]; then
    echo "$msg; the fuzz runs are SKIPPED"
    exit 0
  fi
  echo "$msg" >&2
  exit 2
fi

cmake --preset fuzz >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_${t}"); done
echo "=== fuzz: building ${build_targets[*]}"
cmake --build --preset fuzz --target "${build_targets[@]}"

# One run of target $1; its output goes to build/fuzz/logs/$1.log.
run_one() {
  local t="$1"
  local work="build/fuzz/corpus/${t}"
  local artifacts="build/fuzz/artifacts/${t}"
  mkdir -p "$work" "$artifacts" build/fuzz/logs
  local flags=(-max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048
               -artifact_prefix="${artifacts}/")
  [ -f "test/fuzz/${t}.dict" ] && flags+=(-dict="test/fuzz/${t}.dict")
  local seeds=()
  [ -d "test/fuzz/corpus/${t}" ] && seeds+=("test/fuzz/corpus/${t}")
  # shellcheck disable=SC2086
  "build/fuzz/bin/fuzz_${t}" "${flags[@]}" ${FUZZ_FLAGS:-} "$work" "${seeds[@]}" \
    > "build/fuzz/logs/${t}.log" 2>&1
}

# FUZZ_PARALLEL runs at a time (default: one per core); each is a single libFuzzer process.
parallel="${FUZZ_PARALLEL:-$(nproc)}"
status=0
i=0
while [ "$i" -lt "${#targets[@]}" ]; do
  batch=("${targets[@]:$i:$parallel}")
  i=$((i + parallel))
  pids=()
  for t in "${batch[@]}"; do
    echo "=== fuzz: running fuzz_${t} for ${seconds} s (log: build/fuzz/logs/${t}.log)"
    run_one "$t" &
    pids+=($!)
  done
  for k in "${!batch[@]}"; do
    t="${batch[$k]}"
    if wait "${pids[$k]}"; then
      echo "=== fuzz: fuzz_${t}: no crash; $(grep -E '^(stat::number_of_executed_units|#[0-9]+ *DONE)' "build/fuzz/logs/${t}.log" | tr '\n' ' ')"
    else
      tail -n 60 "build/fuzz/logs/${t}.log" >&2
      echo "=== fuzz: fuzz_${t} FAILED; reproducer(s) in build/fuzz/artifacts/${t}/, log in build/fuzz/logs/${t}.log" >&2
      status=1
    fi
  done
done
exit $status
