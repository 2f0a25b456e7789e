htmsph_add_bench(bench_links SOURCES bench_links.cpp LIBS htmsph_links)
htmsph_add_bench(bench_mechanics SOURCES bench_mechanics.cpp LIBS htmsph_links TBB::tbb)
htmsph_add_bench(bench_diffusion SOURCES bench_diffusion.cpp LIBS htmsph_sim TBB::tbb)
htmsph_add_bench(bench_steps SOURCES bench_steps.cpp LIBS htmsph_sim)
add_executable(stream_triad stream_triad.cpp)
target_link_libraries(stream_triad PRIVATE htmsph_warnings Threads::Threads)
# tools/bench-report --quick --json on the smoke subset, checked against the documented schema;
# tools/roofline on the result (needs bench_steps and stream_triad built).
add_test(NAME bench_report.quick_json
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_json.py ${CMAKE_BINARY_DIR})
set_tests_properties(bench_report.quick_json PROPERTIES LABELS bench TIMEOUT 60)
htmsph_add_bench(bench_sweep SOURCES bench_sweep.cpp LIBS htmsph_sweep TBB::tbb)
# bench/peers/run.py against a stand-in lmp and bench_steps at side 100.
add_test(NAME bench_peers.stand_in_lammps
  COMMAND python3 ${PROJECT_SOURCE_DIR}/bench/peers/check_peers.py ${CMAKE_BINARY_DIR})
set_tests_properties(bench_peers.stand_in_lammps PROPERTIES LABELS bench TIMEOUT 120)
