htmsph_add_bench(bench_links SOURCES bench_links.cpp LIBS htmsph_links)
