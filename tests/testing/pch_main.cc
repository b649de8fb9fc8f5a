// The target that builds tests/testing/pch.h once for every test (GoogleTest main).
