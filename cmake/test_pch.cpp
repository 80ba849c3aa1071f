// SPDX-License-Identifier: MIT
// The translation unit that builds the unit tests' precompiled header
// (CMakeLists.txt: perimeter_test_pch); it defines nothing.
