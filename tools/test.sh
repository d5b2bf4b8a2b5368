#!/usr/bin/env bash
# The visforce test command (README): installs what is missing, then configures, builds and
# tests every preset — host and host-asan (unit, scenario and timing tests), host-tsan (the
# tests that run threads) and cortex-m7 (cross build with the size and no-heap checks, QEMU).
#
#   tools/test.sh                 all presets
#   tools/test.sh host cortex-m7  only these presets
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup.sh

presets=("$@")
if [ ${#presets[@]} -eq 0 ]; then
  presets=(host host-asan host-tsan cortex-m7)
fi

start_all=$(date +%s)
summary=()
for preset in "${presets[@]}"; do
  start=$(date +%s)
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
