mixsup_test(render_test SOURCES bev_test.cpp annotations_test.cpp DEPS mixsup::render LABELS offline)
