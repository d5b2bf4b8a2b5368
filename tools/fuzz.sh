#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang, ASan + UBSan) and runs them.
#
#   tools/fuzz.sh                   every target in test/fuzz/, 60 s each
#   tools/fuzz.sh tff_parser 600    one target for 10 minutes
#   tools/fuzz.sh all 300           every target, 5 minutes each
#
# Each run starts from the seeds in test/fuzz/corpus/<name>/ and keeps what it finds in
# build/fuzz/corpus/<name>/ (the working corpus, reused by the next run). Crashes, leaks and
# timeouts are written to build/fuzz/artifacts/<name>/; the script then fails. Extra
# libFuzzer flags can be given in FUZZ_FLAGS (e.g. FUZZ_FLAGS="-jobs=2 -workers=2").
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
status=0
for t in "${targets[@]}"; do
  echo "=== fuzz: building fuzz_${t}"
  cmake --build --preset fuzz --target "fuzz_${t}" -- -j2
  work="build/fuzz/corpus/${t}"
  artifacts="build/fuzz/artifacts/${t}"
  mkdir -p "$work" "$artifacts"
  flags=(-max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048
         -artifact_prefix="${artifacts}/")
  [ -f "test/fuzz/${t}.dict" ] && flags+=(-dict="test/fuzz/${t}.dict")
  seeds=()
  [ -d "test/fuzz/corpus/${t}" ] && seeds+=("test/fuzz/corpus/${t}")
  echo "=== fuzz: running fuzz_${t} for ${seconds} s"
  # shellcheck disable=SC2086
  if ! "build/fuzz/bin/fuzz_${t}" "${flags[@]}" ${FUZZ_FLAGS:-} "$work" "${seeds[@]}"; then
    echo "=== fuzz: fuzz_${t} FAILED; reproducer(s) in ${artifacts}/" >&2
    status=1
  fi
done
exit $status
