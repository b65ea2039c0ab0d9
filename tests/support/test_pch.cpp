// The translation unit that builds the tests' shared precompiled header
// (tests/support/CMakeLists.txt, loom_test_pch); it defines nothing.
