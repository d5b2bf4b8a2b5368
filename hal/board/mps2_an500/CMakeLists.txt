# QEMU mps2-an500 (Cortex-M7): the board the target tests boot. See docs/porting.md.
add_executable(visforce-firmware board.cpp uart_cmsdk.cpp)
target_link_libraries(visforce-firmware PRIVATE visforce_board_cortex_m7 visforce_firmware_flags)
visforce_firmware_image(visforce-firmware
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/memory.ld
  LINKER_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/../cortex_m7
  REGIONS "FLASH=0x00000000:0x200000" "RAM=0x20000000:0x80000" "EXTRAM=0x60000000:0x800000")

set(VISFORCE_QEMU_MACHINE mps2-an500 CACHE INTERNAL "QEMU machine of this board")
