# Helpers that keep every module's CMakeLists short and uniform.

set(WEAVER_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(WEAVER_WERROR)
  list(APPEND WEAVER_WARNINGS -Werror)
endif()

# weaver_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates library target weaver_<name> (alias weaver::<name>).
function(weaver_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(weaver_${name} STATIC ${ARG_SOURCES})
  add_library(weaver::${name} ALIAS weaver_${name})
  target_include_directories(weaver_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(weaver_${name} PRIVATE ${WEAVER_WARNINGS})
  target_link_libraries(weaver_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# weaver_add_test(<name> SOURCES ... DEPS ... [LABELS unit|sim|cli] [TIMEOUT s])
# One GoogleTest executable; each TEST becomes a ctest test carrying the labels.
function(weaver_add_test name)
  if(NOT WEAVER_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${WEAVER_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE WEAVER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             WEAVER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()
