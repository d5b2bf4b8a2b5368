#!/usr/bin/env bash
# The visforce demo command (README): installs what is missing, builds the host tools, the
# emulator and the firmware images, boots the firmware on QEMU, and runs the two contour-following
# experiments of chapter 6 in the emulator (sine_feedforward: vision/force with feedforward;
# sine_feedback: force only), then says where the plots are.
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

echo
echo "=== emulator: the partitions closed-loop against the simulated KUKA361 (lockstep)"
mkdir -p runs
for scenario in sine_feedforward sine_feedback; do
  echo
  build/host/bin/visforce-emu run "host_emu/scenarios/${scenario}.toml" --out "runs/${scenario}"
  outcome=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['outcome'])" "runs/${scenario}/summary.json")
  reason=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['reason'])" "runs/${scenario}/summary.json")
  if [ "${outcome}" != "completed" ]; then
    echo "  NOTE: ${scenario} did not complete: ${reason}"
  fi
done

echo
echo "=== plots"
for scenario in sine_feedforward sine_feedback; do
  for p in runs/${scenario}/*.png; do
    [ -e "$p" ] && echo "  $p"
  done
done
echo "  (summary.json, control.csv, vision.csv, path.csv, world.csv, can.log next to them)"
