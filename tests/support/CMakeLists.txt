# Test helpers shared by the suites.

# Heap-call counting by interposition. An OBJECT library, so the interposing definitions are
# always linked into the test binary rather than picked from an archive only when referenced.
add_library(mixsup_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(mixsup_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mixsup_alloc_counter PRIVATE mixsup::flags)
set_target_properties(mixsup_alloc_counter PROPERTIES MIXSUP_ROOM tests)
add_library(mixsup::alloc_counter ALIAS mixsup_alloc_counter)
