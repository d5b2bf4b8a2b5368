#!/usr/bin/env bash
# The visforce demo command (README): installs what is missing, builds the host tools and the
# firmware, and runs what exists so far. (The emulator demo with plots replaces this as the
# emulator lands.)
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup.sh
cmake --preset host >/dev/null
cmake --build --preset host
cmake --preset cortex-m7 >/dev/null
cmake --build --preset cortex-m7

echo
echo "=== visforce CLI"
build/host/bin/visforce version
echo
echo "=== firmware on QEMU mps2-an500 (Cortex-M7), 100 control cycles"
/usr/bin/python3 test/target/run_qemu.py --elf build/cortex-m7/bin/visforce-firmware.elf --cycles 100
