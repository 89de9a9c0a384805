# Tests of render/: one file per unit (see tests/CMakeLists.txt for sail_add_test).
sail_add_test(NAME test_render_state_history SOURCES test_state_history.cpp
  DEPS sail::render sail_hdf5 LABELS unit)
sail_add_test(NAME test_render_renderer SOURCES test_renderer.cpp
  DEPS sail::render LABELS unit)
sail_add_test(NAME test_render_frame_reporter SOURCES test_frame_reporter.cpp
  DEPS sail::render LABELS unit)
# The sail tests also run the CLI binary (build/bin/sail_render).
sail_add_test(NAME test_render_sail_view SOURCES test_sail_view.cpp
  DEPS sail::render LABELS unit)
add_dependencies(test_render_sail_view sail_render_cli)

# The run camera, triad, legend and smooth colours on the real paper sail: the model file of
# the simbody_sail fixture (fem_export paper_150m.yaml, 100 modes, written into the build tree).
if(TARGET fem_export AND TARGET sail_fem_export)
  add_executable(test_render_run_camera test_run_camera.cpp)
  target_link_libraries(test_render_run_camera PRIVATE sail::render GTest::gtest_main sail_warnings)
  target_compile_definitions(test_render_run_camera PRIVATE
    SAIL_PAPER_MODEL_FILE="${PROJECT_BINARY_DIR}/tests/simbody_sail/paper_150m_100modes.h5")
  set_target_properties(test_render_run_camera PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(test_render_run_camera DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
    PROPERTIES LABELS integration FIXTURES_REQUIRED simbody_sail_paper_model)

  # The comparison video and the glTF/HTML viewer on the same model.
  add_executable(test_render_comparison test_comparison.cpp)
  target_link_libraries(test_render_comparison PRIVATE sail::render GTest::gtest_main sail_warnings)
  target_compile_definitions(test_render_comparison PRIVATE SAIL_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SAIL_PAPER_MODEL_FILE="${PROJECT_BINARY_DIR}/tests/simbody_sail/paper_150m_100modes.h5")
  set_target_properties(test_render_comparison PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(test_render_comparison DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests
    PROPERTIES LABELS integration FIXTURES_REQUIRED simbody_sail_paper_model)
  add_dependencies(test_render_comparison sail_render_cli)

  # The README's viewer command on the main job's av1 run (or a short real run of the paper
  # maneuver when that run is not there), the glTF checked by an independent Python reader
  # (h5py, numpy: Debian python3 packages) and the page in headless Chromium
  # (scripts/install_deps.sh installs chromium).
  add_test(NAME render.gltf_viewer
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py
            --sail-render $<TARGET_FILE:sail_render_cli>
            --sail-run $<TARGET_FILE:sail_run>
            --scenario ${PROJECT_SOURCE_DIR}/scenarios/configs/paper_maneuver.yaml
            --main-run ${PROJECT_SOURCE_DIR}/out/paper_maneuver/av1
            --model ${PROJECT_BINARY_DIR}/tests/simbody_sail/paper_150m_100modes.h5
            --scratch ${PROJECT_BINARY_DIR}/tests/scratch/render_gltf_viewer
            --checker ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py)
  set_tests_properties(render.gltf_viewer PROPERTIES LABELS integration TIMEOUT 300
    FIXTURES_REQUIRED simbody_sail_paper_model)
  add_dependencies(test_render_comparison sail_run)

  # ParaView files (sail_render --vtk) read back with meshio (Debian python3-meshio); ParaView
  # itself loads them in scripts/check_paraview.sh (its install is too heavy for CI).
  add_test(NAME render.vtk_meshio
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk_test.py
            --sail-render $<TARGET_FILE:sail_render_cli>
            --model ${PROJECT_BINARY_DIR}/tests/simbody_sail/paper_150m_100modes.h5
            --scratch ${PROJECT_BINARY_DIR}/tests/scratch/render_vtk_meshio)
  set_tests_properties(render.vtk_meshio PROPERTIES LABELS integration TIMEOUT 120
    FIXTURES_REQUIRED simbody_sail_paper_model)
endif()
# Videos that lie about their state (issue 27 items 14, 15): failed, interrupted and
# oddly named encodes; the PNG completeness check and child processes without a shell.
sail_add_test(NAME test_render_video_faults SOURCES test_video_faults.cpp
  DEPS sail::render LABELS unit)
# sail_render's refusals (issue 10 item 13), in their own file and scratch folders.
sail_add_test(NAME test_render_cli_checks SOURCES test_render_cli_checks.cpp
  DEPS sail::render LABELS unit)
add_dependencies(test_render_cli_checks sail_render_cli)
