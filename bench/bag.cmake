# Bag benchmarks (bench_bag): sustained recording rate into the sqlite3
# storage with small and 16 KiB samples, batched commits next to one
# transaction per sample; replay timing accuracy (p99 deviation from the
# recorded schedule) next to a sleep-only timer. See bench_bag.cpp.
if(TARGET cooptraj::bag)
  cooptraj_add_benchmark(bench_bag
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_bag.cpp
    LIBS cooptraj::bag)
endif()
