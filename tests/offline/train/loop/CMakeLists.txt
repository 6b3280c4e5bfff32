# offline/train/loop: exact resume, refusal of a foreign checkpoint, and a short run that
# overfits a few synthetic frames to a high AP (train -> export -> frozen inference -> eval).
mixsup_test(train_loop_test
  SOURCES train_loop_test.cpp
  DEPS mixsup::train_loop mixsup::model mixsup::detectors mixsup::eval mixsup::sim
       mixsup::labels mixsup::test_threads mixsup::test_thread_exchange
  LABELS offline
  LONG TrainLoop.OverfitsAFewFramesToAHighAp)

# The trainer's targets against the detector's decoding (size prior, offsets, yaw).
mixsup_test(prepared_batch_test
  SOURCES prepared_batch_test.cpp
  DEPS mixsup::train_loop mixsup::detectors
  LABELS offline)

# The progress line's speed is a window over the last intervals, so a stall leaves it.
mixsup_test(step_rate_test
  SOURCES step_rate_test.cpp
  DEPS mixsup::train_loop
  LABELS offline)
