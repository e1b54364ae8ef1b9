# tuning/: how the process runs on this machine, not what it computes: OpenBLAS's kernel choice
# (blas), glibc's heap thresholds (heap) and the CPU's description (machine). Ground floor beside
# core/: it includes no other part of dgrl. Linked by the executables' main()s, the agent (run
# headers) and the tests' main. Thread pinning (learning/threads.h) sets libtorch's threads, so
# it stays with learning/.
dgrl_library(tuning SOURCES blas.cpp heap.cpp machine.cpp)
target_link_libraries(dgrl_tuning PRIVATE ${CMAKE_DL_LIBS})
