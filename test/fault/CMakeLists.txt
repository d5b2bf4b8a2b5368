# Fault-injection tests (label `fault`, docs/safety.md "Emulator tests"): one closed-loop run per
# fault kind in lockstep, seeded and short (a few simulated seconds each), checking the expected
# outcome from one table (test_faults.cpp); the fault syntax and the loader's [faults] checks;
# the local-only virtual CAN endpoints. (The interrupted real-time runs are in test/realtime.)
visforce_unit_test(fault_emu
  SOURCES test_faults.cpp test_fault_spec.cpp test_local_only.cpp test_campaign.cpp test_campaign_findings.cpp
  DEPENDS visforce_emu_runner visforce_emu_faults
  LABELS fault
  TIMEOUT 300)
target_include_directories(fault_emu PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/emu_runner)
target_compile_definitions(fault_emu PRIVATE VISFORCE_EMU_BINARY="$<TARGET_FILE:visforce-emu>")
add_dependencies(fault_emu visforce-emu)

# The seeded fault campaign's CI sample (docs/safety.md, "Fault campaign"): 50 runs of random
# scenarios, seeds and one to three faults each, every invariant kept. Longer campaigns:
# `visforce-emu campaign --runs 2000 ...` by hand.
add_test(NAME fault.campaign_seed_2026
         COMMAND visforce-emu campaign --runs 50 --seed 2026 --out ${CMAKE_BINARY_DIR}/campaign-ci --quiet)
set_tests_properties(fault.campaign_seed_2026 PROPERTIES LABELS "fault;campaign" TIMEOUT 1200)
