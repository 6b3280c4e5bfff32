mixsup_executable(fixture_tool ROOM offline SOURCES present.cpp)
