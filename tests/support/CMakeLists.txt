# Test helpers shared by the suites.

# Heap-call counting by interposition. An OBJECT library, so the interposing definitions are
# always linked into the test binary rather than picked from an archive only when referenced.
add_library(mixsup_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(mixsup_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mixsup_alloc_counter PRIVATE mixsup::flags)
set_target_properties(mixsup_alloc_counter PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::alloc_counter ALIAS mixsup_alloc_counter)

# pthread_mutex_lock counting by interposition (the "no mutex on the hot path" proof).
add_library(mixsup_mutex_counter OBJECT mutex_counter.cpp)
target_include_directories(mixsup_mutex_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mixsup_mutex_counter PRIVATE mixsup::flags PUBLIC ${CMAKE_DL_LIBS})
set_target_properties(mixsup_mutex_counter PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::mutex_counter ALIAS mixsup_mutex_counter)

# Whether threads can start (qemu-user on the build VMs hangs on the first thread): header
# only; emulated builds get MIXSUP_TESTS_EMULATED and probe in a child process.
add_library(mixsup_test_threads INTERFACE)
target_include_directories(mixsup_test_threads INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(CMAKE_CROSSCOMPILING_EMULATOR)
  target_compile_definitions(mixsup_test_threads INTERFACE MIXSUP_TESTS_EMULATED)
endif()
set_target_properties(mixsup_test_threads PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::test_threads ALIAS mixsup_test_threads)

# Exact-bits golden values and the host fingerprint they are recorded with: header only.
add_library(mixsup_test_golden INTERFACE)
target_include_directories(mixsup_test_golden INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mixsup_test_golden INTERFACE mixsup::nn)
set_target_properties(mixsup_test_golden PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::test_golden ALIAS mixsup_test_golden)

# Ranks as threads (a GradientExchange without MPI) for the data-parallel tests: header only.
add_library(mixsup_test_thread_exchange INTERFACE)
target_include_directories(mixsup_test_thread_exchange INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mixsup_test_thread_exchange INTERFACE mixsup::train_dist)
set_target_properties(mixsup_test_thread_exchange PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::test_thread_exchange ALIAS mixsup_test_thread_exchange)
