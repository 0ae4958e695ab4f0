# tests/analysis: the Python analysis scripts' own unittest files, run with Debian's Python (which
# has numpy and matplotlib; a python3 earlier on the PATH may not).
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME analysis.render_robot
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/analysis -p test_render_robot.py -v)
set_tests_properties(analysis.render_robot PROPERTIES
                     LABELS "integration" ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
