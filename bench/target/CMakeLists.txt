# rangesift-bench: the on-target benchmark, installed with the package (it runs the daemon's own Pipeline).
if(TARGET rangesift_daemon)
  add_executable(rangesift-bench target_bench.cpp)
  target_include_directories(rangesift-bench PRIVATE ${PROJECT_SOURCE_DIR} ${CLI11_INCLUDE_DIR} ${TOMLPP_INCLUDE_DIR})
  target_compile_definitions(rangesift-bench PRIVATE
                             RANGESIFT_DEFAULT_CONFIG="${CMAKE_INSTALL_FULL_DATADIR}/rangesift/demo.toml")
  target_link_libraries(rangesift-bench PRIVATE rangesift_daemon rangesift_flags)
  install(TARGETS rangesift-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES budget.example.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/rangesift)
  add_test(NAME bench_target_smoke
           COMMAND rangesift-bench --config ${PROJECT_SOURCE_DIR}/config/demo.toml --duration 3 --json --build-db
                   --db-out ${CMAKE_CURRENT_BINARY_DIR}/smoke.rsdb --budget ${CMAKE_CURRENT_SOURCE_DIR}/budget.smoke.toml)
  set_tests_properties(bench_target_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
  # The gate itself: an unmeetable budget must be reported (and the exit code is then 3).
  add_test(NAME bench_target_budget_gate
           COMMAND rangesift-bench --config ${PROJECT_SOURCE_DIR}/config/demo.toml --duration 2 --build-db
                   --db-out ${CMAKE_CURRENT_BINARY_DIR}/gate.rsdb --budget ${CMAKE_CURRENT_SOURCE_DIR}/budget.impossible.toml)
  set_tests_properties(bench_target_budget_gate PROPERTIES LABELS bench-smoke TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "BUDGET EXCEEDED: end_to_end p50_ms")
endif()
if(TARGET rangesift-bench AND TARGET rangesift)
  add_test(NAME bench_target_recording_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recording_smoke.sh $<TARGET_FILE:rangesift> $<TARGET_FILE:rangesift-bench>
                   ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_SOURCE_DIR}/config/demo.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/recording_smoke)
  set_tests_properties(bench_target_recording_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
endif()
