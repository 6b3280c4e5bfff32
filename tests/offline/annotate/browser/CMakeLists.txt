# The page in a real browser: Debian's headless chromium driven by puppeteer-core (installed by
# toolchain/install-npm-deps into node_modules/ here, never at build or test time). Without
# node, chromium or node_modules the test is skipped (exit 77), not failed.
find_program(MIXSUP_NODE node)
find_program(MIXSUP_CHROMIUM NAMES chromium chromium-browser)
add_test(NAME annotate.browser
         COMMAND ${CMAKE_COMMAND} -E env
                 MIXSUP=$<TARGET_FILE:mixsup>
                 MIXSUP_CHROMIUM=${MIXSUP_CHROMIUM}
                 MIXSUP_NODE=${MIXSUP_NODE}
                 WORK=${CMAKE_CURRENT_BINARY_DIR}/work
                 SCREENSHOT=${CMAKE_CURRENT_BINARY_DIR}/annotate.png
                 ${CMAKE_CURRENT_SOURCE_DIR}/run)
set_tests_properties(annotate.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# Under a sanitizer this would add a browser session, the simulator and a training run to the
# asan run; the asan preset leaves it to `toolchain/test-all --long` (dev runs it always).
set_tests_properties(annotate.browser PROPERTIES LABELS long)
