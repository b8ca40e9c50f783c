# Benchmarks: Google Benchmark binaries and bench tools. Run them with scripts/bench.sh.
add_subdirectory(fam)
add_subdirectory(rt)
add_subdirectory(pi)
add_subdirectory(ilc)
add_subdirectory(daemon)
add_subdirectory(sim)
