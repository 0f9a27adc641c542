# The live web view in headless Chromium (Debian's chromium, driven over the DevTools
# protocol on a pipe): a paced lockstep fleet on domain 116, the page on 127.0.0.1:18116;
# and again over HTTPS (the PKI script's certificate, pinned in Chromium) on domain 138.
find_package(Python3 COMPONENTS Interpreter QUIET)
fleet_require(Python3_Interpreter_FOUND python3)
add_test(NAME Browser.WebViewShowsTheFleetMovingSendsAGoalAndReplaysARun
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web_view_browser_test.py
    --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --scenario ${FLEET_SCENARIO_DIR}/doorway.yaml
    --screenshot ${CMAKE_BINARY_DIR}/web_view.png --domain 116 --port 18116)
set_tests_properties(Browser.WebViewShowsTheFleetMovingSendsAGoalAndReplaysARun PROPERTIES
  LABELS browser TIMEOUT 240 RUN_SERIAL TRUE)
add_test(NAME Browser.WebViewOverHttpsWithTheFleetsCertificate
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web_view_browser_test.py
    --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --scenario ${FLEET_SCENARIO_DIR}/doorway.yaml
    --screenshot ${CMAKE_BINARY_DIR}/web_view_https.png --domain 138 --port 18138 --https)
set_tests_properties(Browser.WebViewOverHttpsWithTheFleetsCertificate PROPERTIES
  LABELS "browser;security" TIMEOUT 240 RUN_SERIAL TRUE)
