# STM32H743 production board. Built (and size/symbol checked) by the cortex-m7 preset; not
# booted by the tests (QEMU has no STM32H7 model). See docs/porting.md.
#   fdcan_port.*          FDCAN1 as a hal::CanPort (the SCHUNK sensor's bus)
#   ad5754r_analog_out.*  six ±10 V drive references on two AD5754R DACs on SPI1
# Their register-free parts (bit timing, message RAM, elements, DAC codes) are the library
# visforce_hal_stm32h743_logic (hal/CMakeLists.txt), tested on the host.
add_executable(visforce-firmware-stm32h743 board.cpp fdcan_port.cpp ad5754r_analog_out.cpp)
target_link_libraries(visforce-firmware-stm32h743 PRIVATE
  visforce_board_cortex_m7 visforce_hal_stm32h743_logic visforce_firmware_flags)
visforce_firmware_image(visforce-firmware-stm32h743
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/memory.ld
  LINKER_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/../cortex_m7
  REGIONS "FLASH=0x08000000:0x200000" "RAM=0x24000000:0x80000" "EXTRAM=0xC0000000:0x800000")
