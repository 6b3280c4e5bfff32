# Writes its files into a fresh folder under the system temp directory.
mixsup_test(weights_test
  SOURCES
    crc32_test.cpp
    fold_test.cpp
    refuse_test.cpp
    round_trip_test.cpp
  DEPS mixsup::weights mixsup::nn
  LABELS io)
