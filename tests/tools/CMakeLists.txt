# The Python package (tools/vibrobed): reader, tables, figures and report, run
# from the source tree (tests/pytest.ini) on small archives made by real runs.
add_test(NAME archive_tools
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
                 --ignore=${CMAKE_CURRENT_SOURCE_DIR}/test_python_package.py
                 --ignore=${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The package installed by tools/install_python.sh into a fresh venv, imported
# and its console scripts run from another directory.
add_test(NAME python_package
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_python_package.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The HTML report in headless Chromium: it renders and every image loads.
add_test(NAME report_browser
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(archive_tools python_package report_browser PROPERTIES LABELS "tools" TIMEOUT 900 PROCESSORS 2
  ENVIRONMENT "VIBROBED=$<TARGET_FILE:vibrobed>;MPLBACKEND=Agg;${VIBROBED_MPI_TEST_ENV}")

# The README's figures are drawn from the current code: a fresh quick campaign
# reproduces the numbers they show, bit for bit (tests/tools/check_readme_figures.sh).
add_test(NAME readme_figures_current
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_figures.sh $<TARGET_FILE:vibrobed> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/readme-figures)
set_tests_properties(readme_figures_current PROPERTIES LABELS "tools" TIMEOUT 900 PROCESSORS 2
  ENVIRONMENT "MPLBACKEND=Agg;${VIBROBED_MPI_TEST_ENV}")
