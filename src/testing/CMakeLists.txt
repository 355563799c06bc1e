# Scenes built in code and the single-contact experiment: shared by the tests
# and the benchmarks, kept out of the production core (nothing the CLI runs
# needs them). Not installed.
add_library(vibrobed_testing STATIC single_contact.cpp)
add_library(vibrobed::testing ALIAS vibrobed_testing)
target_link_libraries(vibrobed_testing PUBLIC vibrobed::core)
target_compile_options(vibrobed_testing PRIVATE ${VIBROBED_WARNINGS})
