# tests/dashboard: `chainlab dashboard`. Unit tests of its pure parts (C++, the dashboard's
# library alone: no simulator), then the API against a real `chainlab dashboard` process over HTTP on
# 127.0.0.1, and the page in headless Chromium while `chainlab run` writes the database (Python,
# Debian's python3 with python3-websocket for the DevTools protocol and python3-pil for screenshots).
chainlab_test(dashboard_trace_json_test SOURCES trace_json_test.cc LIBS chainlab_dashboard LABELS unit)
chainlab_test(dashboard_access_test SOURCES access_test.cc LIBS chainlab_dashboard LABELS unit)
chainlab_test(dashboard_door_test SOURCES door_test.cc LIBS chainlab_dashboard LABELS unit)
# The campaign JSON and the variants' comparison on real databases, against SQL.
chainlab_test(dashboard_campaign_json_test SOURCES campaign_json_test.cc LIBS chainlab_dashboard LABELS unit)

find_program(DASHBOARD_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
# One small real campaign, every endpoint and bad request, the token, the report's Fig. 4: ~1 min.
add_test(NAME dashboard.api
         COMMAND ${DASHBOARD_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_dashboard_api.py -v)
set_tests_properties(dashboard.api PROPERTIES LABELS "integration;slow" TIMEOUT 600
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# The door: 300 half-request connections held (from one address, then from 38) while 50 requests
# from another are answered; each test bounded (~10 s), the file ~20 s.
add_test(NAME dashboard.door
         COMMAND ${DASHBOARD_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_dashboard_door.py -v)
set_tests_properties(dashboard.door PROPERTIES LABELS "integration;slow" TIMEOUT 120
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# Chromium against a dashboard while `chainlab run` writes the database: ~1-2 min.
add_test(NAME dashboard.browser
         COMMAND ${DASHBOARD_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_dashboard_browser.py -v)
set_tests_properties(dashboard.browser PROPERTIES LABELS "integration;slow" TIMEOUT 900
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# A campaign of three variants (~35 s on 2 busy cores), the API and the page against SQL, then grown by a
# fourth variant and more runs while the dashboard serves it, and resumed: ~75 s in all.
add_test(NAME dashboard.variants
         COMMAND ${DASHBOARD_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_dashboard_variants.py -v)
set_tests_properties(dashboard.variants PROPERTIES LABELS "integration;slow" TIMEOUT 900
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
