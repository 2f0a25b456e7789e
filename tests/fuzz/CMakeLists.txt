# libFuzzer targets (HTMSPH_FUZZ=ON, clang only; the `fuzz` preset). tools/fuzz runs them.
htmsph_add_fuzzer(fuzz_scene SOURCES fuzz_scene.cpp LIBS htmsph_scene)
htmsph_add_fuzzer(fuzz_result SOURCES fuzz_result.cpp LIBS htmsph_io)
htmsph_add_fuzzer(fuzz_checkpoint SOURCES fuzz_checkpoint.cpp LIBS htmsph_io HDF5::HDF5)
htmsph_add_fuzzer(fuzz_sweep SOURCES fuzz_sweep.cpp LIBS htmsph_sweep)
