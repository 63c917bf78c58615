# wetjam — ctests of the LAMMPS side. Run: ctest --test-dir build/lammps --output-on-failure
set(WETJAM_TEST_ENV
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec REQUIRED)

add_test(NAME wet_law_header COMMAND wet_law_check)

add_test(NAME two_atom_hysteresis
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/two_atoms.py
          --wetlmp $<TARGET_FILE:wetlmp> --workdir ${CMAKE_BINARY_DIR}/test-two-atoms)

add_test(NAME bridges_file_roundtrip
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/bridges_roundtrip.py
          --wetlmp $<TARGET_FILE:wetlmp> --mpirun ${MPIEXEC_PROGRAM}
          --workdir ${CMAKE_BINARY_DIR}/test-roundtrip)

add_test(NAME mpi_np2_vs_serial
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/mpi_vs_serial.py
          --wetlmp $<TARGET_FILE:wetlmp> --mpirun ${MPIEXEC_PROGRAM}
          --inputs ${CMAKE_CURRENT_SOURCE_DIR}/tests
          --workdir ${CMAKE_BINARY_DIR}/test-mpi)

add_test(NAME protocol_inputs_smoke
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/protocol_smoke.py
          --wetlmp $<TARGET_FILE:wetlmp> --mpirun ${MPIEXEC_PROGRAM}
          --inputs ${CMAKE_CURRENT_SOURCE_DIR}/inputs
          --workdir ${CMAKE_BINARY_DIR}/test-protocol)

set_tests_properties(two_atom_hysteresis bridges_file_roundtrip mpi_np2_vs_serial
  protocol_inputs_smoke PROPERTIES ENVIRONMENT "${WETJAM_TEST_ENV}" TIMEOUT 300)

# python3-lammps (Debian's, for the system interpreter) with the styles registered by ctypes
find_program(WETJAM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(WETJAM_SYSTEM_PYTHON)
  add_test(NAME python_lammps_register
    COMMAND ${WETJAM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/python_register.py
            --library $<TARGET_FILE:wetjam_lammps>)
  set_tests_properties(python_lammps_register PROPERTIES TIMEOUT 120)
endif()
