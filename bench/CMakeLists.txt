# Throughput benchmarks live in the CLI (`dgrl bench ...`) and in scripts under bench/;
# learning-curve scripts write bench/results/. The libFuzzer harnesses (bench/fuzz) build with
# -DDGRL_FUZZ=ON and clang (scripts/fuzz.sh).
if(DGRL_FUZZ)
  add_subdirectory(fuzz)
endif()
