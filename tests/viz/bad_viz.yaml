# Invalid on purpose (tests/viz/dds_test.cpp): a rate above 200 Hz.
map_hz: 1000
