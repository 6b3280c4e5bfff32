# Not a project: the targets that tests/toolchain/check_docs_catches.sh expects check-docs to see.
mixsup_library(fixture_lib ROOM models SOURCES src/present.cpp)
