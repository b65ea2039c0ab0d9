# loom::cli11 and loom::json: the two host libraries of loom's programs, CLI11
# for their command lines and nlohmann-json for their JSON output (Debian
# libcli11-dev and nlohmann-json3-dev, scripts/deps/programs.list). Both are
# header-only. Host programs only: no firmware part (core, robots, platform's
# libraries, the controller) may use either.
#
# Natively they come through their own package configs. Their headers sit in
# /usr/include itself, and a cross build must not put the host's /usr/include
# on the cross compiler's path (MACHINE_NOTES.md): there the two header folders
# are copied into the build tree, as the cross builds do with doctest.
function(loom_host_libraries)
  if(TARGET loom_cli11)
    return()
  endif()
  add_library(loom_cli11 INTERFACE)
  add_library(loom::cli11 ALIAS loom_cli11)
  add_library(loom_json INTERFACE)
  add_library(loom::json ALIAS loom_json)
  if(CMAKE_CROSSCOMPILING)
    find_path(LOOM_CLI11_INCLUDE CLI/CLI.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
    find_path(LOOM_JSON_INCLUDE nlohmann/json.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
    set(dir ${CMAKE_BINARY_DIR}/host-library-include)
    file(COPY ${LOOM_CLI11_INCLUDE}/CLI DESTINATION ${dir})
    file(COPY ${LOOM_JSON_INCLUDE}/nlohmann DESTINATION ${dir})
    target_include_directories(loom_cli11 SYSTEM INTERFACE ${dir})
    target_include_directories(loom_json SYSTEM INTERFACE ${dir})
  else()
    find_package(CLI11 2.1 CONFIG REQUIRED)
    find_package(nlohmann_json 3.11 CONFIG REQUIRED)
    target_link_libraries(loom_cli11 INTERFACE CLI11::CLI11)
    target_link_libraries(loom_json INTERFACE nlohmann_json::nlohmann_json)
  endif()
endfunction()
