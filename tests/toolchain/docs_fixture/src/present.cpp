// An existing file for tests/toolchain/check_docs_catches.sh; never compiled.
