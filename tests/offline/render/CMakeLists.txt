mixsup_test(render_test SOURCES bev_test.cpp DEPS mixsup::render LABELS offline)
