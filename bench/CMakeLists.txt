# Throughput benchmarks live in the CLI (`dgrl bench ...`) and in scripts under bench/;
# learning-curve scripts write bench/results/.
