# Simulator tests: each module registers itself in tests/sim/<module>.cmake.
file(GLOB COOPTRAJ_SIM_TEST_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module_file ${COOPTRAJ_SIM_TEST_MODULES})
  include(${module_file})
endforeach()
