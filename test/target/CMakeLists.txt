# Target tests (cortex-m7 preset): the cross-built image boots under QEMU, and the ELF symbol
# check rejects an image that allocates.
find_program(QEMU_SYSTEM_ARM qemu-system-arm)

if(QEMU_SYSTEM_ARM)
  add_test(NAME target.qemu_boot
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.py
            --qemu ${QEMU_SYSTEM_ARM} --machine ${VISFORCE_QEMU_MACHINE}
            --elf $<TARGET_FILE:visforce-firmware> --cycles 50
            --expect "visforce firmware ${PROJECT_VERSION} on"
            --expect "control: runs=50 "
            --expect "clean exit after 50 control cycles")
  set_tests_properties(target.qemu_boot PROPERTIES LABELS "target" TIMEOUT 120)
else()
  add_test(NAME target.qemu_boot
    COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: qemu-system-arm not found; install qemu-system-arm to boot the firmware")
  set_tests_properties(target.qemu_boot PROPERTIES LABELS "target" SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

add_test(NAME target.elf_has_no_heap_symbols
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/check_elf_symbols.py
          --nm ${CMAKE_NM} $<TARGET_FILE:visforce-firmware>)
set_tests_properties(target.elf_has_no_heap_symbols PROPERTIES LABELS "target")

# A canary image that does `new int` and `throw`: the symbol check must reject it.
add_executable(nm-canary nm_canary.cpp)
target_compile_options(nm-canary PRIVATE -fexceptions)
target_link_options(nm-canary PRIVATE --specs=nosys.specs)
set_target_properties(nm-canary PROPERTIES SUFFIX ".elf" EXCLUDE_FROM_ALL OFF)
add_test(NAME target.elf_check_rejects_a_heap_using_image
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/check_elf_symbols.py
          --nm ${CMAKE_NM} $<TARGET_FILE:nm-canary>)
set_tests_properties(target.elf_check_rejects_a_heap_using_image PROPERTIES
  LABELS "target" WILL_FAIL TRUE)
