#!/usr/bin/env bash
# The visforce test command (README): installs what is missing, then configures, builds and
# tests every preset — host and host-asan (unit, scenario and timing tests), host-tsan (the
# tests that run threads) and cortex-m7 (cross build with the size and no-heap checks, QEMU) —
# and gives each libFuzzer target a short run (step `fuzz`: FUZZ_CI_SECONDS each, default 15;
# skipped with a message when clang with libFuzzer is not installed).
#
#   tools/test.sh                 all presets and the fuzz step
#   tools/test.sh host cortex-m7  only these presets
#   tools/test.sh fuzz            only the short fuzz runs
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup.sh

presets=("$@")
if [ ${#presets[@]} -eq 0 ]; then
  presets=(host host-asan host-tsan cortex-m7 fuzz)
fi

start_all=$(date +%s)
summary=()
for preset in "${presets[@]}"; do
  start=$(date +%s)
  if [ "${preset}" = "fuzz" ]; then
    # Short runs from the seed corpora; crashes fail the step (tools/fuzz.sh for long runs).
    echo "=== visforce: fuzz: every target for ${FUZZ_CI_SECONDS:-15} s"
    FUZZ_OPTIONAL=1 tools/fuzz.sh all "${FUZZ_CI_SECONDS:-15}"
    summary+=("fuzz: $(( $(date +%s) - start )) s")
    continue
  fi
  echo "=== visforce: preset ${preset}: configure"
  cmake --preset "${preset}" >/dev/null
  echo "=== visforce: preset ${preset}: build"
  cmake --build --preset "${preset}"
  echo "=== visforce: preset ${preset}: test"
  ctest --preset "${preset}"
  summary+=("${preset}: $(( $(date +%s) - start )) s")
done

echo "=== visforce: all tests passed"
printf '    %s\n' "${summary[@]}"
echo "    total: $(( $(date +%s) - start_all )) s"
