# Common flags for the project's own targets.
add_library(sail_warnings INTERFACE)
target_compile_options(sail_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)

if(SAIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SAIL_FUZZ)
  # Coverage instrumentation for libFuzzer in every library; the harnesses link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# sail_add_library(NAME <name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates library sail_<name>, alias sail::<name>, public headers in <dir>/include.
function(sail_add_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt sail_${A_NAME})
  add_library(${tgt} ${A_SOURCES})
  add_library(sail::${A_NAME} ALIAS ${tgt})
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${A_NAME} OUTPUT_NAME sail_${A_NAME})
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${tgt} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS} $<BUILD_INTERFACE:sail_warnings>)
  set_property(GLOBAL APPEND PROPERTY SAIL_INSTALL_TARGETS ${tgt})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  sail_install_former_include_paths()
endfunction()

# Public headers moved from sail/X.h to sail/<component>/X.h (issue 14 item 9). The installed
# package also holds a forwarding header at each former path, so downstream code keeps compiling;
# the compiler prints the new path. Once per folder (a folder may hold several libraries).
function(sail_install_former_include_paths)
  get_property(done GLOBAL PROPERTY SAIL_FORMER_INCLUDE_DIRS)
  if(CMAKE_CURRENT_SOURCE_DIR IN_LIST done)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY SAIL_FORMER_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR})
  file(GLOB headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include/sail
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sail/*/*.h)
  foreach(h IN LISTS headers)
    get_filename_component(name ${h} NAME)
    set(f ${PROJECT_BINARY_DIR}/former_include_paths/sail/${name})
    file(WRITE ${f} "// Former path of sail/${h}, kept for downstream projects: include that.\n"
                    "#pragma once\n#pragma message(\"sail/${name} moved to sail/${h}\")\n"
                    "#include \"sail/${h}\"\n")
    install(FILES ${f} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sail)
  endforeach()
endfunction()

# sail_add_executable(NAME <name> SOURCES ... DEPS ...): written to build/bin/<name>.
function(sail_add_executable)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} sail_warnings)
  install(TARGETS ${A_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
