htmsph_add_bench(bench_links SOURCES bench_links.cpp LIBS htmsph_links)
htmsph_add_bench(bench_mechanics SOURCES bench_mechanics.cpp LIBS htmsph_links TBB::tbb)
htmsph_add_bench(bench_diffusion SOURCES bench_diffusion.cpp LIBS htmsph_sim TBB::tbb)
