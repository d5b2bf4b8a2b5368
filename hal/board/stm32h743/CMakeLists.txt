# STM32H743 production board. Built (and size/symbol checked) by the cortex-m7 preset; not
# booted by the tests (QEMU has no STM32H7 model). See docs/porting.md.
add_executable(visforce-firmware-stm32h743 board.cpp)
target_link_libraries(visforce-firmware-stm32h743 PRIVATE visforce_board_cortex_m7 visforce_firmware_flags)
visforce_firmware_image(visforce-firmware-stm32h743
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/memory.ld
  LINKER_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/../cortex_m7
  REGIONS "FLASH=0x08000000:0x200000" "RAM=0x24000000:0x80000" "EXTRAM=0xC0000000:0x800000")
