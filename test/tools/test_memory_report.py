"""tools/scripts/memory_report.py on a small synthetic GNU ld map file with known sizes."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SOURCE = Path(os.environ.get("VISFORCE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCRIPT = SOURCE / "tools" / "scripts" / "memory_report.py"

# The shapes GNU ld writes: archive members, plain objects, a long input section name on its own
# line, *fill*, COMMON, symbol lines, .data with its load address, an alignment gap the map does
# not list (.rodata: 0x30 = 0x10 + 0x1c + 4 bytes of ALIGN padding), discarded and debug sections.
MAP = """Archive member included to satisfy reference by file (symbol)

firmware/core/libvisforce_core.a(status.cpp.obj)
                              firmware/rt/libvisforce_rt.a(stage_monitor.cpp.obj) (_ZN8visforce9to_stringENS_6StatusE)

Discarded input sections

 .text          0x00000000        0x0 /usr/lib/gcc/arm-none-eabi/12.2.1/thumb/v7e-m+dp/hard/crti.o
 .text._ZN8visforce6unusedEv
                0x00000000      0x400 firmware/core/libvisforce_core.a(frames.cpp.obj)

Memory Configuration

Name             Origin             Length             Attributes
FLASH            0x00000000         0x00200000         xr
RAM              0x20000000         0x00080000         xrw
*default*        0x00000000         0xffffffff

Linker script and memory map

LOAD /usr/lib/gcc/arm-none-eabi/12.2.1/thumb/v7e-m+dp/hard/crti.o
LOAD hal/board/cortex_m7/CMakeFiles/visforce_board_cortex_m7.dir/startup.cpp.obj
                0x00004000                __stack_size = 0x4000

.isr_vector     0x00000000      0x298
 *(.isr_vector)
 .isr_vector    0x00000000      0x298 hal/board/cortex_m7/CMakeFiles/visforce_board_cortex_m7.dir/startup.cpp.obj
                0x00000000                g_vector_table

.text           0x000002c0      0x3a0
 *(.text .text.*)
 .text          0x000002c0       0x20 /usr/lib/gcc/arm-none-eabi/12.2.1/thumb/v7e-m+dp/hard/crti.o
 .text._ZN8visforce9to_stringENS_6StatusE
                0x000002e0      0x100 firmware/core/libvisforce_core.a(status.cpp.obj)
                0x000002e0                visforce::to_string(visforce::Status)
 .text._ZN8visforce2rt10StageStats3addExj
                0x000003e0       0x80 firmware/rt/libvisforce_rt.a(stage_monitor.cpp.obj)
 *fill*         0x00000460        0x4
 .text.memcpy   0x00000464       0x40 /usr/lib/arm-none-eabi/lib/thumb/v7e-m+dp/hard/libc_nano.a(libc_a-memcpy.o)
 .text.sin      0x000004a4       0x60 /usr/lib/arm-none-eabi/lib/thumb/v7e-m+dp/hard/libm.a(libm_a-s_sin.o)
 .text.__aeabi_ldivmod
                0x00000504       0x2c /usr/lib/gcc/arm-none-eabi/12.2.1/thumb/v7e-m+dp/hard/libgcc.a(_aeabi_ldivmod.o)
 .text._ZN8visforce3hal6schunk12SchunkDriver5cycleEx
                0x00000530       0x90 hal/schunk/libvisforce_hal_schunk.a(driver.cpp.obj)
 .text.main     0x000005c0       0xa0 hal/board/mps2_an500/CMakeFiles/visforce-firmware.dir/board.cpp.obj
 KEEP(*(.init))

.rodata         0x00000660       0x30
 *(.rodata .rodata.*)
 .rodata._ZN8visforce2rtL5kNamesE
                0x00000660       0x10 firmware/rt/libvisforce_rt.a(stage_monitor.cpp.obj)
 .rodata.str1.4
                0x00000670       0x1c hal/libvisforce_hal_interfaces.a(hal.cpp.obj)
                0x00000690                . = ALIGN (0x4)

.init_array     0x00000690        0x4
                0x00000690                __init_array_start = .
 .init_array    0x00000690        0x4 test/target/CMakeFiles/semihosting-echo.dir/pil_kernel.cpp.obj

.data           0x20000000        0x8 load address 0x00000694
                0x20000000                __data_start = .
 .data.g_state  0x20000000        0x8 firmware/rt/libvisforce_rt.a(stage_monitor.cpp.obj)

.bss            0x20000008      0x110
                0x20000008                __bss_start = .
 .bss.g_control
                0x20000008      0x100 firmware/partitions/libvisforce_partitions.a(control_partition.cpp.obj)
 COMMON         0x20000108       0x10 hal/board/cortex_m7/CMakeFiles/visforce_board_cortex_m7.dir/run_loop.cpp.obj

.extram         0x60000000      0x800
 .extram.frames
                0x60000000      0x800 firmware/vision/libvisforce_vision.a(frame_buffers.cpp.obj)

.stack          0x20000118     0x4000
                0x20000118                __stack_bottom = .
                0x20004118                . = (. + __stack_size)

/DISCARD/
 *(.note.GNU-stack)
OUTPUT(bin/visforce-firmware.elf elf32-littlearm)

.debug_info     0x00000000     0x9999
 .debug_info    0x00000000     0x9999 firmware/core/libvisforce_core.a(status.cpp.obj)
"""

REGIONS = ["--region", "FLASH=0x00000000:0x200000", "--region", "RAM=0x20000000:0x80000",
           "--region", "EXTRAM=0x60000000:0x800000"]


def row(text, name):
    for line in text.splitlines():
        if line.startswith(name + " "):
            return [int(x) for x in line[len(name):].split()]
    raise AssertionError(f"no row {name!r} in\n{text}")


class MemoryReport(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="vf_mem_"))

    def tearDown(self):
        for p in self.tmp.iterdir():
            p.unlink()
        self.tmp.rmdir()

    def run_report(self, text, *extra):
        m = self.tmp / "image.map"
        m.write_text(text)
        out = self.tmp / "image.memory.txt"
        r = subprocess.run([sys.executable, str(SCRIPT), "--map", str(m), "--out", str(out), *REGIONS,
                            *extra], capture_output=True, text=True)
        return r, out

    def test_attributes_every_input_section_to_its_module(self):
        r, out = self.run_report(MAP)
        self.assertEqual(r.returncode, 0, r.stderr)
        t = r.stdout
        # columns: text rodata data bss extram flash RAM
        self.assertEqual(row(t, "firmware/core"), [0x100, 0, 0, 0, 0, 0x100, 0])
        self.assertEqual(row(t, "firmware/rt"), [0x80, 0x10, 8, 0, 0, 0x98, 8])
        self.assertEqual(row(t, "firmware/partitions"), [0, 0, 0, 0x100, 0, 0, 0x100])
        self.assertEqual(row(t, "firmware/vision"), [0, 0, 0, 0, 0x800, 0, 0])
        self.assertEqual(row(t, "hal/schunk"), [0x90, 0, 0, 0, 0, 0x90, 0])
        self.assertEqual(row(t, "hal/include"), [0, 0x1c, 0, 0, 0, 0x1c, 0])
        self.assertEqual(row(t, "hal/board/cortex_m7"), [0x298, 0, 0, 0x10, 0, 0x298, 0x10])
        self.assertEqual(row(t, "hal/board/mps2_an500"), [0xa0, 0, 0, 0, 0, 0xa0, 0])
        self.assertEqual(row(t, "libc/libm"), [0x40 + 0x60, 0, 0, 0, 0, 0xa0, 0])
        self.assertEqual(row(t, "libstdc++/libgcc"), [0x20 + 0x2c, 0, 0, 0, 0, 0x4c, 0])
        self.assertEqual(row(t, "test/target"), [4, 0, 0, 0, 0, 4, 0])
        # *fill* in .text and the unlisted ALIGN padding of .rodata
        self.assertEqual(row(t, "(alignment fill)"), [4, 4, 0, 0, 0, 8, 0])
        self.assertEqual(row(t, "(stack)"), [0, 0, 0, 0x4000, 0, 0, 0x4000])
        text = 0x298 + 0x3a0 + 0x4
        self.assertEqual(row(t, "total"), [text, 0x30, 8, 0x110 + 0x4000, 0x800,
                                           text + 0x30 + 8, 8 + 0x110 + 0x4000])
        # (the discarded 0x400 bytes of frames.cpp and the debug sections count nowhere: the
        # firmware/core row holds status.cpp's 0x100 only)
        self.assertEqual(out.read_text(), t)

    def test_prints_each_region_against_the_boards_limit(self):
        r, _ = self.run_report(MAP)
        flash = 0x298 + 0x3a0 + 4 + 0x30 + 8
        self.assertIn(f"FLASH   {flash:>10} /    2097152 bytes (2 MiB)", r.stdout)
        self.assertIn("RAM          16664 /     524288 bytes (512 KiB)", r.stdout)
        self.assertIn("EXTRAM        2048 /    8388608 bytes (8 MiB)", r.stdout)

    def test_a_gap_alignment_cannot_explain_is_a_misread(self):
        r, _ = self.run_report(MAP.replace(".text           0x000002c0      0x3a0",
                                           ".text           0x000002c0      0x800"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("output section .text", r.stderr)

    def test_not_a_map_file_fails(self):
        r, _ = self.run_report("hello\n")
        self.assertEqual(r.returncode, 1)
        self.assertIn("not a GNU ld map file", r.stderr)

    def test_module_names_from_object_paths(self):
        sys.path.insert(0, str(SCRIPT.parent))
        try:
            import memory_report as mr
        finally:
            sys.path.pop(0)
        cases = {
            "firmware/tff/libvisforce_tff.a(task_parser.cpp.obj)": "firmware/tff",
            "hal/kuka361/libvisforce_hal_kuka361.a(drives.cpp.obj)": "hal/kuka361",
            "hal/libvisforce_hal_stm32h743_logic.a(ad5754r.cpp.obj)": "hal/board/stm32h743",
            "hal/board/stm32h743/CMakeFiles/visforce-firmware-stm32h743.dir/fdcan_port.cpp.obj":
                "hal/board/stm32h743",
            "/usr/lib/arm-none-eabi/lib/thumb/v7e-m+dp/hard/libstdc++_nano.a(x.o)": "libstdc++/libgcc",
            "/usr/lib/arm-none-eabi/lib/thumb/v7e-m+dp/hard/libg_nano.a(x.o)": "libc/libm",
            "/usr/lib/gcc/arm-none-eabi/12.2.1/thumb/v7e-m+dp/hard/crtn.o": "libstdc++/libgcc",
            "test/target/CMakeFiles/nm-canary.dir/nm_canary.cpp.obj": "test/target",
        }
        for obj, module in cases.items():
            with self.subTest(obj=obj):
                self.assertEqual(mr.module_of(obj), module)


if __name__ == "__main__":
    unittest.main()
